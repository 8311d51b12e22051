"""README "Seed 000: property-based proofs", run plots: entry runs' phase plane at peak q' with
the samples within 3 % of it (the window itself: test_phase_plane.py's overlay test uses it)."""

from tools.rv_roll import plots


def test_peak_window_is_3_percent():
    assert plots.PEAK_WINDOW == 0.97
