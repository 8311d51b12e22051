"""The seed 003 fixed-point laws against the float reference ``tools.mrv.reference`` (same
generated tables, same sensor words), plus integer-only and allocation-free proofs.

Bounds (stated in the modules' docstrings): fast loop elevons <= 5e-6 rad, slow loop rate
commands <= 2e-6 rad/s, guidance angle commands <= 5e-4 rad against the reference (its division
by the interpolated cfbz_aoatk vs the flight code's reciprocal table) and <= 2e-6 rad against
a float evaluation with the same reciprocal table; CORDIC Euler angles <= 2 LSB of ANGLE_Q.
"""

from __future__ import annotations

import gc
import math

import numpy as np
from hypothesis import given, settings, strategies as st

from fsw.apps.mrv.controller import MrvController
from fsw.apps.mrv.fast_loop import DET_MAX_NONE, DET_NONE, FastLoop
from fsw.apps.mrv.flow import FlowAngles
from fsw.apps.mrv.guidance import Guidance
from fsw.apps.mrv.modes import GUIDE
from fsw.apps.mrv.quotient import ratio
from fsw.apps.mrv.scales import ANGLE_Q, DEFL_Q, NMAT_Q, RATE_Q
from fsw.apps.mrv.slow_loop import CONSTANT, SlowLoop
from fsw.apps.mrv import scales
from plant_sim.mrv.params import EARTH_RADIUS_FT, G0_FPS2, GEOMETRY, MASS
from tests.fsw.apps.mrv.states import DEG, flight_states, measurement
from fsw.apps.mrv.recorder import CommandRecorder
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure
from tools.mrv.reference import ControllerConfig, DIReference, _flow, euler_alpha_beta

VEC3 = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)


#: one chain for the property tests (building the 50 tables takes ~0.3 s); every test sets
#: the state it reads before stepping
_CHAIN = MrvController()


def _fresh() -> MrvController:
    c = _CHAIN
    c.modes.phase = GUIDE
    c.beta_cmd, c.beta_from_cmd, c.phi_cmd = 0, True, 0
    c.slow_loop.configure(1.0, 2, 0, 3.0)
    for i in range(3):
        c.fast_loop.w_cmd[i] = 0
    return c


def _controller(wd) -> MrvController:
    c = _fresh()
    c.locate(wd["u"], wd["v"], wd["w"])
    c.fast(wd["p"], wd["q"], wd["r"], wd["qbar"], wd["h"], True, True)
    return c


def test_vehicle_constants_match_the_plant():
    # flight code may not import the plant: its copies of the notes' table checked here
    assert scales.MASS_SLUG == MASS.mass_slug
    assert scales.INERTIA_SLUG_FT2 == (MASS.ixx_slug_ft2, MASS.iyy_slug_ft2, MASS.izz_slug_ft2)
    assert math.isclose(scales.S_REF_FT2, GEOMETRY.s_ref_ft2, rel_tol=1e-15)
    assert scales.L_REF_FT == GEOMETRY.l_ref_ft
    assert math.isclose(scales.G_FPS2, G0_FPS2, rel_tol=1e-15)
    assert math.isclose(scales.EARTH_RADIUS_FT, EARTH_RADIUS_FT, rel_tol=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.integers(-2**60, 2**60), st.integers(-2**60, 2**60).filter(lambda d: d != 0),
       st.integers(0, 40))
def test_ratio_within_half_lsb_plus_relative(num, den, out_frac):
    from fractions import Fraction
    exact = Fraction(num, den) * 2**out_frac
    assert abs(ratio(num, den, out_frac) - exact) <= Fraction(1, 2) + abs(exact) * Fraction(1, 10**9)


@settings(max_examples=80, deadline=None)
@given(flight_states())
def test_euler_angles_within_two_lsb(wd):
    fl = FlowAngles()
    fl.euler(wd["u"], wd["v"], wd["w"], wd["c32"], wd["c33"])
    ref = euler_alpha_beta(measurement(wd))
    for got, want in zip((fl.phi, fl.alpha, fl.beta), ref):
        # angles compared on the circle: phi = +pi and -pi are the same roll (upside down,
        # c32 = 0, c33 < 0: the case hypothesis 6.100 drew)
        assert abs(math.remainder(got * ANGLE_Q.lsb - want, 2 * math.pi)) <= 2 * ANGLE_Q.lsb
    fl.locate_flow(wd["u"], wd["v"], wd["w"])
    at, pa = _flow(measurement(wd))
    assert abs(fl.alpha_t_bam * 2 * math.pi / 2**32 - at) <= 2e-9 + 2**-7 / 3000.0
    assert abs(math.remainder(fl.phi_a_bam * 2 * math.pi / 2**32 - pa, 2 * math.pi)) <= 2e-9


