"""The four fixed-point autopilots of seed 002 against their float references, and their purity.

Oracle: :mod:`tools.spin.reference` (float64, the design's real gains) fed the real values of
the same integer inputs. Bound (the laws' docstring): 1 LSB of FIN_Q on every output of every
tick; the brief asks for 2.
"""

from __future__ import annotations

import gc
import math
import tracemalloc

import pytest
from hypothesis import given
from hypothesis import strategies as st

from fsw.apps.spin.laws import ACC_Q, FIN_Q, LAWS, RATE_Q, TRIG_Q
from tests.stepcheck import assert_no_allocation, assert_step_source_is_pure
from tools.spin.design import design_gains, document_gains
from tools.spin.reference import REFERENCES
from tools.spin.sim import fixed_law

TOPS = ("2B", "2R", "3B", "3R")
BOUND_LSB = 1


def _trig(x: float) -> tuple[int, int]:
    return round(math.sin(x) * 2 ** 30), round(math.cos(x) * 2 ** 30)


tick = st.tuples(st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20), st.floats(-20, 20),
                 st.floats(0, 2 * math.pi))


def _back_to_back(topology, gains, limit_rad, cmd, ticks):
    law = fixed_law(topology, gains, limit_rad)
    ref = REFERENCES[topology](gains, FIN_Q.to_float(law.fin_max))
    ayc, azc = ACC_Q.from_float(cmd[0]), ACC_Q.from_float(cmd[1])
    worst = 0.0
    for ay, az, q, r, phi in ticks:
        args = (ACC_Q.from_float(ay), ACC_Q.from_float(az), RATE_Q.from_float(q), RATE_Q.from_float(r), ayc, azc,
                *_trig(phi))
        law.step(*args)
        ref.step(*(ACC_Q.to_float(a) for a in args[:2]), *(RATE_Q.to_float(a) for a in args[2:4]),
                 ACC_Q.to_float(ayc), ACC_Q.to_float(azc), *(TRIG_Q.to_float(a) for a in args[6:]))
        worst = max(worst, abs(law.dp - ref.dp / FIN_Q.lsb), abs(law.dy - ref.dy / FIN_Q.lsb))
    return worst


@given(top=st.sampled_from(TOPS), source=st.sampled_from(["document", "design"]),
       limit_deg=st.floats(5.0, 180.0), cmd=st.tuples(st.floats(-10, 10), st.floats(-10, 10)),
       ticks=st.lists(tick, min_size=1, max_size=60))
def test_each_law_within_one_lsb_of_its_float_reference(top, source, limit_deg, cmd, ticks):
    g = document_gains() if source == "document" else design_gains()
    assert _back_to_back(top, g, math.radians(limit_deg), cmd, ticks) <= BOUND_LSB


@pytest.mark.parametrize("top", ["3B", "3R"])
def test_integrators_do_not_drift_from_the_reference_over_a_long_run(top):
    # 20 s of ticks with a small error signal that keeps the integrators off their limits:
    # the 40-bit integrator's rounding (<= 2**-40 rad a tick) stays far under one LSB.
    ticks = [(0.4 + 0.3 * math.sin(0.0037 * k), 0.45 + 0.2 * math.cos(0.0051 * k), 0.05 * math.sin(0.01 * k),
              -0.04 * math.cos(0.013 * k), 0.0126 * k) for k in range(20000)]
    assert _back_to_back(top, document_gains(), math.radians(90), (0.1, 0.5), ticks) <= 0.75


def test_fin_signs_follow_the_airframe():
    # M_delta < 0 and Z_alpha < 0: more +z acceleration needs a positive pitch fin (nose down
    # moment, alpha down, A_z up). A z command with the body at phi = 90 deg lies along body +y
    # (y = c y^ + s z^), and more +y acceleration needs a negative yaw fin (e_y = A_y - K_SS A_yc).
    for top in TOPS:
        law = fixed_law(top, document_gains(), math.radians(90))
        law.step(0, 0, 0, 0, 0, ACC_Q.from_float(1.0), *_trig(0.0))
        assert law.dp > 0 and law.dy == 0, top
        law.reset()
        law.step(0, 0, 0, 0, 0, ACC_Q.from_float(1.0), *_trig(math.pi / 2))
        assert abs(law.dp) <= 1 and law.dy < 0, top


def test_two_loop_first_command_is_ka_kss_ac():
    # two-loop at rest: delta = K_A K_SS A_c (the notes' 71 deg at 5 G with the document gains)
    law = fixed_law("2B", document_gains(), math.radians(90))
    law.step(0, 0, 0, 0, 0, ACC_Q.from_float(5.0), *_trig(0.0))
    g = document_gains()
    assert FIN_Q.to_float(law.dp) == pytest.approx(g.K_A * g.K_SS2 * 5.0, abs=FIN_Q.lsb)
    assert math.degrees(FIN_Q.to_float(law.dp)) == pytest.approx(71.1, abs=0.05)


