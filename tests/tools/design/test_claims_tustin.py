"""README "Fixed-point filters": a design claim the design's own tests bound more loosely than
the README states it. Here, not under tests/fsw: the value is scipy's (check_lowest_pins.sh runs
tests/fsw with the lowest scipy pyproject.toml allows)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from tests.tools.design.test_tustin import FS, HEADING, _near


def test_scipy_bilinear_moves_the_heading_zero_to_0_99754():
    # README: "the heading controllers' zero of (s+2.5) stays at 0.9975031; scipy's bilinear
    # moves it to 0.99754" (it said 0.99757, not what scipy 1.17 gives;
    # tests/tools/design/test_tustin.py asserts only > 1e-5 away)
    k, _ = HEADING["brake"]
    num = np.polymul([k, k * 2.5], np.polymul([1, 0.8939, 0.7089], [1, 0.6772, 5.353]))
    den = np.polymul([1, 0], np.polymul([1, 0.7349], [1, 0.6413, 5.155]))
    b, _ = signal.bilinear(num, den, FS)
    assert _near(np.roots(b), 0.9975) == pytest.approx(0.99754, abs=5e-6)
