"""``hil analyze spin``: the seed 002 autopilots as LTI systems (stability onset, DC gains vs roll rate)."""

from __future__ import annotations

import argparse
import json
import sys

from tools.analyze_cmd import clean_num
from tools.errors import UsageError


def _check_ranges(values: dict[str, float], roll_hz: tuple[float, ...]) -> None:
    """Each input within the plant's range for it (``plant_sim/spin/params.py`` SETTINGS, what
    ``hil run --set`` enforces): a zero speed or mass has no LTI model, a negative one no airframe."""
    from plant_sim.spin.params import SETTINGS
    from tools.spin import analysis as sa

    ranges = {s.key: s for s in SETTINGS}
    for key, value in values.items():
        r = ranges[sa.INPUTS[key][0]]
        if not r.lo <= value <= r.hi:
            raise UsageError(f"{key}={value:g}: outside {r.lo:g}..{r.hi:g} {r.unit} (the plant's range)")
    r = ranges["vehicle.roll_hz"]
    bad = [hz for hz in roll_hz if not r.lo <= hz <= r.hi]
    if bad:
        raise UsageError(f"roll_hz={bad[0]:g}: outside {r.lo:g}..{r.hi:g} Hz (the plant's range)")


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
    _check_ranges(values, roll_hz)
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
        json.dump(report, sys.stdout, indent=2, default=clean_num)
        sys.stdout.write("\n")
    else:
        print(sa.text(report))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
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
