"""The spin summary on synthetic truth logs whose figures are known in closed form: a growing
complex mode (growth rate, divergence), a settling response with a 4P ripple (final fractions,
ripple size and frequency, rise time, fin peak), and the LTI prediction it carries."""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim.spin.params import DEFAULT, to_values
from tools.spin import summary as S


def _settings(roll_hz, topology):
    v = to_values(DEFAULT.with_(**{"vehicle.roll_hz": roll_hz}))
    v.update({"control.topology": float(topology), "control.gains": 0.0, "control.cmd_g": 0.5,
              "control.cmd_t0_s": 0.0})
    return v


def _ts(T, cmd=0.5, dp=0.0, dy=0.0, mode=1):
    n = len(T)
    a = T * 1j * cmd  # A~ = T (i A_c): the command along inertial z
    return {"t_s": np.arange(n) * 1e-3, "ay_stab_g": a.real, "az_stab_g": a.imag,
            "dp_deg": np.full(n, dp), "dy_deg": np.full(n, dy), "fsw_mode": np.full(n, mode),
            "q_rad_s": np.zeros(n), "r_rad_s": np.zeros(n)}


def test_growing_mode():
    t = np.arange(3000) * 1e-3
    T = 1.0 + 0.05 * np.exp((1.65 + 2j * np.pi * 3.0) * t)     # one mode, |T - 1| = 0.05 e^{1.65 t}
    s = S.metrics(_ts(T), _settings(20.0, 3))
    assert s["diverged"] and s["topology"] == "3R" and s["roll_hz"] == 20.0
    assert s["growth_rate_per_s"] == pytest.approx(1.65, rel=1e-3)
    # notes section 3: 3R at 20 Hz, 1 kHz: +1.65 /s
    assert s["lti_stable"] is False and s["lti_max_real_per_s"] == pytest.approx(1.65, abs=0.01)
    assert s["agrees_with_lti"]


def test_settling_response_with_ripple():
    t = np.arange(4000) * 1e-3
    dc = 0.7346 + 0.4681j  # notes: 3B at 2 Hz, 1 kHz
    T = dc * (1.0 - np.exp((-4.0 + 2j * np.pi * 2.0) * t)) + 1e-3 * np.sin(2 * np.pi * 8.0 * t)
    s = S.metrics(_ts(T, dp=3.0, dy=-4.0), _settings(2.0, 2))
    assert s["topology"] == "3B" and not s["diverged"]
    # the final window (last 1 s) holds 8 whole ripple periods: its mean is the DC value
    assert s["final_inplane_frac"] == pytest.approx(0.7346, abs=2e-5)
    assert s["final_outofplane_frac"] == pytest.approx(0.4681, abs=2e-5)
    assert s["ripple_pp_frac"] == pytest.approx(2e-3, rel=0.01)
    assert s["ripple_freq_hz"] == pytest.approx(8.0, abs=0.01)
    assert s["max_fin_deg"] == pytest.approx(5.0)
    # the envelope's tail (down to the 2e-3 floor) carries the 1e-3 ripple: the fit reads -3.83
    assert s["growth_rate_per_s"] == pytest.approx(-4.0, rel=0.05)
    assert s["lti_dc_inplane"] == pytest.approx(0.7346, abs=1e-4)
    assert s["agrees_with_lti"] and s["fsw_failsafe_ticks"] == 0


def test_rise_and_overshoot_of_a_second_order_step():
    # unit step of wn = 12 rad/s, zeta = 0.6: overshoot exp(-pi zeta / sqrt(1 - zeta^2)) = 9.48 %
    wn, z = 12.0, 0.6
    t = np.arange(2000) * 1e-3
    wd = wn * np.sqrt(1 - z * z)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    s = S.metrics(_ts(y.astype(complex)), _settings(0.0, 1))
    assert s["overshoot_frac"] == pytest.approx(np.exp(-np.pi * z / np.sqrt(1 - z * z)), abs=1e-4)
    first = t[np.argmax(y >= 0.9)]
    assert s["rise_time_s"] == pytest.approx(first, abs=1e-3)
    assert s["max_outofplane_frac"] == 0.0 and s["topology"] == "2R"


def test_growing_mode_beside_a_stable_mode_of_the_same_size():
    # issue 13 item: 3R with Ixx 5 at 20 Hz. LTI at 1 kHz: +4.233 /s growing beside a mode at
    # -5.11 /s of nearly the same frequency in the roll-stabilized frame, and one at -9.6 /s;
    # sizes and phases at the window's start (50 ms after the command) as the bench's fit. The
    # linear range (|A| < 1.5 G = 3 commands) ends ~0.4 s later. A single slope of ln|T - 1| over
    # its second half reads 4.56 /s here (8 % high; 3.63 /s on the bench, 14 % low); the fit of
    # the modes must read the growing one within 2 %.
    t = np.arange(600) * 1e-3
    modes = ((0.366 - 0.136j, 4.233 + 5.07j), (-2.754 + 0.49j, -5.11 - 0.2j), (0.841 + 0.494j, -9.6 - 24.3j))
    T = np.where(t < 0.05, 0.0, 1.0 + sum(c * np.exp(lam * (t - 0.05)) for c, lam in modes))
    s = S.metrics(_ts(T), _settings(20.0, 3) | {"vehicle.Ixx_kgm2": 5.0})
    assert s["diverged"] and s["lti_max_real_per_s"] == pytest.approx(4.233, abs=1e-3)
    assert s["growth_rate_per_s"] == pytest.approx(4.233, rel=0.02)
    assert s["agrees_with_lti"]
