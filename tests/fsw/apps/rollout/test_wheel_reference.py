"""The antiskid's speed reference (fsw.apps.rollout.wheel_reference): INS ground speed first, the nose
wheel cross-checked against it, no reference -> no braking."""

from __future__ import annotations

import pytest
from hypothesis import given, strategies as st

from fsw.apps.rollout.antiskid import WHEEL_LSB
from fsw.apps.rollout.wheel_reference import SOURCE_INS, SOURCE_NONE, SOURCE_NOSE, SpeedReference
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

R_MAIN, R_NOSE = 0.256, 0.2605


def counts_vx(v):
    return round(v / 0.01)


def counts_w(v, r):
    return round(v / r / WHEEL_LSB)


@given(st.floats(1.0, 60.0))
def test_ins_reference_is_the_free_rolling_main_wheel(v):
    # ref = VX / r_main in wheel counts: within half a VX count (0.005 m/s / 0.256 m =
    # 0.0195 rad/s, the INS rounding) plus one wheel count (0.005 rad/s: output rounding and
    # the Q16 factor's)
    ref = SpeedReference(R_MAIN, R_NOSE)
    out = ref.step(counts_w(v, R_NOSE), counts_vx(v), 1, 1)
    assert ref.valid and ref.source == SOURCE_INS and not ref.nose_failed
    assert abs(out * WHEEL_LSB - v / R_MAIN) <= 0.005 / R_MAIN + WHEEL_LSB


def test_nose_wheel_reading_zero_is_detected_and_ignored():
    # the review's finding: a nose sensor failing to 0 while the frame stays valid. Within the
    # 0.1 s of the up/down counter it is declared failed; the reference stays the INS speed
    ref = SpeedReference(R_MAIN, R_NOSE, fail_time_s=0.1)
    ref.settle()                                               # the learning is over (brake-on)
    ref.step(counts_w(30.0, R_NOSE), counts_vx(30.0), 1, 1)   # it agreed once
    for _ in range(99):
        ref.step(0, counts_vx(30.0), 1, 1)
    assert not ref.nose_failed
    ref.step(0, counts_vx(30.0), 1, 1)
    assert ref.nose_failed and ref.source == SOURCE_INS
    assert abs(ref.ref * WHEEL_LSB - 30.0 / R_MAIN) < 0.05
    # then the INS velocity goes too: no reference at all (the app releases the brakes)
    ref.step(0, 0, 1, 0)
    assert ref.valid == 0 and ref.source == SOURCE_NONE and ref.ref == 0


def test_a_lagging_nose_wheel_within_tolerance_is_not_a_failure():
    # decelerating at 5 m/s^2 the free-rolling nose wheel reads ~1.25 m/s fast (0.25 s lag):
    # inside 10 % + 1 m/s above 3 m/s, so not flagged; the INS stays the reference
    ref = SpeedReference(R_MAIN, R_NOSE)
    ref.settle()
    for v in (45.0, 30.0, 10.0, 3.5):
        for _ in range(500):
            ref.step(counts_w(v + 1.25, R_NOSE), counts_vx(v), 1, 1)
    assert not ref.nose_failed


def test_a_nose_wheel_not_yet_turning_at_touchdown_is_no_failure():
    # touchdown: the INS says 50 m/s, the nose wheel spins up from 0 over ~1 s
    ref = SpeedReference(R_MAIN, R_NOSE)
    ref.settle()
    for k in range(1500):
        v_nose = min(50.0, 50.0 * k / 1000)
        ref.step(counts_w(v_nose, R_NOSE), counts_vx(50.0), 1, 1)
    assert ref.nose_seen and not ref.nose_failed
    # a nose wheel that never agreed is not a fallback either
    cold = SpeedReference(R_MAIN, R_NOSE)
    cold.step(0, counts_vx(50.0), 1, 1)
    assert cold.step(0, 0, 1, 0) == 0 and cold.valid == 0


