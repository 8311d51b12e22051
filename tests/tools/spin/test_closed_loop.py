"""Closed-loop proofs of seed 002: fixed-point laws on the body-axis plant (tools.spin.sim).

Over U in [40, 70] m/s, Ixx in [0, 5] kg m^2, roll rates to 60 Hz (both directions) and any
command direction and size, with the LQR gains redesigned for each speed (design gains):

* 2B and 2R command the same fins within 2 LSB on every tick (2R in the shadow of 2B);
* where the sampled LTI loop is stable (margin 1.5 /s) and no fin command reaches its limit,
  the sim settles to its DC response (linear aero: the LTI model is then exact); for 3R that
  response is 1 (a 4 G command at 39 Hz roll needs 92 deg of fin: hypothesis found it);
* where it is unstable, the sim diverges at the LTI growth rate (within 10 %);
* the out-of-plane error changes sign with the roll direction.

Each property is a function of the law factory, so the mutation tests at the end run the same
properties against deliberately broken laws and require each to be caught.
"""

from __future__ import annotations

import cmath
import inspect
import math
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, assume, example, given, settings
from hypothesis import strategies as st

from fsw.apps.spin import laws
from plant_sim.spin.params import DEFAULT
from fsw.apps.spin.laws import FIN_Q
from tools.spin import lti, sim
from tools.spin.design import design_gains

LENIENT = [HealthCheck.too_slow, HealthCheck.filter_too_much]
STABLE_MARGIN = 1.5  # 1/s: settle-to-DC examples need growth <= -1.5 /s (8 s of sim at most)
DC_TOL = 5e-4  # |T_sim - T_lti|: e^-12 of a unit transient is 6e-6; quantization ~1e-5


def make_law(top, g, s):
    return sim.fixed_law(top, g, s.actuator.limit_rad)


def condition(hz, U, ixx, aero="linear"):
    return DEFAULT.with_(**{"vehicle.roll_hz": hz, "vehicle.U_mps": U, "vehicle.Ixx_kgm2": ixx,
                            "vehicle.aero": aero})


speeds = st.floats(40.0, 70.0)
inertias = st.floats(0.0, 5.0)
# roll rates on a 0.1 Hz grid: plain float strategies dwell on 0 and the ends of the range
rolls = st.integers(-600, 600).map(lambda k: k / 10.0)
commands = st.builds(lambda a, th: a * cmath.exp(1j * th), st.floats(0.1, 5.0), st.floats(0.0, 2 * math.pi))


# --- the properties, as functions of the law factory -----------------------------------------

def check_two_loops_agree(factory, hz, U, ixx, cmd):
    s = condition(hz, U, ixx, "atan")
    g = design_gains(s.vehicle)
    r = sim.run(s, "2B", g, cmd, 1.0, law=factory("2B", g, s), shadow=factory("2R", g, s))
    assert r.shadow_max_lsb <= 2, r.shadow_max_lsb


def check_settles_to_lti_dc(factory, top, hz, U, ixx, cmd):
    s = condition(hz, U, ixx)
    g = design_gains(s.vehicle)
    growth = lti.discrete_growth_rate(s, g, top)
    assume(growth <= -STABLE_MARGIN)
    duration = min(8.0, 12.0 / -growth)
    law = factory(top, g, s)
    r = sim.run(s, top, g, cmd, duration, law=law)
    # the law's own clamp: the fixed-point one sits 1.8e-5 deg under the plant's limit (FIN_Q
    # rounding), so a filter at the plant's limit never saw a saturated law (2B, 46.1 Hz, U 40,
    # Ixx 3, 4 G settled saturated: tests/tools/spin/test_review13_linear_range_filter.py)
    clamp = law.fin_max * FIN_Q.lsb if isinstance(law.fin_max, int) else law.fin_max
    lim = min(s.actuator.limit_rad, clamp) * (1 - 1e-9)
    assume(np.abs(r.fin_cmd.real).max() < lim and np.abs(r.fin_cmd.imag).max() < lim)  # linear range
    T = lti.dc_gain(s, g, top, discrete=True)
    got = r.steady(0.02)
    assert abs(got - T) < DC_TOL, (top, got, T)
    if top == "3R":
        assert abs(got - 1.0) < DC_TOL, got
    return got


