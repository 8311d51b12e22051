"""Seed 001 roll-out laws: design data, stability of the improper-controller choice,
fixed point against the float reference, antiskid split, torque map, step purity."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tools.rollout import design as rc
from tools.design.tustin import continuous_from_text
from fsw.apps.rollout.antiskid import TORQUE_Q, AntiskidBrakes
from fsw.apps.rollout.brake_pressure import (friction_radius_m, torque_per_pa, DEMAND_HEADROOM_COUNTS, PRESS_FRAC, PRESS_LSB_BAR, SPOOL_FRAC, PressureLoop,
                                     TorqueToPressure)
from fsw.apps.rollout.ground_path import GroundPath
from fsw.apps.rollout.heading import PSI_FINE_BITS, PSI_FINE_LSB_RAD, HeadingControl
from fsw.apps.rollout.heading_estimate import CommandRamp, HeadingEstimator
from fsw.integral_cascade import IntegralCascade
from fsw.apps.rollout import coefficients as C
from fsw.apps.rollout.chain import ChainConfig, RolloutChain
from tests.fsw.apps.rollout.float_reference import FloatRolloutChain, FloatSeries, FloatSos
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure

pytestmark = pytest.mark.filterwarnings("ignore::scipy.linalg.LinAlgWarning")
T = 1e-3


# -- design data ---------------------------------------------------------------------------

@pytest.mark.parametrize("axis", ["steering", "brake", "rudder"])
def test_model_inversion_pairs_controller_with_plant(axis):
    # Chapter 3: C G = G_des = (2 zeta wn s + wn^2)/s^2 with wn = 3, zeta = 0.6 -> K_C K_G = 3.6.
    # Printed K are rounded to 4-5 digits and K_G to 2-3: 1 % tolerance.
    k, den, kg = rc.HEADING_AXES[axis]
    assert k * kg == pytest.approx(2 * rc.ZETA * rc.WN, rel=0.01)
    # and C G has no plant dynamics left: C(s) G(s) = 3.6 (s + 2.5)/s^2 at any s (to 1 %)
    c = rc.heading_continuous(axis)
    g = continuous_from_text(rc.PLANT_NUM[axis], rc.PLANT_DEN)
    for s in (0.3j, 2j, 10j):
        cg = c.k * g.k * np.prod([s - z for z in c.zeros + g.zeros]) / np.prod([s - p for p in c.poles + g.poles])
        assert cg == pytest.approx(k * kg * (s + 2.5) / s ** 2, rel=1e-3)


def test_printed_labels_of_steering_and_brake_plants_are_swapped():
    # Section 3.1 prints Psi/delta_s with gain 3.76e-5 and Psi/delta_c with 1.23. The design pairs
    # each controller with the plant whose numerator its D(s) is; with those pairings K_C K_G is
    # 2 zeta wn = 3.6 on every axis, with the printed labels it would be 1.1e-4 and 1.2e5.
    for axis in ("steering", "brake", "rudder"):
        k, den, _ = rc.HEADING_AXES[axis]
        kg = continuous_from_text(rc.PLANT_NUM[axis], rc.PLANT_DEN).k
        assert k * kg == pytest.approx(2 * rc.ZETA * rc.WN, rel=1e-2)  # rudder: -12.74 x -0.28 = 3.567
        assert rc.PLANT_NUM[axis].endswith(den)          # C inverts exactly that plant's zeros
    swapped = (rc.HEADING_AXES["steering"][0] * continuous_from_text(rc.PLANT_NUM["brake"], rc.PLANT_DEN).k,
               rc.HEADING_AXES["brake"][0] * continuous_from_text(rc.PLANT_NUM["steering"], rc.PLANT_DEN).k)
    assert swapped[0] < 1e-3 and swapped[1] > 1e5


def test_ground_path_gain_is_4_over_34_not_172():
    # Section 4.2: printed PM 67.7 deg at 1.23 rad/s, closed-loop polynomial s^2+3s+4 and the
    # 1 kHz discrete gain 0.11751 (z-0.9993); C_y = 172 (s+0.68)/(s+3) matches none of them.
    G = control.tf([34], [1, 0.68, 0])
    for gain, pm_ok in ((rc.GROUND_PATH_GAIN, True), (172.0, False)):
        L = control.tf([gain, gain * 0.68], [1, 3]) * G
        _, pm, _, wc = control.margin(L)
        if pm_ok:
            assert pm == pytest.approx(67.7, abs=0.05) and wc == pytest.approx(1.23, abs=0.005)
        else:
            assert pm < 5 and wc > 50
    d1k = rc.ground_path_discrete(1000.0)
    assert d1k.k == pytest.approx(0.11751, abs=5e-6)          # printed to 5 digits
    assert d1k.zeros[0].real == pytest.approx(0.9993, abs=5e-5)
    d = rc.ground_path_discrete()                             # what flies: 100 Hz
    assert d.k == pytest.approx(0.11630, abs=5e-6)
    assert d.zeros[0].real == pytest.approx(0.99322, abs=5e-6)
    assert d.poles[0].real == pytest.approx(0.97044, abs=5e-6)


def test_brake_torque_map_constant():
    # Section 2.3.1 with Table 4.3 and Nd = 2: k = 0.35 * 4 pi 0.01^2 * L_dT. L_dT is the
    # torque arm of a uniform pressure over the annulus 0.08..0.15 m, per face: int r dA / A * ...
    # here by quadrature (4/3 (R^3 - r^3)/(R^2 - r^2) = 2 int r^2 dr / int r dr), times Nd = 2.
    r = np.linspace(0.08, 0.15, 20001)
    arm = 2.0 * np.trapezoid(r ** 2, r) / np.trapezoid(r, r)
    assert friction_radius_m() == pytest.approx(arm * 2, rel=1e-8)
    assert friction_radius_m() == pytest.approx(0.4743, abs=1e-4)
    k = torque_per_pa()
    assert k == pytest.approx(2.0857e-4, rel=1e-4)
    # Fig 2.13: a 21 bar step is ~440 N m (the plot's 2200 -> 2640 N m)
    assert 21e5 * k == pytest.approx(438, abs=1)
    # 4000 N m needs 15 + 191.8 bar, inside the 210 bar service pressure (12-bit: 0.05 bar =
    # (210 - 5)/4096 to 0.1 %, so the printed "21 bar" is 210 bar)
    assert 15 + 4000 / k / 1e5 == pytest.approx(206.8, abs=0.1)
    assert PRESS_LSB_BAR == pytest.approx((210 - 5) / 4096, rel=1e-3)


def test_pressure_loop_fill_phase_aims_just_past_contact():
    # below P_ztp + 2 bar (pistons still travelling) the loop aims at P_ztp + 5 bar whatever the
    # demand, so the spool is nearly closed when the pistons reach the disks; above, the full
    # demand applies at once
    pl, full = PressureLoop(C.PRESSURE), PressureLoop(C.PRESSURE)
    for _ in range(50):
        a = pl.step(3000 << PRESS_FRAC, 300)          # 15 bar measured, 150 bar demanded
        b = full.step(400 << PRESS_FRAC, 300)         # what the fill target (20 bar) gives
    assert a == b
    c = PressureLoop(C.PRESSURE)
    assert c.step(3000 << PRESS_FRAC, 400) > a        # past the fill threshold: full error


def test_torque_to_pressure_map_in_fixed_point():
    m = TorqueToPressure()
    q = PRESS_LSB_BAR / (1 << PRESS_FRAC)
    assert m.step(0) * q == pytest.approx(15.0, abs=q)
    t = TORQUE_Q.from_float(1000.0)
    assert m.step(t) * q == pytest.approx(15 + 1000 / m.k_nm_per_pa / 1e5, abs=2 * q)
    # capped 100 counts (5 bar) below the transducer top, so the loop can always see its demand
    assert m.step(TORQUE_Q.from_float(4000.0)) == (4095 - DEMAND_HEADROOM_COUNTS) << PRESS_FRAC
    assert (4095 - DEMAND_HEADROOM_COUNTS) * PRESS_LSB_BAR == pytest.approx(199.75)


# -- stability with the roll-off choice, and what z = -1 does --------------------------------

def _plant_zpk(axis):
    c = continuous_from_text(rc.PLANT_NUM[axis], rc.PLANT_DEN)
    z, p, k = list(c.zeros), list(c.poles), c.k
    if rc.ACTUATOR_NUM[axis]:
        a = continuous_from_text(rc.ACTUATOR_NUM[axis], rc.ACTUATOR_DEN[axis])
        z, p, k = z + list(a.zeros), p + list(a.poles), k * a.k
    return z, p, k


def _closed_loop_w_poles(axis, rolloff_hz):
    """Closed-loop poles in the w-plane (z = (1 + wT/2)/(1 - wT/2)) of the controller with a
    Tustin-digitized plant: then everything is exact root by root; |z| < 1 iff Re w < 0."""
    from tools.design.tustin import with_rolloff
    c = with_rolloff(rc.heading_continuous(axis), 1000.0, rolloff_hz)
    z, p, k = _plant_zpk(axis)
    num = np.real(k * c.k * np.poly(list(c.zeros) + z))
    den = np.real(np.poly(list(c.poles) + p))
    char = np.polyadd(den, num)
    return np.roots(char)


def _loop_zoh(axis, rolloff_hz):
    z, p, k = _plant_zpk(axis)
    gd = control.c2d(control.ss(control.zpk(z, p, k)), T, "zoh")
    d = rc.heading_discrete(axis, rolloff_hz)
    return control.ss(control.zpk(list(d.zeros), list(d.poles), d.k, dt=T)) * gd


@pytest.mark.parametrize("axis,pm_min", [("steering", 45.0), ("brake", 54.0), ("rudder", 56.5)])
def test_heading_loops_stable_with_rolloff(axis, pm_min):
    # Sections 3.2-3.4 report PM 45.4 / 55.2 / 49.5 deg (the last with another rudder
    # actuator); our 200 Hz roll-off costs 0.2 deg at the 4.1 rad/s crossover, the ZOH plant
    # and 1 kHz sampling another ~0.1 deg, so steering keeps the 45 deg of chapter 3 (at 20 Hz
    # it would be 43.4). Plain Tustin with its z = -1 pole: 45.3 / 55.2 / 58.8, but a closed-loop
    # pole stays within 1e-5 of z = -1 (see the next test).
    w = _closed_loop_w_poles(axis, rc.HEADING_ROLLOFF_HZ)
    zp = (1 + w * T / 2) / (1 - w * T / 2)
    assert max(w.real) < 0, f"unstable closed-loop pole {w[np.argmax(w.real)]}"
    assert max(abs(zp)) < 1 - 1e-5
    L = _loop_zoh(axis, rc.HEADING_ROLLOFF_HZ)
    freq = np.logspace(0, 1.2, 4000)
    h = L(np.exp(1j * freq * T))
    i = np.where(np.diff(np.sign(np.abs(h) - 1)))[0][-1]
    pm = 180 + math.degrees(np.angle(h[i]))
    assert pm > pm_min
    # the Nyquist mode: with the roll-off no closed-loop pole is near z = -1
    poles = np.linalg.eigvals(control.feedback(L, 1).A)
    assert min(abs(poles + 1)) > 0.5


@pytest.mark.parametrize("axis", ["steering", "brake", "rudder"])
def test_plain_tustin_leaves_an_undamped_nyquist_mode(axis):
    # Without the roll-off the controller's z = -1 pole stays in the closed loop, within
    # 1e-5 of the unit circle at z = -1: an undamped 500 Hz mode that any quantization can
    # push outside (we measure |p| - 1 between -1e-6 and +2e-7 depending on the axis).
    L = _loop_zoh(axis, None)
    poles = np.linalg.eigvals(control.feedback(L, 1).A)
    q = poles[np.argmin(abs(poles + 1))]
    assert abs(q + 1) < 1e-5


# -- fixed point against the float reference -----------------------------------------------

def _run_pair(fixed: IntegralCascade, flt: FloatSeries, xs, in_lsb, out_lsb):
    errs = []
    for x in xs:
        y = fixed.step(x)
        yf = flt.step(x * in_lsb)
        errs.append(abs(y * out_lsb - yf) / out_lsb)
    return max(errs)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.integers(-300, 300), min_size=50, max_size=50), st.integers(1, 200))
def test_heading_steering_fixed_vs_float(levels, hold):
    # Heading error staircase (100 Hz INS held at 1 kHz), integrator + 3 sections: the error
    # is the output rounding (0.5 LSB) plus the coefficient quantization (Q2.30, pole shifts
    # < 1e-4) acting on the integrated error; bound 2 output LSB (1e-4 rad) for errors up to 0.03 rad.
    hc = HeadingControl(C.HEADING_STEERING, C.HEADING_BRAKE, C.HEADING_RUDDER)
    flt = FloatSeries(rc.heading_discrete("steering"), hc.steer.table.out_max * 1e-4)
    xs = [v for v in levels for _ in range(10 + hold % 7)]
    assert _run_pair(hc.steer, flt, [x << PSI_FINE_BITS for x in xs], PSI_FINE_LSB_RAD, 1e-4) <= 2.0


def test_pressure_fixed_vs_float_and_antiwindup():
    # Pressure errors of +-1..200 counts: within 2 spool LSB of the law (2**-8 * 0.02 um);
    # then a large error saturates the spool at +0.5 mm and the integrator stops at its clamp: when the
    # error reverses the spool leaves the limit at once (no windup).
    pl = PressureLoop(C.PRESSURE)
    lsb_out = 2e-8 / (1 << SPOOL_FRAC)
    flt = FloatSeries(rc.pressure_discrete(), 0.5e-3)
    rng = np.random.default_rng(1)
    xs = [int(v) << PRESS_FRAC for v in rng.integers(-200, 200, 300).repeat(5)]
    assert _run_pair(pl.ctl, flt, xs, 5000.0 / (1 << PRESS_FRAC), lsb_out) <= 2.0
    pl.ctl.reset()
    for _ in range(3000):
        pl.step(4000 << PRESS_FRAC, 400)   # 20 bar measured: past the fill phase
    assert pl.ctl.y == pl.ctl.out_max and pl.ctl.sat_count > 0
    assert pl.ctl.w == pl.ctl.w_max        # clamped where it alone holds the travel
    pl.step(0, 4000)
    assert pl.ctl.y < pl.ctl.out_max          # leaves the limit on the first tick
    # then the integral action (3e-15 * 250 * 100 = 7.5e-11 m/(Pa s), 1.5 mm/s for this
    # 200 bar error) takes the spool to zero in 0.5 mm / 1.5 mm/s = 0.33 s (+10 % for the
    # proportional part, which helps): a wound-up integrator would need far longer
    n = 0
    while pl.ctl.y > 0:
        pl.step(0, 4000)
        n += 1
    assert n * T == pytest.approx(0.333 - 0.021 / 1.5, abs=0.02)


def test_ground_path_fixed_vs_float_and_limit():
    gp = GroundPath(C.GROUND_PATH)
    flt = FloatSos(rc.ground_path_discrete())
    worst = 0.0
    for k in range(600):
        y = int(800 * math.sin(k / 40.0))      # +-0.8 m offset
        u = gp.step(y)
        uf = flt.step(-y * 1e-3) / PSI_FINE_LSB_RAD
        if abs(uf) < gp.lim:
            worst = max(worst, abs(u - uf))
    assert worst <= 1.0                         # 0.5 LSB rounding + coefficients
    for _ in range(500):
        gp.step(5000)                           # 5 m right of the centre line
    assert gp.psi_cmd == -gp.lim and gp.lim == round(math.radians(1) / PSI_FINE_LSB_RAD)


def test_rudder_pushes_the_nose_the_same_way_as_steering():
    # heading error positive (nose must go right): steering > 0, delta_c > 0, rudder < 0
    # (150 counts: with the three axes on, each runs on a third of it, 50 counts)
    hc = HeadingControl(C.HEADING_STEERING, C.HEADING_BRAKE, C.HEADING_RUDDER)
    for _ in range(200):
        hc.step(150, 0, 7)
    assert hc.shared == 50
    assert hc.delta_s > 0 and hc.dc > 0 and hc.delta_r < 0


# -- antiskid ------------------------------------------------------------------------------

def test_antiskid_split_never_exceeds_the_slip_limit():
    a = AntiskidBrakes()
    n = 36400                                      # nose wheel 182 rad/s
    for _ in range(50):
        a.step(int(n * 0.88), int(n * 0.95), n, TORQUE_Q.from_float(3000.0), 1)
    # left wheel slips 12 % > 10 %: its allowance falls; the right wheel may not get more
    # than its own allowance whatever delta_c asks
    assert a.t_left <= a.as_l and a.t_right <= a.as_r
    assert a.t_right - a.t_left <= TORQUE_Q.from_float(3000.0)
    a.step(n, n, n, 0, 0)
    assert a.t_left == a.t_right == 0             # before brake-on: released


def _wheel_sim(mu_peak, n=4000, kp=60.0, ki=1500.0):
    """One main wheel on a decelerating aircraft, tyre force saturating at mu Fz (test model)."""
    a = AntiskidBrakes(kp_nm_per_rad_s=kp, ki_nm_per_rad=ki)
    v, w, tb = 50.0, 50.0 / 0.275, 0.0
    fz, r, iw, cs = 18900.0, 0.275, 20.0, 2.0e5
    slips, locked = [], False
    for _ in range(n):
        wn = int(round(v / r / 0.005))
        a.step(int(round(w / 0.005)), int(round(w / 0.005)), wn, 0, 1)
        tdem = a.t_left * TORQUE_Q.lsb
        tb += (tdem - tb) * T / 0.02               # pressure loop ~50 rad/s
        s = max(0.0, 1 - w * r / v)
        fx = min(cs * s, mu_peak * fz) if s < 0.2 else mu_peak * fz * (1 - 0.5 * (s - 0.2))
        w = max(0.0, w + T * (fx * r - tb) / iw)
        v -= T * 2 * fx / 4536
        slips.append(s)
        locked |= w < 0.05 * v / r
    return np.array(slips), locked


@pytest.mark.parametrize("mu", [0.8, 0.3, 0.1])
def test_antiskid_holds_slip_near_target_without_lock(mu):
    # Test-only wheel model (linear tyre 2e5 N per unit slip saturating at mu Fz, falling
    # beyond 20 % slip; lagged pressure loop). Dry 0.8 cannot lock at 4000 N m (mu Fz r =
    # 4158 N m): slip stays below the target; wet 0.3 and icy 0.1: slip settles to 0.1 +- 0.03.
    slips, locked = _wheel_sim(mu)
    assert not locked
    late = slips[2000:]
    if mu >= 0.8:
        assert late.max() < 0.13
    else:
        assert abs(late.mean() - 0.1) < 0.03 and late.max() < 0.2


# -- purity ------------------------------------------------------------------------------

def _chain_steps():
    ch = RolloutChain(ChainConfig(), C)
    state = {"k": 0}

    def ctl():
        k = state["k"] = state["k"] + 1
        ch.step_control((k % 300 - 150) << PSI_FINE_BITS, 36000, 35900, 36400, 300 + k % 40, 310, 1, 7, 1, 1)

    def gd():
        state["k"] += 1
        ch.step_guidance(state["k"] % 2000 - 1000)
    return ch, ctl, gd


def test_steps_are_pure_and_allocation_free():
    ch, ctl, gd = _chain_steps()
    for f in (IntegralCascade.step, AntiskidBrakes.step, TorqueToPressure.step, PressureLoop.step,
              PressureLoop.release, HeadingControl.step, GroundPath.step, RolloutChain.step_control,
              RolloutChain.step_guidance, HeadingEstimator.step, CommandRamp.step, CommandRamp.command):
        assert_step_source_is_pure(f)
    assert_no_allocation(ctl, n=10_000)
    assert_no_allocation(gd, n=10_000)


def test_float_reference_has_the_chain_interface():
    fx, fl = RolloutChain(ChainConfig(), C), FloatRolloutChain(ChainConfig(), C)
    for name in ("step_guidance", "step_control", "reset_guidance", "saturations", "psi_cmd", "dc",
                 "t_left", "t_right", "p_dem_left", "p_dem_right", "xv_left", "xv_right",
                 "delta_s", "delta_r"):
        assert hasattr(fx, name) and hasattr(fl, name)
    # same inputs, same wire outputs over 3 s (centre line: psi_cmd = 0 exactly in both, and the
    # axes engage on the centre line, so the engagement transition stays 0 (its own float bound:
    # test_heading_reference.py); the heading then steps on the measurement side, and only the
    # kernels' quantization differs): steering to 2 LSB as the single controller; the
    # rudder to 5 LSB (0.5 mrad; the README's "2 LSB" holds for steering and the spools only):
    # its gain is 4.4x steering's (12.74 against 2.92), and with the 200 Hz roll-off the
    # quantized cascade's coefficient error (Q2.30) acting on the integrated error grows with
    # it (measured 5 LSB on outputs of ~2200 counts)
    for k in range(3000):
        for ch in (fx, fl):
            if k % 10 == 0:
                ch.step_guidance(0)
            ch.step_control((20 << PSI_FINE_BITS) if k >= 100 else 0, 36000, 35800, 36400, 320, 330,
                            1 if k > 500 else 0, 7, 1, 1)
        assert abs(fx.delta_s - fl.delta_s) <= 2 and abs(fx.delta_r - fl.delta_r) <= 5
        # spools: the measured pressure is frozen here (open loop), so the pressure integrators
        # accumulate the sub-count differences of the demand (torque map and antiskid rounding,
        # 2**-8 count) and ramp to the 25000-count travel at ~1.5 mm/s; both reach the limit
        # on the same tick (measured: 1 count apart at most), bound 2 LSB (README)
        assert abs(fx.xv_left - fl.xv_left) <= 2 and abs(fx.xv_right - fl.xv_right) <= 2


def test_antiskid_allowance_rises_at_most_its_rate_and_falls_at_once():
    # brake application: the wheels turn free (error 10 % of 182 rad/s), the PI alone would ask
    # for 4000 N m within a tick; the allowance rises 10 kN m/s (10 N m per 1 ms tick), so it
    # takes 0.4 s to the limit; a wheel starting to slip takes it down in the same tick
    a = AntiskidBrakes(rise_nm_s=10000.0)
    n = 36400
    a.step(n, n, n, 0, 1)
    assert TORQUE_Q.to_float(a.as_l) == pytest.approx(10.0, abs=0.1)
    for _ in range(398):
        a.step(n, n, n, 0, 1)
        # the integrator holds while the rise limit binds (anti-windup): it never runs ahead of
        # the allowance by more than one tick of integration (1500 N m/rad x 18 rad/s x 1 ms)
        assert TORQUE_Q.to_float(a.int_l.s >> a.int_l.frac) <= TORQUE_Q.to_float(a.as_l) + 28.0
    # at most the rise rate (3990 N m after 399 ticks), and no slower than 90 % of it
    assert 0.9 * 3990.0 <= TORQUE_Q.to_float(a.as_l) <= 3990.0 + 1.0
    for _ in range(60):
        a.step(n, n, n, 0, 1)
    assert a.as_l == a.t_max
    a.step(int(n * 0.5), n, n, 0, 1)           # left wheel at 50 % slip
    assert a.as_l == 0 and a.t_left == 0
