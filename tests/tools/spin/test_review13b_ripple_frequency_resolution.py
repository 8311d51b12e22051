"""Review of issue 13 (13b): ``ripple_freq_hz`` cannot tell the 4P ripple of ``spin_0p2hz`` from
anything else slower than 1.2 Hz.

Issue 13: summary key ``ripple_freq_hz`` and "criteria per topology from the document's
statements". ``spin_0p2hz`` (Figs 7-14) requires ``ripple_freq_hz = [0.75, 0.85]`` for every
topology: "the in-plane ripple at 4P = 0.8 Hz (atan aero not isotropic in alpha, beta)" (its
comment; notes section 3: "a steady ripple of ~1.6-2.1e-4 at 4P ... gone with linear aero").

The summary takes the FFT peak of the final window, the last FINAL_FRACTION = 1/4 of the run:
1.25 s of the 5 s scenario, so its bins are 1/1.25 s = 0.8 Hz apart and the first non-zero bin
*is* 0.8 Hz. A ripple at 0.5 Hz or at 1.0 Hz (5P), or no ripple at all but a slowly settling
mean, all read 0.8 Hz and pass the 4P criterion: the criterion cannot fail for the reason it is
there. Reproduced below on truth logs of known content fed to ``tools.spin.summary.metrics``
with the scenario's own settings and length (5000 ticks); ``ripple_pp_frac`` of each is above
the summary's RIPPLE_FLOOR, so a frequency is reported.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from tools import scenario as scenarios
from tools.spin import summary as S

SCENARIO = Path(__file__).resolve().parents[3] / "plant_sim" / "spin" / "scenarios" / "spin_0p2hz.toml"


def _window() -> tuple[float, float]:
    with open(SCENARIO, "rb") as f:
        lo, hi = tomllib.load(f)["criteria"]["ripple_freq_hz"]
    return lo, hi


def _summary(T: np.ndarray) -> dict:
    v = scenarios.load("spin_0p2hz", {"control.topology": "2B"}).all_settings()
    n = len(T)
    a = T * 1j * float(v["control.cmd_g"])  # A~ = T (i A_c): the command along inertial z
    ts = {"t_s": np.arange(n) * 1e-3, "ay_stab_g": a.real, "az_stab_g": a.imag, "dp_deg": np.zeros(n),
          "dy_deg": np.zeros(n), "fsw_mode": np.ones(n), "q_rad_s": np.zeros(n), "r_rad_s": np.zeros(n)}
    return S.metrics(ts, v)


T_S = np.arange(5000) * 1e-3              # the scenario's 5 s at 1 kHz
STEP = 1.0 - np.exp((-9.0 + 10.0j) * T_S)  # a settled two-loop-like step response (poles of the notes)


@pytest.mark.parametrize("ripple_hz", [0.5, 1.0])
def test_a_ripple_not_at_4p_does_not_pass_the_4p_criterion(ripple_hz):
    # 2e-4 of the command: the size the notes give the 4P ripple, at another frequency
    s = _summary(STEP + 2e-4 * np.sin(2 * np.pi * ripple_hz * T_S))
    lo, hi = _window()
    assert s["ripple_freq_hz"] is not None
    assert not lo <= s["ripple_freq_hz"] <= hi, \
        f"a {ripple_hz} Hz ripple reads ripple_freq_hz {s['ripple_freq_hz']} Hz, inside the 4P window [{lo}, {hi}]"


def test_a_settling_mean_without_ripple_is_not_a_4p_ripple():
    # no periodic content at all: a mean still settling at -0.5 /s, 1e-3 of the command
    s = _summary(STEP + 1e-3 * np.exp(-0.5 * T_S))
    lo, hi = _window()
    assert s["ripple_pp_frac"] > S.RIPPLE_FLOOR
    assert s["ripple_freq_hz"] is None or not lo <= s["ripple_freq_hz"] <= hi, \
        f"a drift reads ripple_freq_hz {s['ripple_freq_hz']} Hz, inside the 4P window [{lo}, {hi}]"
