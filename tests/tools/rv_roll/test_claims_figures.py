"""README "Seed 000 on the bench: Figures 22-27": the table and the paragraphs under it, to the
digits they are printed with.

Each figure is flown whole (47.4 s of reentry) in process (``tools.inprocess``: the same app,
plant and codecs as a two-process run and bit-exact with it, ``tests/tools/test_digest.py``),
two at a time, and judged by the bench's own summary (``tools.rv_roll.summary.metrics``). The
numbers are measurements of this build: a change of the law or the plant that moves one by more
than its last printed digit fails here, and the README must be updated with it.
"""

from __future__ import annotations

import concurrent.futures
import io
import multiprocessing

import numpy as np
import pytest

IX, RM = 0.225, 0.5  # Table I: roll inertia slug ft^2, nozzle arm ft
P0 = 18.8            # analog runs' initial roll rate, rad/s

#: README table: figure -> (p min, p max, impulse lbf s, eq 23 min lbf s), printed to 0.1
TABLE = {
    22: (18.2, 25.1, 36.1, 38.1),
    23: (6.7, 18.8, 188.9, 190.5),
    24: (17.8, 159.9, 376.6, 381.0),
    25: (15.6, 28.4, 386.4, 381.0),
    26: (7.9, 18.8, 36.2, 38.1),
    27: (7.9, 25.1, 579.7, 38.1),
}
NOMINAL_27 = "27 T_D=0"


def _fly(key):
    from tools import scenario as scenarios
    from tools.inprocess import InProcessRun
    from tools.rv_roll.summary import metrics
    from tools.summary import load_timeseries

    n = 27 if key == NOMINAL_27 else key
    sc = scenarios.load(f"rv_roll_fig{n}", {"thruster.dead_time_s": "0"} if key == NOMINAL_27 else None)
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    ts = load_timeseries(buf)
    u_cmd, thrust = np.asarray(ts["u_cmd"]), np.asarray(ts["thrust_lbf"])
    off = np.where((u_cmd[:-1] == -1) & (u_cmd[1:] == 0))[0] + 1  # CW pair switched off at pc
    return key, metrics(ts, sc.all_settings()), thrust[off]


@pytest.fixture(scope="module")
def runs():
    keys = [*TABLE, NOMINAL_27]
    ctx = multiprocessing.get_context("fork")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=ctx) as pool:
        return {key: (m, off) for key, m, off in pool.map(_fly, keys)}


@pytest.mark.slow
@pytest.mark.parametrize("n", list(TABLE))
def test_table_row(runs, n):
    m, _ = runs[n]
    p_min, p_max, impulse, eq23 = TABLE[n]
    assert m["roll_rate_min_rad_s"] == pytest.approx(p_min, abs=0.05)
    assert m["roll_rate_max_rad_s"] == pytest.approx(p_max, abs=0.05)
    assert m["total_impulse_lbf_s"] == pytest.approx(impulse, abs=0.05)
    assert m["impulse_min_lbf_s"] == pytest.approx(eq23, abs=0.05)
    assert m["spun_up"] is (n == 24)                                     # "spins up"
    assert (m["wrong_way_firings"] == 36) if n == 27 else (m["wrong_way_firings"] == 0)


@pytest.mark.slow
def test_fig27_ratio_and_its_nominal_case(runs):
    m, off = runs[27]
    assert m["impulse_ratio"] == pytest.approx(15.2, abs=0.05)          # "ratio 15.2 (16)"
    # "With T_D = 0 exactly, the exact thrust at switch-off is -54 lb (eq 46 without the
    # Tc << tau approximation) and the lag carries p from pc down to 8.24 rad/s, 0.24 short of
    # pa: no wrong-way firing"
    m0, off0 = runs[NOMINAL_27]
    assert m0["wrong_way_firings"] == 0
    assert m0["roll_rate_min_rad_s"] == pytest.approx(8.24, abs=0.005)
    assert len(off0) > 0 and np.all(np.abs(off0 + 54.0) < 0.5)


@pytest.mark.slow
def test_impulse_sits_at_eq23_less_what_the_band_absorbs(runs):
    # "the roll rate absorbs Ix |dp| / rm = 1.7-2.7 lbf s, so the runs end 0.9-5.4 % under
    # eq 23 (Fig 25, which ends high in the band, 1.4 % above)": Figs 22, 23, 26
    absorbed = [IX * abs(runs[n][0]["roll_rate_final_rad_s"] - P0) / RM for n in (22, 23, 26)]
    under = [100 * (1 - runs[n][0]["impulse_ratio"]) for n in (22, 23, 26)]
    assert min(absorbed) == pytest.approx(1.7, abs=0.05) and max(absorbed) == pytest.approx(2.7, abs=0.05)
    assert min(under) == pytest.approx(0.9, abs=0.05) and max(under) == pytest.approx(5.4, abs=0.05)
    assert 100 * (runs[25][0]["impulse_ratio"] - 1) == pytest.approx(1.4, abs=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("n, bound, measured", [
    (22, (17.87, 25.26), (18.15, 25.06)),
    (25, (13.45, 29.81), (15.63, 28.35)),
])
def test_in_band_bounds_as_printed(runs, n, bound, measured):
    # README: "Fig 22 must stay within 17.87..25.26 rad/s (measured 18.15..25.06), Fig 25
    # within 13.45..29.81 (15.63..28.35); Fig 24 has no finite bound"
    m, _ = runs[n]
    assert m["in_band"]
    assert (m["band_low_bound_rad_s"], m["band_high_bound_rad_s"]) == pytest.approx(bound, abs=0.005)
    assert (m["roll_rate_min_rad_s"], m["roll_rate_max_rad_s"]) == pytest.approx(measured, abs=0.005)
    assert runs[24][0]["band_high_bound_rad_s"] is None


@pytest.mark.slow
@pytest.mark.parametrize("n", [22, 23, 25, 26])
def test_hysteresis_and_lag_cost_nothing_beyond_the_band_account(runs, n):
    # "Hysteresis itself costs nothing in impulse; the thrust lag does not either" (every
    # figure has tau = 0.05 s): rm * impulse = integral(A dt) - Ix (p_end - p0) + lock-in term,
    # so the impulse is eq 23 less the momentum the roll rate took (in the aero torque's
    # direction), to within the lock-in term: measured <= 1.9 % of eq 23, asserted 2 %
    m, _ = runs[n]
    took = IX * abs(m["roll_rate_final_rad_s"] - P0) / RM
    assert abs(m["total_impulse_lbf_s"] - (m["impulse_min_lbf_s"] - took)) <= 0.02 * m["impulse_min_lbf_s"]