def check_diverges_at_lti_rate(factory, top, hz, U, ixx):
    s = condition(hz, U, ixx)
    g = design_gains(s.vehicle)
    rates = np.sort(np.log(np.abs(np.linalg.eigvals(lti.complex_discrete(s, g, top).A))) / 1e-3)[::-1]
    assume(rates[0] >= 1.0 and rates[0] - rates[1] >= 2.0)
    cmd = 1e-4j  # the deviation grows from ~1e-4 G (1e2 LSB) over the run
    # linear range only: stop before a fin command reaches half the fin limit
    r = sim.run(s, top, g, cmd, min(5.0, 12.0 / rates[0]), law=factory(top, g, s),
                stop_above_fin_rad=0.5 * s.actuator.limit_rad)
    dev = r.a_stab - lti.dc_gain(s, g, top, discrete=True) * cmd
    half = len(r.t) // 2
    got = sim.growth_rate(r.t[half:], dev[half:])
    assert got == pytest.approx(rates[0], rel=0.1), (got, rates[0])


def check_out_of_plane_sign_follows_roll(factory, top, hz, U, ixx):
    s = condition(hz, U, ixx)
    g = design_gains(s.vehicle)
    assume(lti.discrete_growth_rate(s, g, top) <= -STABLE_MARGIN)
    assume(lti.discrete_growth_rate(s.with_(**{"vehicle.roll_hz": -hz}), g, top) <= -STABLE_MARGIN)
    up = check_settles_to_lti_dc(factory, top, hz, U, ixx, 0.5j)
    down = check_settles_to_lti_dc(factory, top, -hz, U, ixx, 0.5j)
    assert up.imag * down.imag < 0 and up.imag * hz > 0, (up, down)
    assert down.real == pytest.approx(up.real, abs=DC_TOL)


# --- the properties on the flight laws --------------------------------------------------------

def two_loops_agree(factory, **kw):
    @settings(max_examples=20, deadline=None, suppress_health_check=LENIENT, **kw)
    @given(hz=rolls, U=speeds, ixx=inertias, cmd=commands)
    def prop(hz, U, ixx, cmd):
        check_two_loops_agree(factory, hz, U, ixx, cmd)
    return prop


