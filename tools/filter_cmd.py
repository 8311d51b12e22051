"""``hil filter design|check``: Tustin digitization, SOS quantization and back-to-back check.

``design`` prints the discrete zeros, poles and gain, the section table in float and in
integers, and the warnings (marginal poles, coefficient sensitivity); ``--bode OUT.png``
writes the continuous, discrete-float and quantized responses. ``check`` runs the integer
kernel (:class:`fsw.filters.SosCascade`) against the exact big-integer reference with the same
coefficients and against the float design, and prints the errors in LSB.
"""

from __future__ import annotations

import argparse
import json
import math
import random

from tools.errors import UsageError


def register(subparsers) -> None:
    p = subparsers.add_parser("filter", help="design and check fixed-point Tustin SOS filters",
                              description=__doc__)
    sub = p.add_subparsers(dest="filter_command", metavar="VERB", parser_class=type(p))
    sub.required = True
    d = sub.add_parser("design", help="digitize, pair, quantize; print the section table")
    _common(d)
    d.add_argument("--bode", metavar="OUT.png", help="write a Bode plot (continuous, discrete, quantized)")
    d.set_defaults(func=_design_cmd)
    c = sub.add_parser("check", help="kernel against the exact reference and the float design")
    _common(c)
    c.add_argument("--samples", type=int, default=2000, help="random input samples (default 2000)")
    c.add_argument("--seed", type=int, default=1, help="random seed of the input (default 1)")
    c.add_argument("--amplitude", type=float, default=1.0,
                   help="input amplitude as a fraction of the declared range (default 1)")
    c.set_defaults(func=_check_cmd)


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--num", required=True,
                   help="numerator: coefficients in descending powers of s (1,2.5) or factored text")
    p.add_argument("--den", required=True, help="denominator, same forms as --num")
    p.add_argument("--fs", type=float, required=True, help="sample rate, Hz")
    p.add_argument("--prewarp-hz", type=float, help="Tustin prewarp frequency, Hz")
    p.add_argument("--rolloff-hz", type=float, help="add roll-off pole(s) wr/(s+wr) at this frequency")
    p.add_argument("--in-frac", type=int, default=31, help="input fractional bits (default 31: Q31)")
    p.add_argument("--in-range", type=float, default=1.0, help="declared |input| bound (default 1)")
    p.add_argument("--headroom-bits", type=int, default=16,
                   help="marginal (integrator) section saturates at in-range * 2**bits (default 16)")
    p.add_argument("--json", action="store_true", help="print JSON")


