"""``hil analyze mrv [--json]``: the design-time analysis of seed 003
(:func:`tools.mrv.analysis.analyze`): geometry and mass, neutral point and Cm_alpha over alpha
at 68/69/70 %, trim worst cases, det and conditioning of N over the envelope, per-field
interpolation error (physical and LSB), and inner / outer phase margins at 1000 / 4000 /
11000 psf with 20 and 10 Hz actuators."""

from __future__ import annotations

import argparse
import json
import math
import sys


def _clean(v):
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if hasattr(v, "item"):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _text(d: dict) -> str:
    lines = ["Seed 003 dynamic inversion: design-time analysis (tools/mrv/analysis.py)", ""]
    lines.append("neutral point / length (phia 0): " + ", ".join(
        f"{r['alpha_deg']:g} deg {r['value']:.4f}" for r in d["neutral_point_frac"] if r["phia_deg"] == 0))
    lines.append("worst trim |d| for aT <= 15 deg: " + ", ".join(f"CG {k}: {v:.2f} deg" for k, v in d["trim_max_abs_deg"].items()))
    lines.append(f"det N over the envelope: [{d['det_N_min']:.4f}, {d['det_N_max']:.4f}]")
    lines.append("margins (qbar psf, actuator Hz: inner / outer PM deg):")
    for m in d["margins"]:
        lines.append(f"  {m['qbar_psf']:>7g} {m['actuator_hz']:>4g}: {m['inner_pm_deg']:.1f} / {m['outer_pm_deg']:.1f}")
    worst = sorted(d["interp_error_max_lsb"].items(), key=lambda kv: -kv[1])[:5]
    lines.append("largest interpolation errors (LSB): " + ", ".join(f"{k} {v:.0f}" for k, v in worst))
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    from tools.mrv.analysis import analyze

    d = _clean(analyze())
    if args.json:
        json.dump(d, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        print(_text(d))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """The ``mrv`` sub-verb of ``hil analyze``."""
    p = sub.add_parser("mrv", help="seed 003: neutral point, trim, det N, interpolation, margins",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--json", action="store_true", help="print JSON instead of a summary")
    p.set_defaults(func=_run)