def settles(factory, tops=("2B", "2R", "3B", "3R"), **kw):
    @settings(max_examples=30, deadline=None, suppress_health_check=LENIENT, **kw)
    @given(top=st.sampled_from(tops), hz=rolls, U=speeds, ixx=inertias, cmd=commands)
    @example(top=tops[0], hz=39.0, U=40.0, ixx=4.0, cmd=0.1 + 0.0j)  # in range; 4 G saturates the fins
    @example(top=tops[-1], hz=10.0, U=50.0, ixx=0.0, cmd=0.5j)  # notes: 3R at 10 Hz, stable but slow
    @example(top=tops[0], hz=-7.5, U=62.0, ixx=4.0, cmd=2.0 + 1.0j)
    @example(top=tops[len(tops) // 2], hz=2.0, U=50.0, ixx=0.0, cmd=0.5j)  # 3B "significantly worse"
    def prop(top, hz, U, ixx, cmd):
        check_settles_to_lti_dc(factory, top, hz, U, ixx, cmd)
    return prop


def diverges(factory, **kw):
    @settings(max_examples=15, deadline=None, suppress_health_check=LENIENT, **kw)
    @given(top=st.sampled_from(["2B", "3R"]), hz=st.floats(15.0, 60.0), U=speeds, ixx=inertias)
    def prop(top, hz, U, ixx):
        check_diverges_at_lti_rate(factory, top, hz, U, ixx)
    return prop


test_2b_and_2r_fins_agree_every_tick = two_loops_agree(make_law)
test_stable_loops_settle_to_the_lti_dc_response = settles(make_law)
test_unstable_loops_diverge_at_the_lti_growth_rate = diverges(make_law)


@settings(max_examples=10, deadline=None, suppress_health_check=LENIENT)
@given(top=st.sampled_from(["2B", "3B"]), hz=st.floats(0.2, 12.0), U=speeds, ixx=inertias)
def test_out_of_plane_error_changes_sign_with_roll_direction(top, hz, U, ixx):
    check_out_of_plane_sign_follows_roll(make_law, top, hz, U, ixx)


@pytest.mark.parametrize("top", ["2B", "2R", "3B", "3R"])
def test_fixed_point_loop_flies_like_the_float_reference_loop(top):
    # end to end at 2 Hz roll, Ixx 5, atan aero, a 3 G oblique command: the fixed-point loop and
    # the float64 reference loop (unquantized sensors and trig) stay within 5e-6 G (ours 4e-7) for 1.5 s
    s = condition(2.0, 50.0, 5.0, "atan")
    g = design_gains(s.vehicle)
    fixed = sim.run(s, top, g, 1.0 + 2.8j, 1.5)
    ref = sim.run(s, top, g, 1.0 + 2.8j, 1.5, kind="float")
    assert np.abs(fixed.a_stab - ref.a_stab).max() < 5e-6
    assert np.abs(fixed.fin_cmd - ref.fin_cmd).max() < 5e-6


# --- mutation proofs --------------------------------------------------------------------------

def mutant(cls, *edits):
    """``cls`` recompiled from its source with each ``(old, new)`` text edit applied."""
    src = textwrap.dedent(inspect.getsource(cls))
    for old, new in edits:
        assert old in src, old
        src = src.replace(old, new)
    ns = dict(vars(sys.modules[cls.__module__]))
    exec(compile(src, f"<mutant of {cls.__name__}>", "exec"), ns)  # noqa: S102 (test-only mutation)
    return ns[cls.__name__]


WRONG_SIGN_2R = mutant(laws.TwoLoopStabilized,  # accelerations rotated by -phi into the stabilized frame
                       ("ayh = (cs * ay - sn * az", "ayh = (cs * ay + sn * az"),
                       ("azh = (sn * ay + cs * az", "azh = (-sn * ay + cs * az"))
WRONG_SIGN_3R = mutant(laws.ThreeLoopStabilized,  # fins rotated back by +phi
                       ("p = (cs * ph + sn * yh", "p = (cs * ph - sn * yh"),
                       ("y = (cs * yh - sn * ph", "y = (cs * yh + sn * ph"))
NO_KSS_2B = mutant(laws.TwoLoopBody,  # command not prescaled by K_SS
                   ("((self.kss * zcb + self.hss) >> self.fss)", "zcb"),
                   ("((self.kss * ycb + self.hss) >> self.fss)", "ycb"))
NO_KSS_3R = mutant(laws.ThreeLoopStabilized,
                   ("((self.kss * azc + self.hss) >> self.fss)", "(azc << (ROT_FRAC - ACC_Q.frac_bits))"),
                   ("((self.kss * ayc + self.hss) >> self.fss)", "(ayc << (ROT_FRAC - ACC_Q.frac_bits))"))


def factory_with(top, cls):
    def make(t, g, s):
        if t != top:
            return make_law(t, g, s)
        return sim.fixed_law(t, g, s.actuator.limit_rad, cls=cls)
    return make


# The 3R law with its integrators in body axes: everything else in it commutes with the
# rotation, so it is the body law; a factory handing 3B out as 3R is that mutant.
INTEGRATOR_IN_BODY_3R = factory_with("3R", laws.ThreeLoopBody)

FAST = dict(phases=(Phase.explicit, Phase.generate), database=None)


@pytest.mark.parametrize("name,factory,props", [
    ("2R rotation sign", factory_with("2R", WRONG_SIGN_2R), ("agree",)),
    ("3R fin rotation sign", factory_with("3R", WRONG_SIGN_3R), ("settle 3R",)),
    ("2B without K_SS", factory_with("2B", NO_KSS_2B), ("settle 2B",)),
    ("3R without K_SS", factory_with("3R", NO_KSS_3R), ("settle 3R",)),
    ("3R integrator in body axes", INTEGRATOR_IN_BODY_3R, ("settle 3R",)),
])
def test_mutants_are_caught(name, factory, props):
    for prop in props:
        run = {"agree": lambda: two_loops_agree(factory, **FAST)(),
               "settle 2B": lambda: settles(factory, ("2B",), **FAST)(),
               "settle 3R": lambda: settles(factory, ("3R",), **FAST)()}[prop]
        with pytest.raises(AssertionError):
            run()