def test_the_nose_check_judges_only_against_a_learned_radius():
    # Tyres 12 % small (unloaded radius scale 0.88, the design range's end). Measured in the plant
    # (rollout_normal, plant.wheel_radius_scale=0.88, free rolling at 2.1 s): main wheels 1.123 x
    # the nominal V / AS_RE, the nose wheel 1.177 x V / AS_RN (its tyre deflects more). While the
    # conversion is being learned (touchdown to brake-on) the nose check counts nothing; once
    # learned and settled the nose agrees with the reference (1.177 / 1.123 = 1.048, inside
    # 10 % + 2 m/s), and a failed nose sensor is still caught.
    ref = SpeedReference(R_MAIN, R_NOSE, fail_time_s=0.1)
    vx = counts_vx(45.0)
    w_main = round(1.123 * 45.0 / R_MAIN / WHEEL_LSB)
    w_nose = round(1.177 * 45.0 / R_NOSE / WHEEL_LSB)
    ref.step(counts_w(45.0, R_NOSE), vx, 1, 1)          # agreed once, at nominal
    for _ in range(300):                                # 1.12 x: beyond 10 % + 2 m/s of nominal
        ref.step(w_nose, vx, 1, 1)
    assert ref.resid > ref.tol_abs + (vx * ref.k_vx * ref.k_tol >> 32)   # it does disagree
    assert not ref.nose_failed and ref.count == 0
    for _ in range(300):
        ref.learn(w_main, w_main, vx)
    ref.settle()
    for _ in range(300):
        ref.step(w_nose, vx, 1, 1)
    assert not ref.nose_failed and abs(ref.resid) < 0.05 * ref.ref
    for _ in range(100):
        ref.step(0, vx, 1, 1)
    assert ref.nose_failed


def test_without_ins_velocity_the_healthy_nose_wheel_is_the_reference():
    ref = SpeedReference(R_MAIN, R_NOSE)
    ref.step(counts_w(20.0, R_NOSE), counts_vx(20.0), 1, 1)   # agreed while the INS was there
    out = ref.step(counts_w(20.0, R_NOSE), 0, 1, 0)
    assert ref.source == SOURCE_NOSE and ref.valid
    assert abs(out * WHEEL_LSB - 20.0 / R_MAIN) < 2 * WHEEL_LSB
    assert ref.step(counts_w(20.0, R_NOSE), 0, 0, 0) == 0 and ref.valid == 0  # wheels stale too


def test_step_is_pure_and_allocation_free():
    assert_step_source_is_pure(SpeedReference.step)
    ref = SpeedReference()
    box = [0]

    def tick():
        k = box[0] = box[0] + 1
        ref.step(30000 + k % 50, 1300 + k % 7, 1, 1 if k % 3 else 0)

    assert_no_allocation(tick, n=10_000)


# -- rolling radius learned before brake-on ---------------------------------------------------

@pytest.mark.parametrize("scale", [0.9, 0.95, 1.0, 1.1])
def test_learning_converges_to_the_wheels_own_radius(scale):
    """Free-rolling main wheels of radius scale * 0.256 m at 50 m/s: the reference converges to
    their own speed within 0.1 % in 0.3 s (50-tick time constant at 50 m/s), so the antiskid's
    0.9 omega_ref target is a true 10 % slip whatever the tyre's radius."""

    ref = SpeedReference(r_main_m=0.256)
    vx = 5000                                        # 50 m/s in VX counts
    w = round(50.0 / (scale * 0.256) / WHEEL_LSB)   # the wheels' own speed, counts
    for _ in range(300):
        ref.learn(w, w, vx)
    assert ref.step(0, vx, 0, 1) == pytest.approx(w, rel=1e-3)
    assert ref.learn_ticks == 300


def test_learning_only_where_a_wheel_can_roll_free():

    ref = SpeedReference(r_main_m=0.256)
    k0 = ref.k_vx
    w_nom = round(50.0 / 0.256 / WHEEL_LSB)
    for w_left, w_right, vx in ((w_nom // 2, w_nom, 5000),      # one wheel still spinning up
                                (w_nom, w_nom, 500),            # below 10 m/s
                                (w_nom * 3, w_nom * 3, 15000)):  # above 100 m/s
        ref.learn(w_left, w_right, vx)
    assert ref.k_vx == k0 and ref.learn_ticks == 0
    for _ in range(2000):                           # a radius 14 % off still inside, clamped at 15 %
        ref.learn(round(w_nom / 1.14), round(w_nom / 1.14), 5000)
    assert ref.k_lo <= ref.k_vx <= ref.k_hi and ref.k_vx < k0
