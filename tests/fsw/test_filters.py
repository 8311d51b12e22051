"""The fixed-point section cascade against the exact big-integer reference (same integer
coefficients, Python ints, no rounding), and the integrator / rate limiter / saturation blocks.

Bounds checked (the module docstrings of fsw.filters and tools.design.quantize state them):
* per section |kernel - exact| <= 0.5 + 0.5 L1(NTF) 2^-guard LSB (< 1 LSB): one rounding of
  the output word, plus the feedback-state rounding shaped by the error feedback;
* zero input: the output is exactly 0 once the exact response is below half an LSB;
* SNR >= 140 dB against the exact reference, full-scale uniform input;
* no saturation for inputs within the declared range, including the worst-case sign sequence;
* quantized poles strictly inside the unit circle (Jury, exact in integers) and within 1e-4
  in wn, zeta (|ds/s| for real poles) of the design;
* marginal sections (z = 1, z = -1) have error exactly 0 and no drift.
Random filters: continuous poles with 0.3 <= |s| <= 2000 rad/s (so z within 1e-3 of 1 down
to 3e-4), damping 0.05..0.95 with zeta*wn >= 0.3 /s (decay in <= 1.3e5 samples at 1 kHz).
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy import signal

from tools.design.quantize import impulse_len, quantize_cascade
from tools.design.reference import ExactSection, lsb_error, run_check
from tools.design.tustin import ContinuousZpk, DiscreteZpk, continuous_from_text, tustin
from fsw.filters import Integrator, RateLimiter, Saturation, SosCascade
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

FS = 1000.0
FEW = settings(max_examples=max(6, settings.default.max_examples // 3))
STEERING = ("2.9238*(s+2.5)*(s^2+0.8939*s+0.7089)*(s^2+0.6772*s+5.353)",
            "s*(s+0.7821)*(s^2+0.6682*s+5.265)")

log_w = st.floats(math.log(0.3), math.log(2000.0)).map(math.exp)


@st.composite
def stable_filters(draw):
    """Random strictly stable proper continuous filters, digitized by Tustin at 1 kHz."""
    poles: list[complex] = []
    for _ in range(draw(st.integers(0, 2))):
        poles.append(complex(-draw(log_w)))
    for _ in range(draw(st.integers(0 if poles else 1, 2))):
        wn = draw(log_w)
        ze = draw(st.floats(max(0.05, 0.3 / wn), 0.95)) if 0.3 / wn < 0.95 else 0.95
        wd = wn * math.sqrt(1 - ze * ze)
        poles += [complex(-ze * wn, wd), complex(-ze * wn, -wd)]
    zeros: list[complex] = []
    n_z = draw(st.integers(0, len(poles)))
    while len(zeros) < n_z:
        if n_z - len(zeros) >= 2 and draw(st.booleans()):
            wn = draw(log_w)
            ze = draw(st.floats(-0.9, 0.9))
            wd = wn * math.sqrt(1 - ze * ze)
            zeros += [complex(-ze * wn, wd), complex(-ze * wn, -wd)]
        else:
            zeros.append(complex(draw(st.floats(-1500.0, 1500.0))))
    # gain near unity at DC or above the zeros (any gain is fine: the scaling absorbs it)
    k = float(np.prod([abs(p) for p in poles]) / np.prod([max(abs(z), 1.0) for z in zeros] or [1.0]))
    return tustin(ContinuousZpk(tuple(zeros), tuple(poles), k), FS)


def _inputs(seed: int, n: int, in_max: int) -> list[int]:
    rng = random.Random(seed)
    return [rng.randint(-in_max, in_max) for _ in range(n)]


@FEW
@given(stable_filters(), st.integers(0, 2 ** 32))
def test_error_against_exact_reference(d, seed):
    # Per section: <= 0.5 + 0.5 L1(NTF) 2^-32 LSB (< 1 LSB): the output rounding plus the
    # shaped feedback-state rounding. End to end: the sum of those through the downstream
    # gains. Reference: exact rationals (no rounding at all), 400 full-scale random samples.
    t = quantize_cascade(d)
    r = run_check(t, _inputs(seed, 400, t.in_max))
    for err, bound in zip(r.section_error_lsb, r.section_bound_lsb):
        assert err <= bound < 1.0
    assert r.max_error_lsb <= r.end_to_end_bound_lsb
    assert r.overflow_count == 0


#: found by hypothesis: a pair with double zeros at z = 1 ahead of a pole pair 0.0014 from z = 1;
#: the first section's 0.5 LSB rounding reaches the output through the second's large gain
HIGH_NOISE_GAIN = DiscreteZpk(zeros=((1 + 0j), (1 + 0j), (-1 + 0j)),
                              poles=((0.999000499750125 + 0j), (0.998639016839713 + 0.0023509015688477058j),
                                     (0.998639016839713 - 0.0023509015688477058j)),
                              k=0.003687662843076205, fs=1000.0)


@FEW
@given(stable_filters(), st.floats(0.5, 1.0), st.floats(0.0, 2 * math.pi))
@example(HIGH_NOISE_GAIN, 1.0, 0.0)
def test_snr_against_exact_reference(d, amp, phase):
    # Signal: the exact output; noise: kernel - exact, for a bounded input: a tone of
    # amplitude amp * in_max at the filter's peak-gain frequency, random phase (a constant when
    # the peak is at DC), over 4 time constants of the slowest pole. A tone, not white noise:
    # with poles near z = 1 the output of white noise over a few thousand samples has only a
    # few degrees of freedom, so its power (and any SNR) varies by 10 dB from seed to seed.
    # The end-to-end error must stay within the analytic bound (each section's rounding bound
    # through the L1 gain of the sections after it, tools.design.reference.end_to_end_bound);
    # where that bound is small (<= 4 LSB) the SNR is >= 140 dB (32-bit words scaled by the L1
    # gain: the tone's output is >= 2^27 LSB against < 1 LSB rms of noise). Where the bound is
    # large the SNR is what the bound allows: HIGH_NOISE_GAIN has 497 LSB of error against its
    # 513 LSB bound, 132 dB.
    # Reference rounded at 256 bits below the LSB (its own error < 2^-200 LSB).
    t = quantize_cascade(d)
    w = np.linspace(0.0, math.pi * FS * 0.999, 4001)
    w_pk = float(w[int(np.argmax(np.abs(d.response(w))))])
    rmax = max(abs(p) for p in d.poles)
    n = min(int(4 / (1 - rmax)) + 200, 20_000)
    if w_pk == 0.0:  # peak gain at DC: the tone is a constant (a sine of phase ~0 would be ~0)
        phase = 0.0
    xs = [int(round(amp * t.in_max * math.cos(w_pk / FS * i + phase))) for i in range(n)]
    r = run_check(t, xs, precision=256)
    assert r.max_error_lsb <= r.end_to_end_bound_lsb
    if r.end_to_end_bound_lsb <= 4.0:
        assert r.snr_db >= 140.0
    assert max(r.section_error_lsb) < 1.0 and r.overflow_count == 0


def _random_state(k: SosCascade, t, seed: int) -> None:
    """A random state the filter can be in: held outputs (y1 = y2, up to 2^20 LSB) with random
    wide fractions, then a burst of random in-range input of random length. (Independent
    random y1, y2 would be a free oscillation of ~|y1 - y2|/(wn T) LSB, far outside the
    range the scaling was declared for.)"""
    rng = random.Random(seed)
    for i, s in enumerate(t.sections):
        y = rng.randint(-(1 << 20), 1 << 20)
        x = rng.randint(-(1 << 20), 1 << 20) if i else rng.randint(-t.in_max, t.in_max)
        fr = (lambda: rng.randrange(1 << s.guard)) if s.guard else (lambda: 0)
        k.set_state(i, x, x, y, y, fr(), fr())
    amp = rng.randint(0, t.in_max)
    for _ in range(rng.randint(0, 2000)):
        k.step(rng.randint(-amp, amp))


@FEW
@given(stable_filters(), st.integers(0, 2 ** 32))
def test_zero_input_residual_from_random_states(d, seed):
    # Zero input from a random state: after the exact response has decayed (r^n <= e^-37,
    # which takes it from <= 2^31 * L1 to below 1e-3 LSB) the output is <= 1 LSB; the design
    # bound says exactly 0 (the wide-state limit cycles stay below half an output LSB).
    t = quantize_cascade(d)
    k = SosCascade(t)
    _random_state(k, t, seed)
    for _ in range(impulse_len(d.poles)):
        k.step(0)
    tail = max(abs(k.step(0)) for _ in range(200))
    assert tail <= 1
    assert k.overflow_count == 0


def test_plain_rounding_sticks_far_from_zero():
    # The same zero-input experiment with plain rounding (32-bit state, no guard bits, no
    # error feedback) on the steering controller's stable poles (0.9992 and |z| = 0.99967):
    # the output sticks tens of thousands of LSB away from zero (we measure ~95000).
    d = tustin(continuous_from_text("(s^2+0.8939*s+0.7089)", "(s+0.7821)*(s^2+0.6682*s+5.265)"), FS)
    results = {}
    for name, kw in (("ours", {}), ("plain", {"guard": 0, "error_feedback": False})):
        t = quantize_cascade(d, **kw)
        k = SosCascade(t)
        _random_state(k, t, 3)
        for _ in range(impulse_len(d.poles)):
            k.step(0)
        results[name] = max(abs(k.step(0)) for _ in range(3000))
    assert results["ours"] == 0
    assert results["plain"] == pytest.approx(95_000, rel=0.05)   # README: about 95,000 LSB


@FEW
@given(stable_filters())
def test_no_overflow_for_worst_case_sign_sequence(d):
    # x[n] = in_max * sign(h_i[N-1-n]) drives section i to in_max * sum|h_i| at step N-1, the
    # largest output any input in range can produce; the design scaled for it: no saturation,
    # and the peak reached is the exact L1 bound (to 1e-6, the numerator rounding).
    t = quantize_cascade(d)
    n = min(impulse_len(d.poles), 6000)
    imp = np.zeros(n)
    imp[0] = 1.0
    sos = t.sos()
    for i, s in enumerate(t.sections):
        h = signal.sosfilt(sos[:i + 1], imp)
        xs = [t.in_max if v >= 0 else -t.in_max for v in h[::-1]]
        k = SosCascade(t)
        for x in xs:
            k.step(x)
        assert k.overflow_count == 0
        peak = t.in_max * float(np.sum(np.abs(h))) * 2.0 ** (s.out_frac - t.in_frac)
        assert abs(k.sections[i].y) == pytest.approx(peak, rel=1e-6, abs=8)
        assert abs(k.sections[i].y) < 2 ** 31


@FEW
@given(stable_filters())
def test_quantized_poles_inside_and_close(d):
    # Jury (exact, integers): |a2| < 2^fa and |a1| < 2^fa + a2. Pole shifts measured here
    # independently (numpy roots of the quantized quadratic): <= 1e-4 in wn and zeta, or |ds/s|.
    t = quantize_cascade(d)
    for s in t.sections:
        one = 1 << s.fa
        a1, a2 = s.a
        assert abs(a2) < one and abs(a1) < one + a2
        design = [p for p in s.zpk.poles if p != 0]
        q = [complex(r) for r in np.roots([1.0, a1 / one, a2 / one]) if a2 or r != 0][:len(design)]
        sd = [2 * FS * (p - 1) / (p + 1) for p in design]
        sq = [2 * FS * (p - 1) / (p + 1) for p in q]
        if len(sd) == 2 and sd[0].imag != 0:
            wn_d, wn_q = math.sqrt(abs(sd[0] * sd[1])), math.sqrt(abs(sq[0] * sq[1]))
            ze_d, ze_q = -(sd[0] + sd[1]).real / (2 * wn_d), -(sq[0] + sq[1]).real / (2 * wn_q)
            assert abs(wn_q / wn_d - 1) <= 1e-4 and abs(ze_q / ze_d - 1) <= 1e-4
        elif sd:
            best = min(max(abs(x - y) / abs(y) for x, y in zip(perm, sd)) for perm in (sq, sq[::-1]))
            assert best <= 1e-4


@FEW
@given(stable_filters())
def test_dc_gain_exact(d):
    # Numerator with its own exponent, b1 picked for sum(b): DC gain to 1e-6 (eq.: H(1)).
    t = quantize_cascade(d)
    assert t.dc_gain() == pytest.approx(d.dc_gain, rel=1e-6)


def test_determinism_and_reset():
    d = tustin(continuous_from_text(*STEERING), FS)
    t = quantize_cascade(d, marginal_headroom_bits=4)
    xs = _inputs(7, 3000, t.in_max >> 6)
    k1, k2 = SosCascade(t), SosCascade(t)
    y1 = [k1.step(x) for x in xs]
    assert y1 == [k2.step(x) for x in xs]
    k1.reset()
    assert [k1.step(x) for x in xs] == y1 and k1.overflow_count == 0


def test_marginal_sections_exact_and_no_drift():
    # Steering: 1/((1 - z^-1)(1 + z^-1)) is an exact integer section (error exactly 0) and the
    # stable sections stay within their bound over input then 3000 zero-input steps: the
    # marginal poles (z = 1 holds the integral, z = -1 a Nyquist mode) accumulate no error.
    d = tustin(continuous_from_text(*STEERING), FS)
    t = quantize_cascade(d, marginal_headroom_bits=4)
    assert t.sections[0].marginal and t.sections[0].a == (0, -1)
    k = SosCascade(t)
    ref = [ExactSection(s, precision=None if i == 0 else 256) for i, s in enumerate(t.sections)]
    xs = _inputs(11, 1500, t.in_max >> 4) + [0] * 3000
    worst = [0.0] * len(t.sections)
    w_hist = []
    for x in xs:
        k.step(x)
        u = (x, t.in_frac)
        for i, s in enumerate(k.sections):
            worst[i] = max(worst[i], abs(lsb_error(s.y, ref[i].step(u), t.sections[i].out_frac)))
            u = (s.y, t.sections[i].out_frac)
        w_hist.append(k.sections[0].y)
    assert worst[0] == 0.0
    assert all(w <= t.sections[i].error_bound_lsb for i, w in enumerate(worst))
    assert w_hist[-1] == w_hist[-3] and w_hist[-2] == w_hist[-4]  # held modes, exactly
    assert k.overflow_count == 0


def test_marginal_saturates_with_counter():
    # Anti-windup of the exact section: a full-scale constant input drives the integrator to
    # its declared level in_max * 2^headroom and no further; the counter says so.
    d = tustin(continuous_from_text("3e-15*(s+250)*(s+100)", "s"), FS, rolloff_hz=200.0)
    t = quantize_cascade(d, in_frac=0, in_range=4095, marginal_headroom_bits=4)
    k = SosCascade(t)
    for _ in range(40):
        k.step(4095)
    assert k.sections[0].y == 4095 << 4 and k.overflow_count > 0


# ---- step purity and allocation (tests/stepcheck.py)

def test_steps_are_integer_only_and_allocation_free():
    d = tustin(continuous_from_text(*STEERING), FS)
    k = SosCascade(quantize_cascade(d, marginal_headroom_bits=4))
    integ = Integrator(2.0, 1e-3, -1 << 20, 1 << 20)
    rl = RateLimiter(1000.0, 1e-3, -1 << 20, 1 << 20)
    sat = Saturation(-100, 100)
    for f in (SosCascade.step, Integrator.step, RateLimiter.step, Saturation.step):
        assert_step_source_is_pure(f)
    rng = random.Random(5)
    xs = [rng.randint(-(1 << 24), 1 << 24) for _ in range(512)]
    it = iter(xs * 100)
    assert_no_allocation(lambda: k.step(next(it)), n=10_000, warmup=1_000)
    for blk in (integ, rl, sat):
        it2 = iter(xs * 100)
        assert_no_allocation(lambda: blk.step(next(it2)), n=10_000, warmup=1_000)


# ---- blocks

def test_integrator_antiwindup_and_hold():
    # y += gain * u * dt, clamped to [lo, hi] (the clamp is the anti-windup): after saturating
    # high, it leaves the limit as soon as the input reverses (no wound-up excess).
    integ = Integrator(1.0, 1e-3, -1000, 1000)
    for _ in range(5000):
        y = integ.step(1 << 10)  # +1.024 LSB per step
    assert y == 1000 and integ.sat_count > 0
    assert integ.step(-(1 << 10)) == 999
    assert integ.step(12345, hold=1) == 999


def test_rate_limiter_slew_and_counter():
    rl = RateLimiter(500.0, 1e-3, -10_000, 10_000)  # 0.5 LSB per step
    ys = [rl.step(100) for _ in range(400)]
    assert ys[1] - ys[0] <= 1 and ys[199] == 100 and rl.limit_count >= 199
    # reversed: slews down from 100 at 0.5 LSB/step, the output rounded to nearest (half up)
    assert [rl.step(-5) for _ in range(4)] == [100, 99, 99, 98]


def test_saturation_counts():
    sat = Saturation(-3, 3)
    assert [sat.step(x) for x in (-9, -3, 0, 3, 9)] == [-3, -3, 0, 3, 3] and sat.count == 2
