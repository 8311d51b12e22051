"""README "Seed 000: property-based proofs": the tolerance figures the README quotes are the
ones tests/tools/rv_roll/test_properties.py uses (its own Case and slack functions, evaluated
at the cases the README names)."""

from __future__ import annotations

from dataclasses import replace

import pytest

import tests.tools.rv_roll.test_properties as tp


def _band_window(c: tp.Case) -> tuple[float, float]:
    """Property 1's band-error window [rad/s]: [-lsb, -lsb + (L_u + 2 L_lock) dt / Ix]
    (check_times_and_duty)."""
    return -tp.LSB, -tp.LSB + (c.l0 + 2.0 * c.lock_torque()) * tp.DT / tp.IX


@pytest.mark.parametrize("coupling, window", [(0.0, (-0.008, 0.037)), (1.0, (-0.008, 0.100))])
def test_figure_18_band_window(coupling, window):
    # README: "at Figure 18's point the eq 27-28 band window is [-0.008, +0.037] rad/s
    # uncoupled and [-0.008, +0.100] coupled (it was +-1.3 with the ripple bound r)"
    c = replace(tp.FIG_RUN, coupling=coupling)
    assert _band_window(c) == pytest.approx(window, abs=0.0005)
    if coupling:
        assert 2 * c.ripple() == pytest.approx(1.3, abs=0.05)


@pytest.mark.parametrize("case, coupling, slack_ms", [
    (replace(tp.LAG_RUN, tau=0.01, f0=20.0, pd=26.0), 0.0, 1.6),   # property 3's @example
    (replace(tp.LAG_RUN, tau=0.01, f0=20.0, pd=26.0), 1.0, 2.7),
    (tp.LAG_RUN, 0.0, 4.1),                                        # Figure 18, tau = 0.05 s
    (tp.LAG_RUN, 1.0, 8.1),
])
def test_eq40_timing_slack(case, coupling, slack_ms):
    # README: "the exact eq 40 with the timing slack only (+-1.6 ms uncoupled, +-2.7 ms
    # coupled at tau = 0.01 s, F0 = 20 lb, pd = 26; 4.1 / 8.1 ms at Figure 18's tau = 0.05 s)"
    assert 1e3 * tp.switch_time_slack(replace(case, coupling=coupling)) == pytest.approx(slack_ms, abs=0.05)
