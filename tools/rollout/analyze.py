"""``hil analyze rollout``: the loops of seed 001 (brake pressure loop, heading axes, ground path, Fig 2.13)."""

from __future__ import annotations

import argparse
import json
import sys

from tools.analyze_cmd import clean_num, fmt
from tools.errors import UsageError

_ROLLOUT_EPILOG = """\
columns: quantity, our value, the document's value ('-' where it prints none), the requirement
(Table 2.1 for the pressure loop, >= 45 deg for the heading axes, sec 4.2 for the ground path)
and pass/fail. Exit status 0 even when a requirement fails (this is a report, not a gate).

--json prints {"checks": [{"key", "value", "unit", "doc", "requirement", "passed", "note"}],
               "notes": [...], "step_plot": PATH or null}   (inf/nan values are null)
"""


def rollout_json(rows: list, notes: tuple[str, ...], plot: str | None) -> dict:
    """The --json object of ``analyze rollout``."""
    return {"checks": [{"key": r.key, "value": clean_num(r.value), "unit": r.unit,
                        "doc": clean_num(r.doc), "requirement": r.requirement,
                        "passed": clean_num(r.passed), "note": r.note} for r in rows],
            "notes": list(notes), "step_plot": plot}


def rollout_text(rows: list, notes: tuple[str, ...]) -> str:
    """The readable table of ``analyze rollout``."""
    lines = ["Landing roll-out loops (seed 001): pressure loop, heading axes, ground path, Fig 2.13",
             "", f"  {'quantity':<30} {'value':>12} {'document':>10}  {'unit':<11} {'requirement':<11} "
             f"{'result':<6} note"]
    for r in rows:
        res = "" if r.passed is None else ("pass" if r.passed else "FAIL")
        doc = "-" if r.doc is None else fmt(float(r.doc))
        lines.append(f"  {r.key:<30} {fmt(float(r.value)):>12} {doc:>10}  {r.unit:<11} "
                     f"{r.requirement:<11} {res:<6} {r.note}")
    lines += ["", "notes"] + [f"  - {n}" for n in notes]
    return "\n".join(lines)


def _run_rollout(args: argparse.Namespace) -> int:
    from tools.rollout import analysis as rla

    rows, _, res = rla.analyze(with_step=True)
    plot = None
    if args.step_plot:
        try:
            rla.plot_step(res, args.step_plot)
        except OSError as exc:
            raise UsageError(f"--step-plot: cannot write {args.step_plot}: "
                             f"{exc.strerror or exc}") from None
        plot = args.step_plot
    if args.json:
        json.dump(rollout_json(rows, rla.NOTES, plot), sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(rollout_text(rows, rla.NOTES))
        if plot:
            print(f"\nFigure 2.13 written to {plot}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "rollout", help="seed 001 loops: brake pressure, heading axes, ground path, Fig 2.13",
        description="Linearizes the nonlinear hydraulic brake model at the sec 2.3.1 equilibrium, "
                    "compares it with the printed GvGp, and checks the margins of the pressure, "
                    "heading and ground-path loops (continuous and digitized) and the Figure 2.13 "
                    "step (linear vs nonlinear continuous vs nonlinear fixed-point 1 kHz).",
        epilog=_ROLLOUT_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--step-plot", metavar="OUT.png", help="also write Figure 2.13 as a PNG")
    p.set_defaults(func=_run_rollout)
