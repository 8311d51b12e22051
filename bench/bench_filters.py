"""Step cost of the fixed-point section cascade, side by side with fxpmath and scipy.

Filter: the seed 001 steering heading controller (Tustin at 1 kHz, improper: an exact
marginal section for z = 1, -1 then three stable sections). Printed per section and per
sample, with the ratios against

* fxpmath: the same direct-form-I sections computed with ``Fxp`` objects (Q2.30
  coefficients, Q1.31 words, full-precision products, requantized to the word per store);
* scipy: ``signal.lfilter(b, a, [x], zi=zi)`` per sample and per section (float, with state),
  and ``signal.sosfilt(sos, [x], zi=zi)`` per sample for the whole cascade.

Run: ``.venv/bin/python bench/bench_filters.py [--samples N]``. A script, not a timed test.
"""

from __future__ import annotations

import argparse
import random
import time

import numpy as np
from fxpmath import Fxp
from scipy import signal

from tools.design.quantize import quantize_cascade
from tools.design.tustin import continuous_from_text, tustin
from fsw.filters import SosCascade

STEERING = ("2.9238*(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)",
            "s*(s+0.7821)*(s^2+0.6682*s+5.265)")


def bench_ours(t, xs) -> float:
    k = SosCascade(t)
    step = k.step
    t0 = time.perf_counter()
    for x in xs:
        step(x)
    return (time.perf_counter() - t0) / len(xs)


def bench_fxpmath(sos, xs) -> float:
    word = Fxp(0.0, True, 32, 31)
    secs = []
    for row in sos:
        g = max(1.0, float(np.max(np.abs(row[:3]))))
        b = [Fxp(v / g, True, 32, 30) for v in row[:3]]
        a = [Fxp(v, True, 32, 30) for v in row[4:]]
        secs.append((b, a, [Fxp(0.0, like=word) for _ in range(4)]))
    xf = [Fxp(x * 2.0 ** -31, like=word) for x in xs]
    t0 = time.perf_counter()
    for x in xf:
        u = x
        for b, a, st in secs:
            acc = b[0] * u + b[1] * st[0] + b[2] * st[1] - a[0] * st[2] - a[1] * st[3]
            y = Fxp(acc, like=word)
            st[1], st[0], st[3], st[2] = st[0], u, st[2], y
            u = y
    return (time.perf_counter() - t0) / len(xs)


def bench_lfilter(sos, xs) -> float:
    zis = [np.zeros(2) for _ in sos]
    xf = [np.array([x * 2.0 ** -31]) for x in xs]
    t0 = time.perf_counter()
    for x in xf:
        u = x
        for i, row in enumerate(sos):
            u, zis[i] = signal.lfilter(row[:3], row[3:], u, zi=zis[i])
    return (time.perf_counter() - t0) / len(xs)


def bench_sosfilt(sos, xs) -> float:
    zi = np.zeros((len(sos), 2))
    xf = [np.array([x * 2.0 ** -31]) for x in xs]
    t0 = time.perf_counter()
    for x in xf:
        _, zi = signal.sosfilt(sos, x, zi=zi)
    return (time.perf_counter() - t0) / len(xs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=20_000)
    args = ap.parse_args()
    d = tustin(continuous_from_text(*STEERING), 1000.0)
    t = quantize_cascade(d, marginal_headroom_bits=4)
    sos = t.sos()
    n_sec = len(t.sections)
    rng = random.Random(1)
    xs = [rng.randint(-(1 << 26), 1 << 26) for _ in range(args.samples)]
    ours = min(bench_ours(t, xs) for _ in range(3))
    n_slow = max(200, args.samples // 20)
    fxp = bench_fxpmath(sos, xs[:n_slow])
    lf = bench_lfilter(sos, xs[:n_slow * 4])
    sf = bench_sosfilt(sos, xs[:n_slow * 4])
    rows = (("ours (SosCascade.step, integer)", ours), ("fxpmath Fxp DF1", fxp),
            ("scipy lfilter per sample, zi", lf), ("scipy sosfilt per sample, zi", sf))
    print(f"steering controller, {n_sec} sections (1 exact marginal + {n_sec - 1} stable), "
          f"{args.samples} samples (others on a prefix)")
    print(f"{'implementation':36s} {'us/sample':>10s} {'us/section':>11s} {'x ours':>8s}")
    for name, sec in rows:
        print(f"{name:36s} {sec * 1e6:10.2f} {sec * 1e6 / n_sec:11.2f} {sec / ours:8.1f}")
    target = ours * 1e6 / n_sec
    print(f"per-section step cost {target:.2f} us (target < 2 us): {'met' if target < 2 else 'NOT met'}")


if __name__ == "__main__":
    main()