def _build(args):
    from tools.design.quantize import quantize_cascade
    from tools.design.tustin import continuous_from_text, tustin, with_rolloff
    for name in ("fs", "prewarp_hz", "rolloff_hz", "in_range"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise UsageError(f"--{name.replace('_', '-')} must be finite, got {v}")
    if args.fs <= 0:
        raise UsageError(f"--fs must be positive, got {args.fs:g}")
    if not -64 <= args.in_frac <= 64 or not 0 <= args.headroom_bits <= 64:
        raise UsageError("--in-frac must be in -64..64 and --headroom-bits in 0..64")
    try:
        c = continuous_from_text(args.num, args.den)
        d = tustin(c, args.fs, prewarp_hz=args.prewarp_hz, rolloff_hz=args.rolloff_hz)
        c = with_rolloff(c, args.fs, args.rolloff_hz)
        t = quantize_cascade(d, in_frac=args.in_frac, in_range=args.in_range,
                             marginal_headroom_bits=args.headroom_bits)
    except (ValueError, ZeroDivisionError, OverflowError) as exc:
        raise UsageError(str(exc).splitlines()[0]) from None
    return c, d, t


def _pairs(roots) -> list[list[float]]:
    return [[float(r.real), float(r.imag)] for r in roots]


def _finite(x):
    return None if x is None or not math.isfinite(x) else x


def summary(d, t) -> dict:
    """The JSON view of a design (also used by ``check``)."""
    secs = []
    for i, s in enumerate(t.sections):
        b, a = s.zpk.b, s.zpk.a
        secs.append({
            "index": i, "marginal": s.marginal,
            "float": {"b": list(b), "a": list(a)},
            "quantized_real": s.sos_row(),
            "int": {"b": list(s.b), "fb": s.fb, "sh": s.sh, "a": list(s.a), "fa": s.fa,
                    "den_q": s.den_q, "error_feedback": list(s.k), "guard": s.guard,
                    "in_frac": s.in_frac, "out_frac": s.out_frac, "out_bits": s.out_bits},
            "pole_shift": s.pole_shift, "zero_shift": s.zero_shift,
            "error_bound_lsb": s.error_bound_lsb, "l1_ntf": s.l1_ntf,
        })
    return {"zeros": _pairs(d.zeros), "poles": _pairs(d.poles), "gain": d.k,
            "dc_gain": d.dc_gain, "quantized_dc_gain": t.dc_gain(), "fs": d.fs,
            "in_frac": t.in_frac, "out_frac": t.out_frac, "sections": secs,
            "marginal_poles": _pairs(d.marginal_poles), "warnings": list(t.warnings)}


def _fmt_root(r: complex) -> str:
    return f"{r.real:.7f}" if r.imag == 0 else f"{r.real:.7f}{r.imag:+.7f}j"


def _print_design(out: dict, d, t) -> None:
    print(f"discrete (Tustin, fs = {d.fs:g} Hz): k = {d.k:.5g}")
    print("  zeros: " + ", ".join(_fmt_root(r) for r in d.zeros))
    print("  poles: " + ", ".join(_fmt_root(r) for r in d.poles))
    dc = out["dc_gain"]
    print(f"  dc gain: {'inf (integrator)' if dc is None else f'{dc:.7g}'}")
    print(f"sections (input Q{t.in_frac}, output frac {t.out_frac}):")
    print("  #  kind      b (float, monic)                         a (float)")
    for s in out["sections"]:
        b = ", ".join(f"{x:+.10f}" for x in s["float"]["b"])
        a = ", ".join(f"{x:+.10f}" for x in s["float"]["a"])
        print(f"  {s['index']}  {'marginal' if s['marginal'] else 'stable  '}  [{b}]  [{a}]")
    print("  #  b (int)  fb sh | a (int) den | ef guard | in->out frac  bound(LSB)  pole/zero shift")
    for s in out["sections"]:
        q = s["int"]
        print(f"  {s['index']}  {q['b']} 2^-{q['fb']} <<{q['sh']} | {q['a']} {q['den_q']} | "
              f"{q['error_feedback']} {q['guard']} | {q['in_frac']}->{q['out_frac']}  "
              f"{s['error_bound_lsb']:.4f}  {s['pole_shift']:.2e}/{s['zero_shift']:.2e}")
    for w in out["warnings"]:
        print(f"warning: {w}")


def _design_cmd(args) -> int:
    c, d, t = _build(args)
    out = summary(d, t)
    if args.bode:
        write_bode(args.bode, c, d, t)
        out["bode"] = args.bode
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        _print_design(out, d, t)
        if args.bode:
            print(f"bode plot: {args.bode}")
    return 0


def write_bode(path: str, c, d, t) -> None:
    """Continuous, discrete float and quantized responses up to Nyquist (matplotlib Agg)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from scipy import signal

    from tools.design.tustin import continuous_response
    w = np.logspace(-2, math.log10(math.pi * d.fs * 0.999), 800)
    hc = continuous_response(c, w)
    hd = d.response(w)
    _, hq = signal.sosfreqz(t.sos(), worN=w / d.fs)
    fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    for h, lab, st in ((hc, "continuous", "-"), (hd, "discrete (float)", "--"), (hq, "quantized", ":")):
        ax1.semilogx(w, 20 * np.log10(np.maximum(np.abs(h), 1e-300)), st, label=lab)
        ax2.semilogx(w, np.degrees(np.unwrap(np.angle(h))), st, label=lab)
    ax1.set_ylabel("magnitude (dB)")
    ax2.set_ylabel("phase (deg)")
    ax2.set_xlabel("frequency (rad/s)")
    ax1.legend()
    ax1.grid(True, which="both", alpha=0.3)
    ax2.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    try:
        fig.savefig(path, dpi=100)
    except OSError as exc:
        raise UsageError(f"cannot write {path}: {exc.strerror}") from None
    finally:
        plt.close(fig)


def _check_cmd(args) -> int:
    from tools.design.quantize import impulse_len
    from tools.design.reference import run_check
    if args.samples < 1 or args.samples > 200_000:
        raise UsageError(f"--samples must be in 1..200000, got {args.samples}")
    if not (math.isfinite(args.amplitude) and 0 <= args.amplitude <= 1):
        raise UsageError(f"--amplitude must be in [0, 1], got {args.amplitude}")
    c, d, t = _build(args)
    rng = random.Random(args.seed)
    amp = int(t.in_max * args.amplitude)
    xs = [rng.randint(-amp, amp) for _ in range(args.samples)]
    marginal = bool(d.marginal_poles)
    settle = 0 if marginal else impulse_len(d.poles)
    r = run_check(t, xs, residual_steps=settle)
    out = summary(d, t)
    out.update({
        "samples": len(xs), "section_error_lsb": r.section_error_lsb,
        "section_bound_lsb": r.section_bound_lsb, "max_error_lsb": r.max_error_lsb,
        "end_to_end_bound_lsb": _finite(r.end_to_end_bound_lsb),
        "zero_input_residual_lsb": None if marginal else r.zero_input_residual_lsb,
        "snr_db": _finite(r.snr_db), "float_design_error_lsb": r.float_design_error_lsb,
        "overflow_count": r.overflow_count,
    })
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    _print_design(out, d, t)
    print(f"check over {len(xs)} samples (|x| <= {amp}, seed {args.seed}):")
    print("  error against the exact reference, per section (LSB): "
          + ", ".join(f"{e:.4f}" for e in r.section_error_lsb))
    print(f"  end to end: max {r.max_error_lsb:.4f} LSB (bound {r.end_to_end_bound_lsb:.4f}), "
          f"SNR {r.snr_db:.1f} dB")
    print(f"  against the float design (coefficient quantization): {r.float_design_error_lsb:.4g} LSB")
    if marginal:
        print("  zero-input residual: not defined (marginal poles hold their state, exactly)")
    else:
        print(f"  zero-input residual after {settle} steps: {r.zero_input_residual_lsb:g} LSB")
    print(f"  overflow count: {r.overflow_count}")
    return 0
