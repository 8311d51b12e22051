"""``ripple_freq_hz`` resolves what the scenarios' ripple windows claim, and a forced ripple does
not pass for a mode of the loop in ``growth_rate_per_s`` (tools/spin/summary.py).

The criterion windows are 4P +- 0.05 Hz for spin_0p2hz (0.2 Hz roll, 5 s) and 4P +- 0.1 Hz for
spin_2hz_5g (2 Hz roll, 2 s): a ripple just outside each must read outside it, one just inside
must read inside, with noise of the size of the ripple (the bench's 2**-11 G accelerometer count
puts ~1e-4 of the command into the truth acceleration at 0.5 G: notes section 3 give the 4P
ripple as 1.6-2.1e-4). On the bench (in process, atan aero, this build) spin_0p2hz reads 0.790
(2B, 2R), 0.792 (3B), 0.778 (3R) and spin_2hz_5g 8.000, 7.977, 8.003 (2L, 3B, 3R).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.tools.spin.test_summary import _settings, _ts
from tools.spin import summary as S


@pytest.fixture(autouse=True)
def _no_lti(monkeypatch):
    # the LTI prediction (1-2 s a call) is not what these tests are about: a stable one
    monkeypatch.setattr(S, "lti_prediction", lambda settings, fsw_stats=None: {
        "lti_max_real_per_s": -5.0, "lti_stable": True, "lti_equilibrium": 1.0 + 0j,
        "lti_dc_inplane": 1.0, "lti_dc_outofplane": 0.0})


def _read(f_hz: float, duration_s: float, roll_hz: float, amp: float, noise: float) -> float | None:
    t = np.arange(int(round(duration_s * 1e3))) * 1e-3
    step = 1.0 - np.exp((-9.0 + 10.0j) * t)     # a settled two-loop step (notes section 1 poles)
    T = step + amp * np.sin(2 * np.pi * f_hz * t + 0.3) + noise * np.random.default_rng(7).standard_normal(len(t))
    return S.metrics(_ts(T), _settings(roll_hz, 1))["ripple_freq_hz"]


@pytest.mark.parametrize("f_hz, inside", [(0.70, False), (0.74, False), (0.76, True), (0.80, True),
                                          (0.84, True), (0.86, False), (1.00, False)])
def test_the_0p2hz_window_resolves_its_0p05_hz(f_hz, inside):
    lo, hi = 0.75, 0.85     # spin_0p2hz.toml ripple_freq_hz: 4P = 0.8 Hz +- 0.05
    f = _read(f_hz, 5.0, 0.2, 1.5e-4, 1e-4)
    assert f is not None and abs(f - f_hz) <= 0.01, (f_hz, f)
    assert (lo <= f <= hi) == inside


@pytest.mark.parametrize("f_hz, inside", [(7.85, False), (7.95, True), (8.05, True), (8.15, False)])
def test_the_2hz_5g_window_resolves_its_0p1_hz(f_hz, inside):
    lo, hi = 7.9, 8.1       # spin_2hz_5g.toml ripple_freq_hz: 4P = 8 Hz +- 0.1
    # at 5 G the ripple is ~96 x (notes section 3; the bench's 0.026-0.038 peak to peak) and the
    # accelerometer count 1/10 of the 0.5 G one, as fractions of the command
    f = _read(f_hz, 2.0, 2.0, 1.5e-2, 1e-5)
    assert f is not None and abs(f - f_hz) <= 0.01, (f_hz, f)
    assert (lo <= f <= hi) == inside


def test_noise_alone_reads_no_ripple():
    t = np.arange(5000) * 1e-3
    T = 1.0 - np.exp((-9.0 + 10.0j) * t) + 2e-4 * np.random.default_rng(3).standard_normal(len(t))
    assert S.metrics(_ts(T), _settings(0.2, 1))["ripple_freq_hz"] is None


def test_a_large_forced_ripple_is_not_read_as_a_mode(monkeypatch):
    # spin_2hz_5g, 3R, atan aero, on the bench (in process): at 5 G the 4P ripple is 0.037 of
    # the command peak to peak (notes section 3: ~96 x the 0.5 G one), above the envelope's 2e-3
    # floor to the end of the run, and the fit of the whole run read it (8 Hz, its amplitude
    # still rising with alpha) as a mode at +0.113 /s: a growth on a settled run. The README
    # claims every settled scenario run reads a decay; the window now ends at the ripple's peak
    # to peak (the bench reads -7.74 /s: the loop about its 5 G trim, alpha 0.47 rad, not the
    # LTI's, whose slowest mode is -5.45 /s).
    import io

    from tools import scenario as scenarios
    from tools.inprocess import InProcessRun

    monkeypatch.undo()      # the real LTI prediction: agrees_with_lti is part of the claim
    sc = scenarios.load("spin_2hz_5g", {"control.topology": "3R"})
    buf = io.StringIO()
    InProcessRun(sc, buf).run()
    buf.seek(0)
    d = np.genfromtxt(buf, delimiter=",", names=True)
    s = S.metrics({n: d[n] for n in d.dtype.names}, sc.all_settings())
    assert not s["diverged"] and s["agrees_with_lti"] and 7.9 <= s["ripple_freq_hz"] <= 8.1
    assert s["growth_rate_per_s"] is not None and s["growth_rate_per_s"] < -S.UNDAMPED_PER_S, s["growth_rate_per_s"]
