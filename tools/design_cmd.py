"""``hil design APP``: design an app's controllers and write its flight coefficient tables.

The flight process carries tables, not a design toolbox: every designed filter and controller
of the app is digitized, paired and quantized here, at design time, into the generated,
checked-in ``fsw/apps/APP/coefficients.py`` (plain integers, with the design parameters,
sources and tool version they came from). ``--check`` compares that file with a fresh design
(exit 1 and the first differing line when they differ); ``--set`` designs for other design
parameters (by scenario key or fsw parameter id) and ``--out`` writes elsewhere (for
``python -m fsw.main --coefficients FILE``). An app whose design has weights or poles to
choose (spin) takes ``--lqr LOOP=Q,R`` and ``--poles LOOP=P1,P2,...``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tools import apps, coefficients
from tools.errors import UsageError
from tools.scenario import parse_sets


def register(sub) -> None:
    p = sub.add_parser("design", help="design an app's controllers into its flight coefficient tables",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("app", help="app name (one with designed controllers, e.g. rollout)")
    p.add_argument("--check", action="store_true", help="only compare the checked-in tables with a fresh design")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a design parameter, e.g. control.heading_rolloff_hz=20 or HDG_ROLLOFF=20")
    p.add_argument("--out", type=Path, default=None, metavar="FILE",
                   help="write here instead of fsw/apps/APP/coefficients.py")
    p.add_argument("--cg", type=float, default=None, metavar="FRAC",
                   help="mrv: the controller's CG of the trim tables, fraction of the length (alias of --set control.cg_frac=FRAC)")
    p.add_argument("--lqr", action="append", default=[], metavar="LOOP=Q,R",
                   help="LQR weights of one loop, J = int(Q A^2 + R u^2), u the fin (two-loop) or the fin rate "
                        "(three-loop) (spin: two=1,16.681 or three=1,0.29185, the notes' weights)")
    p.add_argument("--poles", action="append", default=[], metavar="LOOP=P1,P2,...",
                   help="closed-loop poles of one loop, 1/s (spin: two=-8.9+10.4j,-8.9-10.4j)")
    p.set_defaults(func=run)


def _design_values(app: str, sets: dict[str, str], design_params: tuple[str, ...]) -> dict[str, float]:
    fsw = apps.get(app).fsw
    table = fsw.new_param_table()
    changes = {fsw.SCENARIO_KEYS.get(k, k): v for k, v in sets.items()}
    for pid in changes:
        if pid not in design_params:
            raise UsageError(f"{pid} is not a design parameter of {app} (those are: {', '.join(design_params)})")
    reason = table.update(changes)
    if reason:
        raise UsageError(reason)
    return {k: table.get(k) for k in design_params}


def run(args) -> int:
    if args.app not in apps.names():
        raise UsageError(f"unknown app {args.app!r}; known: {', '.join(apps.names())}")
    design = coefficients.design_module(args.app)
    if design is None:
        raise UsageError(f"app {args.app} has no designed tables (its laws take parameters only)")
    if args.cg is not None:   # the issue's `hil design mrv --cg`: one design parameter by name
        if "CTRL_CG" not in design.DESIGN_PARAMS:
            raise UsageError(f"app {args.app} takes no --cg (its tables do not depend on a CG)")
        args.set = [*args.set, f"control.cg_frac={args.cg!r}"]
    if args.check and (args.set or args.out or args.lqr or args.poles):
        raise UsageError("--check compares the checked-in tables; it takes no --set, --cg, --out, --lqr or --poles")
    sets = parse_sets(args.set)
    values = _design_values(args.app, sets, design.DESIGN_PARAMS)
    options = {}
    if args.lqr or args.poles:
        if not hasattr(design, "design_options"):
            raise UsageError(f"app {args.app} takes no --lqr or --poles (its design has no weights or poles to choose)")
        explicit = {apps.get(args.app).fsw.SCENARIO_KEYS.get(k, k) for k in sets}
        values, options = design.design_options(values, explicit, args.lqr, args.poles)
    text = design.generate(values, **options)
    path = args.out or coefficients.checked_in_path(args.app)
    if args.check:
        old = path.read_text() if path.exists() else ""
        if old == text:
            print(f"{path}: up to date with the design")
            return 0
        for i, (a, b) in enumerate(zip(old.splitlines() + [""] * 10**6, text.splitlines()), 1):
            if a != b:
                print(f"{path}: differs from the design at line {i}:\n  file:   {a}\n  design: {b}")
                break
        print("run `hil design " + args.app + "` to regenerate", file=sys.stderr)
        return 1
    try:
        path.write_text(text)
    except OSError as exc:
        raise UsageError(f"--out {path}: {exc.strerror}") from None
    print(f"wrote {path} ({len(text.splitlines())} lines, design {values})")
    return 0