@settings(max_examples=60, deadline=None)
@given(flight_states(), VEC3)
def test_fast_loop_against_float(wd, wc):
    c = _fresh()
    fl = c.fast_loop
    for i in range(3):
        fl.w_cmd[i] = RATE_Q.from_float(wc[i])
    c.locate(wd["u"], wd["v"], wd["w"])
    c.fast(wd["p"], wd["q"], wd["r"], wd["qbar"], wd["h"], True, True)
    ref = DIReference()
    ref.w_cmd[:] = [RATE_Q.to_float(x) for x in fl.w_cmd]
    want = ref.fast(measurement(wd))
    got = np.array(fl.d) * DEFL_Q.lsb
    assert np.max(np.abs(got - want)) <= 5e-6
    assert fl.saturated == ref.saturated or np.max(np.abs(np.abs(want) - math.radians(20))) < 1e-5


@settings(max_examples=60, deadline=None)
@given(flight_states(), VEC3, VEC3, st.integers(1, 2), st.booleans())
def test_slow_loop_against_float(wd, k0, xc, order, constant_wn):
    c = _controller(wd)
    sl = c.slow_loop
    sl.configure(1.0, order, CONSTANT if constant_wn else 0, 3.0)
    for i in range(3):
        sl.k[i] = RATE_Q.from_float(0.3 * k0[i])
        sl.x_cmd[i] = ANGLE_Q.from_float(xc[i] * (math.pi if i == 0 else 0.3))
    cfg = ControllerConfig(outer_order=order, constant_wn=3.0 if constant_wn else 0.0)
    ref = DIReference(cfg)
    ref.k_state[:] = [RATE_Q.to_float(x) for x in sl.k]
    ref.x_cmd[:] = [ANGLE_Q.to_float(x) for x in sl.x_cmd]
    ref.u[:] = [ANGLE_Q.to_float(x) for x in c.fast_loop.u]
    c.slow(wd["u"], wd["v"], wd["w"], wd["c31"], wd["c32"], wd["c33"], wd["qbar"])
    want = ref.slow(measurement(wd), 0.01)
    assert abs(RATE_Q.to_float(sl.wn) - ref.wn) <= 1e-6
    assert np.max(np.abs(np.array(c.fast_loop.w_cmd) * RATE_Q.lsb - want)) <= 2e-6


def _guidance_with_reciprocal_table(ref: DIReference, m, beta_cmd):
    """Float guidance, as the reference but multiplying by the reciprocal tables."""
    c = ref.cfg
    tab = ref.lookup(*_flow(m))
    ix = ref.lookup.index
    hdd = c.wh_rad_s ** 2 * (c.h_cmd_ft - m.h_ft) - 2.0 * c.zh * c.wh_rad_s * m.hdot_fps
    a_d = -(hdd + c.g_fps2) + m.vh_fps ** 2 / (EARTH_RADIUS_FT + m.h_ft)
    qs = max(m.qbar_psf, 200.0) * GEOMETRY.s_ref_ft2
    al = tab[ix["aoatk_ref"]] + (c.mass_slug * m.c33 * a_d / qs - tab[ix["cfbz_ref"]]) * tab[ix["rcfbz_aoatk"]]
    be = tab[ix["aosds_ref"]] + (c.mass_slug * m.c32 * a_d / qs - tab[ix["cfby_ref"]]) * tab[ix["rcfby_aosds"]]
    lim = math.radians(10.0)
    if beta_cmd is None:
        s = min(1.0, lim / max(math.hypot(al, be), 1e-12))
        return al * s, be * s
    return min(max(al, -lim), lim), beta_cmd


@settings(max_examples=60, deadline=None)
@given(flight_states(), st.floats(-0.3, 0.3), st.booleans())
def test_guidance_against_float(wd, beta_cmd, from_cmd):
    c = _controller(wd)
    c.beta_cmd = ANGLE_Q.from_float(beta_cmd)
    c.beta_from_cmd = from_cmd
    c.guidance(wd["h"], wd["hdot"], wd["vh"], wd["c32"], wd["c33"], wd["qbar"])
    got = np.array(c.slow_loop.x_cmd[1:]) * ANGLE_Q.lsb
    ref = DIReference()
    m = measurement(wd)
    bc = ANGLE_Q.to_float(c.beta_cmd) if from_cmd else None
    ref.guidance(m, 0.0, bc)
    assert np.max(np.abs(got - ref.x_cmd[1:])) <= 5e-4
    assert np.max(np.abs(got - _guidance_with_reciprocal_table(ref, m, bc))) <= 2e-6


def test_allocation_round_trip_is_exact():
    # (5-3) from (5-5): daatk = (d_r + d_l)/2, dasds = (d_t + d_b)/2, ddatk = d_r - d_l = d_t - d_b
    fl = _fresh().fast_loop
    rng = np.random.default_rng(3)
    for _ in range(500):
        dx, dy, dz = (int(x) for x in rng.integers(-2**25, 2**25, 3))  # within +-0.125 rad
        fl.u[:] = [dx, dy, dz]
        fl._allocate()
        r, l, t, b = fl.d
        assert (r + l) == 4 * dy and (t + b) == 4 * dz          # 2 daatk in DEFL_Q = 4 dy
        assert r - l == 2 * dx and t - b == 2 * dx              # ddatk = ddsds = dx, exact


