"""Switching function of Fig 15b (seed 000) and the strapdown roll-angle integrator.

The three-level bang-bang-off switch with hysteresis (Figures 13-17): from off, u = -1 when the
measured rate rises to pd and u = +1 when it falls to pa; u = -1 ends at pc, u = +1 at pb. The
switching dead time T_sd (eqs 29-34) is a delay line of n base ticks on the switch output.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, strategies as st

from fsw.apps.rv_roll.roll_angle import BAM32_RAD, RollAngleIntegrator
from fsw.apps.rv_roll.switching import MAX_DEAD_TICKS, RATE_Q, RollSwitchingConfig, RollSwitchingLaw
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

Q = 128  # RATE_Q counts per rad/s (2**7)


def law(pa=8.0, pb=13.0, pc=20.0, pd=25.0, n=0) -> RollSwitchingLaw:
    return RollSwitchingLaw(RollSwitchingConfig(pa, pb, pc, pd, n))


# -- thresholds and transitions ------------------------------------------------------------

def test_thresholds_are_in_rate_q():
    # the analog runs' band pa/pb/pc/pd = 8/13/20/25 rad/s, converted once at init to Q7
    lw = law()
    assert RATE_Q.frac_bits == 7 and RATE_Q.word_bits == 16
    assert (lw.pa, lw.pb, lw.pc, lw.pd) == (8 * Q, 13 * Q, 20 * Q, 25 * Q)


def test_threshold_rounds_to_nearest_lsb():
    # 8.004 rad/s is 1024.5 LSB -> nearest (ties away from zero) is 1025
    lw = law(pa=8.004)
    assert lw.pa == RATE_Q.from_float(8.004) == round(8.004 * Q + 1e-9)


def test_off_to_cw_at_pd_exactly():
    # Fig 15b: from off, u = -1 when p rises to pd (>=): one LSB below pd stays off
    lw = law()
    assert lw.step(25 * Q - 1) == 0
    assert lw.step(25 * Q) == -1
    assert lw.state == -1 and lw.u == -1


def test_cw_to_off_at_pc_exactly():
    lw = law()
    lw.step(25 * Q)
    assert lw.step(20 * Q + 1) == -1  # one LSB above pc: still firing (hysteresis)
    assert lw.step(20 * Q) == 0


def test_off_to_ccw_at_pa_exactly():
    lw = law()
    assert lw.step(8 * Q + 1) == 0
    assert lw.step(8 * Q) == 1


def test_ccw_to_off_at_pb_exactly():
    lw = law()
    lw.step(8 * Q)
    assert lw.step(13 * Q - 1) == 1
    assert lw.step(13 * Q) == 0


@pytest.mark.parametrize("p", [20 * Q + 1, 22 * Q, 25 * Q - 1, 25 * Q, 40 * Q])
def test_hysteresis_holds_cw_between_pc_and_above(p):
    # once on (u = -1), anything above pc keeps it on
    lw = law()
    lw.step(25 * Q)
    for _ in range(5):
        assert lw.step(p) == -1


@pytest.mark.parametrize("p", [8 * Q + 1, 10 * Q, 13 * Q, 20 * Q, 25 * Q - 1])
def test_hysteresis_holds_off_inside_band(p):
    # off stays off for pa < p < pd (the band (pb, pc) plus both hysteresis strips)
    lw = law()
    for _ in range(5):
        assert lw.step(p) == 0


@pytest.mark.parametrize("p", [-50 * Q, 0, 8 * Q, 13 * Q - 1])
def test_hysteresis_holds_ccw_below_pb(p):
    lw = law()
    lw.step(8 * Q)
    for _ in range(5):
        assert lw.step(p) == 1


def test_only_one_transition_per_tick():
    # from -1 a big drop to below pa goes to 0 this tick, +1 the next (state machine of Fig 15b)
    lw = law()
    lw.step(25 * Q)
    assert lw.step(0) == 0
    assert lw.step(0) == 1


# -- dead time -----------------------------------------------------------------------------

@pytest.mark.parametrize("n", [1, 2, 7, 30])
def test_dead_time_delays_by_exactly_n_ticks(n):
    # eqs 29-34: what the switch decides at tick k reaches the valve at tick k + n
    rates = [10 * Q] * 5 + [26 * Q] * 40 + [15 * Q] * 40 + [5 * Q] * 40 + [14 * Q] * 40
    ref = law()
    undelayed = [ref.step(p) for p in rates]
    lw = law(n=n)
    out = [lw.step(p) for p in rates]
    assert out[:n] == [0] * n
    assert out[n:] == undelayed[:-n]


def test_dead_time_state_carries_across_split_runs():
    # split run: the delay line is state, so two calls of half the sequence = one whole call
    rates = [10 * Q] * 3 + [26 * Q] * 10 + [15 * Q] * 10 + [5 * Q] * 10
    whole = law(n=4)
    a = [whole.step(p) for p in rates]
    split = law(n=4)
    b = [split.step(p) for p in rates[:11]]
    b += [split.step(p) for p in rates[11:]]
    assert a == b
    assert a.count(-1) > 0 and a.count(1) > 0


def test_reset_clears_state_and_delay_line():
    lw = law(n=5)
    for _ in range(10):
        lw.step(30 * Q)
    assert lw.state == -1 and lw.u == -1
    lw.reset()
    assert lw.state == 0 and lw.u == 0
    # the emptied line: no stale -1 comes out of the delay after the reset
    assert [lw.step(22 * Q) for _ in range(10)] == [0] * 10


# -- configuration -------------------------------------------------------------------------

@pytest.mark.parametrize("pa,pb,pc,pd", [
    (8, 8, 20, 25), (13, 8, 20, 25), (8, 13, 13, 25), (8, 13, 25, 20), (8, 13, 20, 20),
])
def test_config_needs_ordered_thresholds(pa, pb, pc, pd):
    with pytest.raises(ValueError, match="pa < pb < pc < pd"):
        RollSwitchingConfig(pa, pb, pc, pd)


@pytest.mark.parametrize("kw", [dict(pa=-300.0), dict(pd=256.0), dict(pd=1e6)])
def test_config_thresholds_must_fit_rate_q(kw):
    base = dict(pa=8.0, pb=13.0, pc=20.0, pd=25.0)
    base.update(kw)
    if kw.get("pa") is not None:
        base.update(pb=13.0)
    with pytest.raises(ValueError, match="outside the rate range"):
        RollSwitchingConfig(**base)


@pytest.mark.parametrize("n", [-1, MAX_DEAD_TICKS + 1])
def test_config_dead_ticks_range(n):
    with pytest.raises(ValueError, match="dead time"):
        RollSwitchingConfig(dead_ticks=n)


def test_config_extremes_accepted():
    RollSwitchingConfig(-256.0, 0.0, 1.0, RATE_Q.max_value, MAX_DEAD_TICKS)


def test_thresholds_are_ordered_as_flown_after_quantizing():
    # 8.001 and 8.003 rad/s are both 1024 LSB of 1/128 rad/s: in float pa < pb, as flown pa == pb
    # (no hysteresis). The order is checked on the integers the law compares with.
    assert RATE_Q.from_float(8.001) == RATE_Q.from_float(8.003) == 1024
    with pytest.raises(ValueError, match="as flown"):
        RollSwitchingConfig(8.001, 8.003, 20.0, 25.0)
    RollSwitchingConfig(8.0, 8.0 + RATE_Q.lsb, 20.0, 25.0)  # one LSB apart is a real hysteresis


# -- back to back with a float reference ---------------------------------------------------

def float_reference(pa, pb, pc, pd, n, rates):
    """Fig 15b as a float state machine on rad/s, with a list as the dead-time delay."""
    s, out, line = 0, [], [0] * n
    for p in rates:
        if s == 0:
            if p >= pd:
                s = -1
            elif p <= pa:
                s = 1
        elif s < 0:
            if p <= pc:
                s = 0
        elif p >= pb:
            s = 0
        if n:
            line.append(s)
            out.append(line.pop(0))
        else:
            out.append(s)
    return out


# thresholds are multiples of 1/128 rad/s so RATE_Q holds them exactly; rates are Q7 values
_thr = st.lists(st.integers(-200 * Q, 200 * Q), min_size=4, max_size=4, unique=True).map(sorted)


@given(thr=_thr, n=st.integers(0, 6),
       rates=st.lists(st.integers(RATE_Q.min_int, RATE_Q.max_int), min_size=1, max_size=300))
def test_integer_law_equals_float_reference(thr, n, rates):
    pa, pb, pc, pd = (t / Q for t in thr)
    lw = RollSwitchingLaw(RollSwitchingConfig(pa, pb, pc, pd, n))
    got = [lw.step(r) for r in rates]
    # exact agreement: every threshold and every rate is exactly representable in both
    assert got == float_reference(pa, pb, pc, pd, n, [r / Q for r in rates])


@given(thr=_thr, rates=st.lists(st.integers(-210 * Q, 210 * Q), min_size=1, max_size=200))
def test_integer_law_near_thresholds(thr, rates):
    # rates drawn near the thresholds (+-2 LSB) exercise the >= / <= boundaries
    pa, pb, pc, pd = (t / Q for t in thr)
    near = [thr[r % 4] + (r % 5) - 2 for r in rates]
    lw = RollSwitchingLaw(RollSwitchingConfig(pa, pb, pc, pd, 0))
    assert [lw.step(r) for r in near] == float_reference(pa, pb, pc, pd, 0, [r / Q for r in near])


# -- purity and allocation (DESIGN: integer only, allocation-free in step) ------------------

def test_switching_step_source_is_pure():
    assert_step_source_is_pure(RollSwitchingLaw.step)


def test_roll_angle_step_source_is_pure():
    assert_step_source_is_pure(RollAngleIntegrator.step)


class _Cursor:
    __slots__ = ("i",)

    def __init__(self) -> None:
        self.i = 0


_RATES = [((k * 7919) % 60 - 5) * Q + (k % 128) for k in range(1024)]  # -5 .. 55 rad/s, varied


@pytest.mark.parametrize("n", [0, 3])
def test_switching_step_allocates_nothing(n):
    lw = law(n=n)
    cur = _Cursor()
    rates = _RATES

    def step():
        cur.i = (cur.i + 1) & 1023
        lw.step(rates[cur.i])

    assert_no_allocation(step, n=10_000)
    # the sequence really exercised all three outputs
    seen = {lw.step(r) for r in rates}
    assert seen == {-1, 0, 1}


def test_roll_angle_step_allocates_nothing():
    integ = RollAngleIntegrator(1e-3)
    cur = _Cursor()
    rates = _RATES

    def step():
        cur.i = (cur.i + 1) & 1023
        integ.step(rates[cur.i])

    assert_no_allocation(step, n=10_000)
    assert integ.phi != 0


# -- roll angle integrator -----------------------------------------------------------------

@given(p_q7=st.integers(RATE_Q.min_int, RATE_Q.max_int), n=st.integers(1, 5000))
def test_roll_angle_after_n_ticks(p_q7, n):
    # phi = p * N * T in BAM32. Bound: each tick rounds the increment by <= 1/2 count and the
    # gain's own rounding (<= 1/2 of 2**-16 count per LSB) adds <= |p_q7| / 2**17 count per
    # tick: so |error| <= N * (0.5 + |p_q7| / 2**17) counts (1.5e-9 rad per count).
    T = 1e-3
    integ = RollAngleIntegrator(T)
    for _ in range(n):
        integ.step(p_q7)
    exact = p_q7 / Q * n * T / BAM32_RAD
    err = (integ.phi - exact + 2**31) % 2**32 - 2**31  # difference on the circle
    assert abs(err) <= n * (0.5 + abs(p_q7) / 2**17) + 1e-6


def test_roll_angle_one_revolution_wraps_exactly():
    # 2 pi rad/s for 1 s at 1 kHz is one turn: back to 0 within the per-tick rounding bound
    T = 1e-3
    p_q7 = RATE_Q.from_float(2 * math.pi)
    integ = RollAngleIntegrator(T)
    inc = integ.step(p_q7)
    for _ in range(999):
        integ.step(p_q7)
    assert integ.phi == (1000 * inc) & 0xFFFFFFFF
    turn = p_q7 / Q / (2 * math.pi)  # revolutions, p_q7 rounded to 1/128 rad/s
    expected = (turn * 2**32) % 2**32
    err = (integ.phi - expected + 2**31) % 2**32 - 2**31
    assert abs(err) <= 1000 * (0.5 + abs(p_q7) / 2**17)


def test_roll_angle_wrap_is_modulo_2_32():
    integ = RollAngleIntegrator(1e-3)
    inc = integ.step(Q)
    integ.phi = 0xFFFFFFFF - inc // 2
    assert integ.step(Q) == (0xFFFFFFFF - inc // 2 + inc) & 0xFFFFFFFF
    integ.reset()
    assert integ.phi == 0
    down = integ.step(-Q)  # negative rate wraps below zero to the top of the word
    assert down == (1 << 32) - inc or down == (1 << 32) - inc - 1 or down == (1 << 32) - inc + 1
    assert RollAngleIntegrator.to_rad(down) == pytest.approx(-1e-3, rel=1e-6)
    assert -math.pi <= RollAngleIntegrator.to_rad(1 << 31) < math.pi


@pytest.mark.parametrize("T", [0.0, -1e-3, 1.5])
def test_roll_angle_period_checked(T):
    with pytest.raises(ValueError):
        RollAngleIntegrator(T)
