"""README "Fixed-point filters": the claims the kernel's and the design's own tests bound more
loosely than the README states them (the strategies and the found example are theirs)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsw.filters import SosCascade
from tests.fsw.test_filters import FEW, FS, HIGH_NOISE_GAIN, _random_state, stable_filters
from tools.design.quantize import impulse_len, quantize_cascade
from tools.design.reference import run_check


@FEW
@given(stable_filters(), st.integers(0, 2 ** 32))
def test_zero_input_output_is_exactly_zero_after_the_decay(d, seed):
    # README: "zero-input output exactly 0 once the exact response is below half an LSB"
    # (tests/fsw/test_filters.py asserts <= 1 LSB): from a random reachable state, after the
    # exact response has decayed below 1e-3 LSB (impulse_len), 200 more samples are all 0
    t = quantize_cascade(d)
    k = SosCascade(t)
    _random_state(k, t, seed)
    for _ in range(impulse_len(d.poles)):
        k.step(0)
    assert [k.step(0) for _ in range(200)] == [0] * 200


def test_high_noise_gain_example_as_printed():
    # README: "a high-Q pair behind a section's rounding: 497.6 LSB against its 513.0 LSB
    # bound, 132.0 dB" (it said 497, a truncation) -- the @example of
    # test_snr_against_exact_reference (amplitude 1, phase 0), same input construction as there
    d = HIGH_NOISE_GAIN
    t = quantize_cascade(d)
    w = np.linspace(0.0, math.pi * FS * 0.999, 4001)
    w_pk = float(w[int(np.argmax(np.abs(d.response(w))))])
    rmax = max(abs(p) for p in d.poles)
    n = min(int(4 / (1 - rmax)) + 200, 20_000)
    xs = [int(round(t.in_max * math.cos(w_pk / FS * i))) for i in range(n)]
    r = run_check(t, xs, precision=256)
    assert r.max_error_lsb == pytest.approx(497.6, abs=0.05)
    assert r.end_to_end_bound_lsb == pytest.approx(513.0, abs=0.05)
    assert r.snr_db == pytest.approx(132.0, abs=0.05)



@FEW
@given(stable_filters())
def test_dc_gain_exact_to_1e_7(d):
    # README: "numerators with their own exponent and DC gain exact to 1e-7"
    # (tests/fsw/test_filters.py::test_dc_gain_exact asserts 1e-6)
    assert quantize_cascade(d).dc_gain() == pytest.approx(d.dc_gain, rel=1e-7)
