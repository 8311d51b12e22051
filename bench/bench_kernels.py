"""Per-call cost of the shared fixed-point kernels (trig, cordic, recip, lookup, mat3).

Each kernel is called over a prebuilt list of inputs; the figure is microseconds per call
including the Python loop, with the bare loop's cost printed first and the float
equivalent (``math``/``numpy``) beside each kernel for scale.

Run: ``.venv/bin/python bench/bench_kernels.py [--calls N]``. A script, not a timed test.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import time

import numpy as np

from fsw.cordic import Vectoring, atan2_bam
from fsw.fixedpoint import QFormat
from fsw.lookup import Axis, Bilinear, Linear1D, PeriodicAxis
from fsw.mat3 import Inverse3
from fsw.recip import recip
from fsw.trig import cos_q30, sin_q30


def per_call_us(fn, args: list[tuple]) -> float:
    """Best of three passes over ``args``, microseconds per call."""
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for a in args:
            fn(*a)
        best = min(best, time.perf_counter() - t0)
    return best / len(args) * 1e6


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--calls", type=int, default=20_000)
    n = ap.parse_args(argv).calls
    rng = random.Random(1)
    bams = [(rng.getrandbits(32),) for _ in range(n)]
    rads = [(b * 2 * math.pi / 2**32,) for (b,) in bams]
    vecs = [(rng.randint(-(1 << 31), 1 << 31), rng.randint(-(1 << 31), 1 << 31)) for _ in range(n)]
    dens = [(rng.randint(1, 1 << 40) * rng.choice((-1, 1)), 60) for _ in range(n)]
    lut2 = Bilinear([rng.randint(-(1 << 31), (1 << 31) - 1) for _ in range(17 * 64)],
                    Axis(0, 24, 17), PeriodicAxis(0, 26))
    pts2 = [(rng.randint(-(1 << 24), 17 << 24), rng.getrandbits(32)) for _ in range(n)]
    lut1 = Linear1D([rng.randint(-(1 << 31), (1 << 31) - 1) for _ in range(16)], Axis(0, 20, 16))
    pts1 = [(rng.randint(-(1 << 20), 16 << 20),) for _ in range(n)]
    q30 = QFormat(32, 30)
    mats = [[q30.from_float(float(i % 4 == 0) + rng.uniform(-0.13, 0.13)) for i in range(9)]
            for _ in range(64)]
    inv = Inverse3(entry_max=1.25, cond_max=100)

    def load_and_invert(k):
        inv.a[:] = mats[k]
        inv.invert()

    def load_only(k):
        inv.a[:] = mats[k]

    np_mats = [np.array(m, dtype=float).reshape(3, 3) * q30.lsb for m in mats]
    ks = [(k % 64,) for k in range(n // 4)]
    vec = Vectoring()
    rows = [
        ("empty loop (one int argument)", per_call_us(lambda x: None, bams), None),
        ("sin_q30", per_call_us(sin_q30, bams), ("math.sin", per_call_us(math.sin, rads))),
        ("cos_q30", per_call_us(cos_q30, bams), ("math.cos", per_call_us(math.cos, rads))),
        ("atan2_bam", per_call_us(atan2_bam, vecs), ("math.atan2", per_call_us(math.atan2, vecs))),
        ("Vectoring.step (angle + length)", per_call_us(vec.step, vecs),
         ("math.hypot", per_call_us(math.hypot, vecs))),
        ("recip", per_call_us(recip, dens), ("float 1/d", per_call_us(lambda d, f: 1.0 / d, dens))),
        ("Linear1D.step (16 nodes)", per_call_us(lut1.step, pts1), None),
        ("Bilinear.step (17 x 64, periodic)", per_call_us(lut2.step, pts2), None),
        ("Bilinear.read (shared axes)", per_call_us(lut2.read, [()] * n), None),
        ("Inverse3.invert (+ 9-int load)", per_call_us(load_and_invert, ks),
         ("numpy.linalg.inv", per_call_us(np.linalg.inv, [(np_mats[k],) for (k,) in ks]))),
        ("  of which the 9-int load", per_call_us(load_only, ks), None),
    ]
    sys.stdout.write(f"Python {sys.version.split()[0]}, {n} calls per kernel, best of 3\n")
    for name, us, ref in rows:
        extra = f"   ({ref[0]}: {ref[1]:.3f} us)" if ref else ""
        sys.stdout.write(f"{name:36s} {us:7.3f} us/call{extra}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
