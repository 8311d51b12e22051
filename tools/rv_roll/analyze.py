"""``hil analyze roll``: the design calculator of seed 000 (eqs 12-61), with the eq 38 phase plane."""

from __future__ import annotations

import argparse
import json
import math
import sys

from tools.analyze_cmd import fmt
from tools.errors import UsageError
from tools.rv_roll import analysis as ra

_ROLL_EPILOG = """\
inputs (--set KEY=VALUE, repeatable; the document's units; '-' = no default):
{inputs}

outputs (present only when their inputs are given; the text view lists what is missing):
{outputs}

--json prints one object:
  {{"inputs":  {{KEY: {{"value": V, "unit": U, "source": "given"|"default"|"derived"}}}},
   "outputs": {{KEY: {{"value": V, "equation": "27", "unit": "s"}}}},
   "missing": {{OUTPUT_KEY: [INPUT_KEY, ...]}},
   "notes":   ["one line", ...]}}
  (value null: unbounded or undefined, see notes; angles are reported in rad).

sign convention: alpha_t < 0 is spin-up (thrusters on at pd, off at pc); alpha_t > 0 roll
reversal (mirror image at pa/pb); timings use A = |N_th y0 alpha_t|.
limit_cycle_rhs is eq 53 evaluated (physics); *_rhs_doc reproduce the document's printed
eq 54 / Example 9 arithmetic; *_exact uses the exact thrust at switch-off (eqs 45-46).

example: hil analyze roll --set q_psf=35e3 --set y0_ft=0.01 --set alpha_t_deg=-1 \\
             --set Lu_lbft=20 --set Tsd_s=0.03
"""


def parse_sets(items: list[str] | None) -> dict[str, float]:
    """``["key=value", ...]`` -> {key: float}; one-line UsageError on malformed input."""
    raw: dict[str, float] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key, text = key.strip(), text.strip()
        if not sep or not key:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        if key not in ra.INPUT_BY_KEY:
            raise UsageError(f"unknown input {key!r} for analyze roll "
                             "(see hil analyze roll --help)")
        if key in raw:
            raise UsageError(f"input {key} given twice")
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"{key}={text!r} is not a number") from None
        raw[key] = value
    return raw


def _epilog() -> str:
    inputs = "\n".join(
        f"  {s.key:<18} {s.unit:<10} {('-' if s.default is None else f'{s.default:g}'):>9}"
        f"  {s.text}" for s in ra.INPUTS)
    outputs = "\n".join(f"  {key:<34} eq {eq:<13} {unit}" for key, eq, unit, _ in ra.OUTPUTS)
    return _ROLL_EPILOG.format(inputs=inputs, outputs=outputs)


def _input_rows(rep: ra.RollReport, given: dict[str, float]) -> list[tuple[str, object, str, str]]:
    alt_of = {"alpha_t_rad": "alpha_t_deg", "theta_rad": "theta_deg",
              "CN_theta_per_rad": "CN_theta_per_deg"}
    rows = []
    for key, value in rep.inputs.items():
        if value is None:
            continue
        spec = ra.INPUT_BY_KEY[key]
        if key in given:
            source = "given"
        elif alt_of.get(key) in given or (key == "Lu_lbft" and "F0_lbf" in given):
            source = "derived"
        else:
            source = "default"
        rows.append((key, value, spec.unit, source))
    return rows


def report_json(rep: ra.RollReport, given: dict[str, float]) -> dict:
    """The --json object (shape documented in --help)."""
    def clean(v: object) -> object:
        return None if isinstance(v, float) and not math.isfinite(v) else v

    return {
        "inputs": {k: {"value": clean(v), "unit": u, "source": s}
                   for k, v, u, s in _input_rows(rep, given)},
        "outputs": {k: {"value": clean(o.value), "equation": o.equation, "unit": o.unit}
                    for k, o in rep.outputs.items()},
        "missing": rep.missing,
        "notes": rep.notes,
    }


def report_text(rep: ra.RollReport, given: dict[str, float]) -> str:
    lines = ["RV roll control design calculator (seed 000, eqs 12-61)", "", "inputs"]
    for key, value, unit, source in _input_rows(rep, given):
        lines.append(f"  {key:<18} {fmt(value):>12}  {unit:<10} {source}")
    lines += ["", f"  {'output':<34} {'value':>12}  {'unit':<12} eq"]
    for key, out in rep.outputs.items():
        lines.append(f"  {key:<34} {fmt(out.value):>12}  {out.unit:<12} {out.equation}")
    if rep.missing:
        lines += ["", "not computed (give these inputs)"]
        groups: dict[tuple[str, ...], list[str]] = {}
        for key, needs in rep.missing.items():
            groups.setdefault(tuple(needs), []).append(key)
        for needs, keys in groups.items():
            lines.append(f"  needs {', '.join(needs)}: {', '.join(keys)}")
    if rep.notes:
        lines += ["", "notes"] + [f"  - {n}" for n in rep.notes]
    return "\n".join(lines)


def _run_roll(args: argparse.Namespace) -> int:
    given = parse_sets(args.set)
    try:
        rep = ra.analyze(given)
    except ra.RollInputError as exc:
        raise UsageError(str(exc)) from None
    plot_summary = None
    if args.phase_plane:
        from tools.rv_roll import phase_plane
        try:
            plot_summary = phase_plane.plot_phase_plane(given, args.phase_plane)
        except ra.RollInputError as exc:
            raise UsageError(f"--phase-plane: {exc}") from None
        except OSError as exc:
            raise UsageError(f"--phase-plane: cannot write {args.phase_plane}: "
                             f"{exc.strerror or exc}") from None
    if args.json:
        obj = report_json(rep, given)
        if plot_summary is not None:
            obj["phase_plane"] = {"png": args.phase_plane, **plot_summary}
        json.dump(obj, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(report_text(rep, given))
        if plot_summary is not None:
            on, off = plot_summary["T_on_s"], plot_summary["T_off_s"]
            cyc = (f"simulated cycle T_on = {on:.4g} s, T_off = {off:.4g} s"
                   if on is not None else "undesirable limit cycle" if
                   plot_summary["undesirable"] else "no regular cycle")
            print(f"\nphase plane written to {args.phase_plane} ({cyc})")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "roll", help="RV roll control design calculator (seed 000, eqs 12-61)",
        description="Design calculator of the Sandia RV thruster roll control report: "
                    "aerodynamic torques, minimum impulse, switching times, dead-time "
                    "instability and limit-cycle boundaries, from the inputs given.",
        epilog=_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="an input in the document's units (repeatable), see below")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--phase-plane", metavar="OUT.png",
                   help="also write the eq 38 phase plane with the simulated limit cycle "
                        "(needs q_psf, y0_ft, alpha_t_deg, F0_lbf)")
    p.set_defaults(func=_run_roll)