def test_saturation_counted():
    fl = _fresh().fast_loop
    n0 = fl.sat_count
    fl.u[:] = [0, ANGLE_Q.from_float(math.radians(25.0)), 0]
    fl._allocate()
    assert fl.saturated and fl.sat_count == n0 + 1
    assert fl.d[0] == fl.d[1] == DEFL_Q.from_float(math.radians(20.0))


def test_wn_schedule_reading_a():
    # (7-1) reading A: 3 below 1000 psf, 3 sqrt(qbar/1000) between, 3 sqrt(10) above 10,000 psf
    sl = _fresh().slow_loop
    for q, want in ((500.0, 3.0), (1000.0, 3.0), (4000.0, 6.0), (10000.0, 3 * math.sqrt(10)),
                    (12000.0, 3 * math.sqrt(10))):
        assert abs(RATE_Q.to_float(sl.schedule(round(q * 8))) - want) < 1e-6


def test_steps_are_integer_only():
    for f in (FastLoop.step, FastLoop.trim_step, FastLoop.zero, FastLoop._allocate,
              FastLoop._invert_n, FastLoop._u0, SlowLoop.step, SlowLoop._force, SlowLoop.schedule,
              Guidance.step, FlowAngles.euler, FlowAngles.locate_flow, MrvController.fast, MrvController.locate,
              MrvController.mode_step, MrvController.fast_at_mode,
              MrvController.slow, MrvController.guidance, CommandRecorder.record):
        assert_step_source_is_pure(f)


def test_command_recorder_records_into_its_buffers_and_counts_the_overflow():
    rec = CommandRecorder(50, capacity=3000)
    x = [ANGLE_Q.from_float(0.1), ANGLE_Q.from_float(0.05), 0]
    box = [0]

    def tick():
        box[0] += 1
        x[2] = box[0]
        rec.record(x, 12345)

    assert_no_allocation(tick, n=2000, warmup=100)      # stores into arrays made at init
    assert rec.n == 2100 and rec.alpha_c[2099] == x[1] and rec.beta_c[2099] == 2100
    for _ in range(1000):
        tick()
    assert rec.n == 3000 and rec.dropped == 100         # full: stops, counts what it drops
    out = rec.export(1000)
    assert out["period_s"] == 0.05 and len(out["alpha_c_deg"]) == 3000
    assert abs(out["phi_c_deg"][0] - 0.1 * 180 / math.pi) < 1e-4


def test_chain_allocates_nothing():
    from tests.fsw.apps.mrv.states import words
    c = _fresh()
    wd = words(9000.0, 4 * DEG, 20 * DEG, (0.1, -0.05, 0.02), 10 * DEG, 3 * DEG, 4000.0, 100_000.0,
               -100.0, 8990.0)

    def tick():
        c.locate(wd["u"], wd["v"], wd["w"])
        c.fast(wd["p"], wd["q"], wd["r"], wd["qbar"], wd["h"], True, True)
        c.slow(wd["u"], wd["v"], wd["w"], wd["c31"], wd["c32"], wd["c33"], wd["qbar"])
        c.guidance(wd["h"], wd["hdot"], wd["vh"], wd["c32"], wd["c33"], wd["qbar"])

    assert_no_allocation(tick, n=2000, warmup=100)
    gc.collect()
    n_obj = len(gc.get_objects())
    for _ in range(200):
        tick()
    assert len(gc.get_objects()) == n_obj       # no container object made by a step


@settings(max_examples=30, deadline=None)
@given(flight_states())
def test_det_n_kept_by_the_fast_loop_is_the_float_determinant(wd):
    # inv_det_min of the summary: the fast loop keeps the smallest det N it inverted
    # (fsw.mat3's exact integer determinant of the NMAT_Q entries, Q90); against the float
    # reference's N = g_a D^-1 at the same flow angles (notes: det N in [1.000, 1.008])
    c = _fresh()
    fl = c.fast_loop
    fl.det_min = DET_NONE
    fl.det_max = DET_MAX_NONE
    c.locate(wd["u"], wd["v"], wd["w"])
    c.fast(wd["p"], wd["q"], wd["r"], wd["qbar"], wd["h"], True, True)
    ref = DIReference()
    tab = ref.lookup(*_flow(measurement(wd)))
    n = np.eye(3)
    for i in range(3):
        for j in range(3):
            if i != j:
                n[i, j] = tab[ref._i_n[i][j]]
    # 1e-6: the tables are located on a BAM16 grid of the flow angles (9.6e-5 rad), the
    # off-diagonals move by up to ~0.05 /rad, and each enters det N times another (<= 0.06)
    assert abs(fl.det_min * 2.0 ** (-3 * NMAT_Q.frac_bits) - np.linalg.det(n)) <= 1e-6
    assert fl.det_max == fl.det_min                     # one inversion: inv_det_max the same det