@pytest.mark.parametrize("top", ["3B", "3R"])
def test_anti_windup_integrator_stops_at_the_fin_limit(top):
    law = fixed_law(top, document_gains(), math.radians(20))
    for _ in range(5000):  # 5 s of a 10 G error: K_IA T e alone would reach 69 rad
        law.step(0, 0, 0, 0, 0, ACC_Q.from_float(10.0), *_trig(0.0))
    assert law.xp == law.xi_max and law.dp == law.fin_max
    law.step(0, ACC_Q.from_float(20.0), 0, 0, 0, ACC_Q.from_float(10.0), *_trig(0.0))  # error reverses
    assert law.xp < law.xi_max and law.dp < law.fin_max  # leaves the limit on the first tick


@pytest.mark.parametrize("top", TOPS)
def test_step_is_integer_only_and_allocation_free(top):
    law = fixed_law(top, document_gains(), math.radians(90))
    assert_step_source_is_pure(type(law).step)
    sn, cs = _trig(1.1)
    args = (ACC_Q.from_float(0.3), ACC_Q.from_float(-0.2), RATE_Q.from_float(0.1), RATE_Q.from_float(-0.3),
            ACC_Q.from_float(0.2), ACC_Q.from_float(0.5), sn, cs)

    def step():
        law.step(*args)

    assert_no_allocation(step)
    # tracemalloc: the blocks still alive that the step allocated (the ints held in the state
    # slots) are as many after 10^4 steps as after 10; and no new container objects
    gc.collect()
    objects = len(gc.get_objects())
    for _ in range(10_000):
        step()
    gc.collect()
    assert len(gc.get_objects()) <= objects
    only_laws = [tracemalloc.Filter(True, LAWS[top].__module__.replace(".", "/") + ".py")]
    tracemalloc.start()
    try:
        for _ in range(10):
            step()
        early = sum(st.count for st in tracemalloc.take_snapshot().filter_traces(only_laws).statistics("filename"))
        for _ in range(10_000):
            step()
        late = sum(st.count for st in tracemalloc.take_snapshot().filter_traces(only_laws).statistics("filename"))
    finally:
        tracemalloc.stop()
    assert late <= early <= len(type(law).__slots__) + 8, (early, late)


def test_laws_module_imports_no_tools_plant_or_numpy():
    import ast
    from pathlib import Path

    import fsw.apps.spin.laws as mod
    for path in (Path(mod.__file__), Path(mod.__file__).with_name("coefficients.py")):
        tree = ast.parse(path.read_text())
        names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        assert not names & {"numpy", "scipy", "control", "tools", "plant_sim", "matplotlib"}, (path, names)


def test_laws_table_names_the_four_topologies():
    assert set(LAWS) == set(TOPS) == set(REFERENCES)


@given(ticks=st.lists(tick, min_size=1, max_size=20), cmd=st.tuples(st.floats(-3, 3), st.floats(-3, 3)),
       es=st.integers(-512, 512), ec=st.integers(-512, 512))
def test_2b_and_2r_agree_with_a_table_trig_error(ticks, cmd, es, ec):
    # The flight sin/cos kernel (notes section 2: error <= 2**-21 = 512 LSB of Q2.30) makes the
    # rotation non-orthogonal by |n - 1| = |c^2 + s^2 - 1| <= 2**-20. 2R's rotation in and out
    # multiplies the measurement terms (not the fin) by n: per axis |2R - 2B| <= 1 + |n - 1| M
    # / LSB, M = K_A |A| + K_q |w| (derived in test_review13b_2b_2r_with_the_flight_trig.py).
    # With |A|, |w| <= 2.5 here M <= 0.96 rad: within 2 LSB (over the sensors' range: 7).
    g = document_gains()
    b, r = fixed_law("2B", g, 1.0), fixed_law("2R", g, 1.0)
    ayc, azc = ACC_Q.from_float(cmd[0]), ACC_Q.from_float(cmd[1])
    for ay, az, q, rr, phi in ticks:
        sn, cs = _trig(phi)
        args = (ACC_Q.from_float(ay / 8), ACC_Q.from_float(az / 8), RATE_Q.from_float(q / 8),
                RATE_Q.from_float(rr / 8), ayc, azc, sn + es, cs + ec)
        b.step(*args)
        r.step(*args)
        assert abs(b.dp - r.dp) <= 2 and abs(b.dy - r.dy) <= 2
