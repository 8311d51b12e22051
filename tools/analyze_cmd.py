"""``hil analyze``: design calculators of the seed documents, one sub-verb each.

``hil analyze roll`` is the calculator of seed 000 (Sandia RV roll control, eqs 12-61, see
:mod:`tools.rv_roll.analysis`), with an optional eq 38 phase plane (:mod:`tools.rv_roll.phase_plane`).
``hil analyze rollout`` checks the loops of seed 001 (hydraulic brake pressure loop, heading
axes, ground path, Figure 2.13; see :mod:`tools.rollout.analysis`).
Each sub-verb is one ``_register_*`` function listed in ``_SUBVERBS`` (roll, rollout, spin: still
here), or the ``register`` of an app's own ``tools/<app>/analyze.py`` (mrv), found by package name.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Callable

import numpy as np

from tools.rv_roll import analysis as ra
from tools.errors import UsageError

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


def _epilog() -> str:
    inputs = "\n".join(
        f"  {s.key:<18} {s.unit:<10} {('-' if s.default is None else f'{s.default:g}'):>9}"
        f"  {s.text}" for s in ra.INPUTS)
    outputs = "\n".join(f"  {key:<34} eq {eq:<13} {unit}" for key, eq, unit, _ in ra.OUTPUTS)
    return _ROLL_EPILOG.format(inputs=inputs, outputs=outputs)


def _parse_sets(items: list[str] | None) -> dict[str, float]:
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


def _fmt(value: object) -> str:
    if value is None:
        return "unbounded"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.4e}"
    return str(value)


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
        lines.append(f"  {key:<18} {_fmt(value):>12}  {unit:<10} {source}")
    lines += ["", f"  {'output':<34} {'value':>12}  {'unit':<12} eq"]
    for key, out in rep.outputs.items():
        lines.append(f"  {key:<34} {_fmt(out.value):>12}  {out.unit:<12} {out.equation}")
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
    given = _parse_sets(args.set)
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


def _register_roll(sub: argparse._SubParsersAction) -> None:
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


_ROLLOUT_EPILOG = """\
columns: quantity, our value, the document's value ('-' where it prints none), the requirement
(Table 2.1 for the pressure loop, >= 45 deg for the heading axes, sec 4.2 for the ground path)
and pass/fail. Exit status 0 even when a requirement fails (this is a report, not a gate).

--json prints {"checks": [{"key", "value", "unit", "doc", "requirement", "passed", "note"}],
               "notes": [...], "step_plot": PATH or null}   (inf/nan values are null)
"""


def _clean_num(v: object) -> object:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.floating, np.integer)):
        v = float(v)
        return v if math.isfinite(v) else None
    return v


def rollout_json(rows: list, notes: tuple[str, ...], plot: str | None) -> dict:
    """The --json object of ``analyze rollout``."""
    return {"checks": [{"key": r.key, "value": _clean_num(r.value), "unit": r.unit,
                        "doc": _clean_num(r.doc), "requirement": r.requirement,
                        "passed": _clean_num(r.passed), "note": r.note} for r in rows],
            "notes": list(notes), "step_plot": plot}


def rollout_text(rows: list, notes: tuple[str, ...]) -> str:
    """The readable table of ``analyze rollout``."""
    lines = ["Landing roll-out loops (seed 001): pressure loop, heading axes, ground path, Fig 2.13",
             "", f"  {'quantity':<30} {'value':>12} {'document':>10}  {'unit':<11} {'requirement':<11} "
             f"{'result':<6} note"]
    for r in rows:
        res = "" if r.passed is None else ("pass" if r.passed else "FAIL")
        doc = "-" if r.doc is None else _fmt(float(r.doc))
        lines.append(f"  {r.key:<30} {_fmt(float(r.value)):>12} {doc:>10}  {r.unit:<11} "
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


def _register_rollout(sub: argparse._SubParsersAction) -> None:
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


def _run_spin(args: argparse.Namespace) -> int:
    from tools.spin import analysis as sa

    values, roll_hz, gains = {}, sa.DEFAULT_ROLL_HZ, "document"
    for item in args.set or []:
        key, sep, text = (x.strip() for x in item.partition("="))
        if not sep or not key or not text:
            raise UsageError(f"--set expects KEY=VALUE, got {item!r}")
        try:
            if key == "gains":
                if text not in sa.GAIN_CHOICES:
                    raise UsageError(f"gains={text!r}: choose document or design")
                gains = text
            elif key == "roll_hz":
                roll_hz = tuple(float(x) for x in text.split(","))
            elif key in sa.INPUTS:
                values[key] = float(text)
            else:
                raise UsageError(f"unknown input {key!r} for analyze spin (known: "
                                 f"{', '.join(list(sa.INPUTS) + ['roll_hz', 'gains'])})")
        except ValueError:
            raise UsageError(f"{key}={text!r} is not a number (roll_hz: a comma-separated list)") from None
    try:
        report = sa.analyze(values, roll_hz, gains)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    plots = [(args.locus, lambda p: sa.plot_locus(values, gains, p)), (args.dc, lambda p: sa.plot_dc(values, gains, p)),
             (args.fly, lambda p: sa.plot_fly(values, gains, roll_hz[0], p))]
    for path, plot in plots:
        if path:
            try:
                plot(path)
            except OSError as exc:
                raise UsageError(f"cannot write {path}: {exc.strerror or exc}") from None
    if args.json:
        json.dump(report, sys.stdout, indent=2, default=_clean_num)
        sys.stdout.write("\n")
    else:
        print(sa.text(report))
    return 0


def _register_spin(sub: argparse._SubParsersAction) -> None:
    from tools.spin import analysis as sa

    p = sub.add_parser("spin", help="seed 002 autopilots as LTI systems: stability onset and DC vs roll rate",
                       description=sa.__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="an input: " + ", ".join(sa.INPUTS) + ", roll_hz=0.2,2,10 (list), gains=document|design")
    p.add_argument("--locus", metavar="OUT.png", help="write max Re(lambda) against roll rate")
    p.add_argument("--dc", metavar="OUT.png", help="write the DC gains against roll rate")
    p.add_argument("--fly", metavar="OUT.png",
                   help="fly the four autopilots (in process, nonlinear plant) at the first roll_hz and overlay them")
    p.set_defaults(func=_run_spin)


_SUBVERBS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (_register_roll,
                                                                       _register_rollout,
                                                                       _register_spin)


def _app_analyses() -> list[Callable[[argparse._SubParsersAction], None]]:
    """``register(sub)`` of every app's own ``tools.<app>.analyze`` module (an app adds its
    analysis there and touches this file not at all)."""
    import importlib
    import importlib.util

    from tools import apps
    out = []
    for app in apps.names():
        name = f"tools.{app}.analyze"
        if importlib.util.find_spec(name) is not None:
            out.append(importlib.import_module(name).register)
    return out


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``analyze`` and its sub-verbs to the ``hil`` parser."""
    p = subparsers.add_parser("analyze", help="design calculators of the seed documents",
                              description="Design calculators of the seed documents.")
    sub = p.add_subparsers(dest="analysis", metavar="ANALYSIS")
    sub.required = True
    for add in (*_SUBVERBS, *_app_analyses()):
        add(sub)
