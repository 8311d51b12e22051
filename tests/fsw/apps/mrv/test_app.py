"""The mrv app (seed 003) fed frames directly (no bus: on_input / executive.run_tick /
tx_frames): DBC contract, the phase latches (COAST above 250 kft, INNER, GUIDE below 125 kft),
FAILSAFE on a stale or invalid IMU with the elevons at the tables' trim and recovery,
parameters applied in flight with the states kept, the manoeuvre sequence's commands."""

from __future__ import annotations

import math

import pytest

from fsw.apps.mrv import app as mrv
from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.modes import COAST, FAILSAFE, GUIDE, INNER
from fsw.apps.mrv.scales import ANGLE_Q, DEFL_Q
from interfaces.can.codec import E2ECodec, dbc_path
from plant_sim.mrv.params import SENSOR_SCALES as S
from tests.fsw.apps.mrv.states import DEG, words


@pytest.fixture(scope="module")
def codec():
    return E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES)


def _app(codec, **changes):
    p = mrv.new_param_table()
    if changes:
        assert p.update(changes) is None
    return mrv.build(p, None, codec, C)


class Feed:
    """Frames as the plant sends them: 200 Hz IMU/INS_UV/INS_W/AIR, 100 Hz INS_ATT/INS_ALT."""

    def __init__(self, app, h_ft=80_000.0):
        self.app, self.k = app, 0
        self.wd = words(9000.0, 3 * DEG, 0.0, (0.0, 0.0, 0.0), 0.0, 3 * DEG, 3400.0, h_ft, 0.0, 8990.0)
        self.drop = set()
        self.invalid = set()

    def tick(self):
        a, w, k = self.app, self.wd, self.k
        st = lambda n: 0 if n in self.invalid else 1  # noqa: E731
        frames = []
        if k % 5 == 0:
            frames += [("IMU", {"P": w["p"], "Q": w["q"], "R": w["r"]}),
                       ("INS_UV", {"U": w["u"], "V": w["v"]}), ("INS_W", {"W": w["w"], "VH": w["vh"]}),
                       ("AIR", {"QBAR": w["qbar"]})]
        if k % 10 == 0:
            frames += [("INS_ATT", {"C31": w["c31"], "C32": w["c32"], "C33": w["c33"]}),
                       ("INS_ALT", {"H": w["h"], "HDOT": w["hdot"]})]
        for name, sig in frames:
            if name not in self.drop:
                a.on_input(name, {"STATUS": st(name), **sig})
        a.executive.run_tick(k)
        self.k += 1
        return dict(a.tx_frames(k))

    def run(self, n):
        out = None
        for _ in range(n):
            out = self.tick()
        return out


def test_dbc_scales_and_periods_are_the_laws(codec):
    for (frame, sig), lsb in mrv.LAW_SCALES.items():
        assert math.isclose(codec.scale(frame, sig), lsb)
    # the sensor LSBs of the plant (SensorScales) are the DBC's
    assert codec.scale("IMU", "P") == S.rate_rad_s and codec.scale("INS_UV", "U") == S.vel_fps
    assert codec.scale("INS_ATT", "C31") == S.dcm and codec.scale("INS_ALT", "H") == S.h_ft
    assert codec.scale("INS_ALT", "HDOT") == S.hdot_fps and codec.scale("AIR", "QBAR") == S.qbar_psf


def test_tables_for_another_design_are_refused(codec):
    p = mrv.new_param_table()
    assert p.update({"CTRL_CG": 0.70}) is None
    with pytest.raises(ValueError):
        mrv.build(p, None, codec, C)


def test_phases_latch_on_altitude(codec):
    f = Feed(_app(codec), h_ft=260_000.0)
    out = f.run(20)
    assert f.app.mode == COAST and out["ELEVON_A"]["D_R"] == 0        # section 7: elevons at zero
    f.wd["h"] = round(240_000.0 / S.h_ft)
    f.run(20)
    assert f.app.mode == INNER
    f.wd["h"] = round(120_000.0 / S.h_ft)
    f.run(20)
    assert f.app.mode == GUIDE
    f.wd["h"] = round(130_000.0 / S.h_ft)                              # latched: stays in GUIDE
    f.run(20)
    assert f.app.mode == GUIDE


def test_failsafe_on_imu_loss_trims_and_recovers(codec):
    f = Feed(_app(codec))
    f.run(200)
    assert f.app.mode == GUIDE
    f.drop.add("IMU")
    out = f.run(30)                                                     # deadline 12 ms
    assert f.app.mode == FAILSAFE and f.app.health_bits() & mrv.HEALTH_IMU
    fl = f.app.ctrl.fast_loop
    u0 = [fl._u0(i) for i in range(3)]
    d = fl.d
    assert d[0] == 2 * u0[1] + u0[0] and d[3] == 2 * u0[2] - u0[0]    # u = u0 (5-5), exact
    assert out["ELEVON_A"]["D_R"] == (d[0] + (1 << 12)) >> 13
    assert out["ELEVON_A"]["MODE"] == FAILSAFE
    f.drop.clear()
    f.run(20)
    assert f.app.mode == GUIDE and f.app.health_bits() == 0
    texts = [t for _, t in f.app.events]
    assert any(t.startswith("FAILSAFE") for t in texts) and texts[-1].startswith("GUIDE")
    f.invalid.add("IMU")                                                # valid bit cleared
    f.run(10)
    assert f.app.mode == FAILSAFE


def test_parameters_in_flight_keep_the_state(codec):
    f = Feed(_app(codec))
    f.run(300)
    sl = f.app.ctrl.slow_loop
    k_before, sat_before = list(sl.k), f.app.ctrl.fast_loop.sat_count
    assert f.app.params.update({"CTRL_KQ": 40.0, "CTRL_ORDER": 1, "GUID_H_CMD": 81_000.0}) is None
    f.app.apply_param_changes()
    assert sl.k == k_before and sl.order == 1 and f.app.ctrl.fast_loop.sat_count == sat_before
    assert f.app.ctrl.fast_loop.ik[1] == round(690.0 * 40.0 * 256)
    assert f.app.mode == GUIDE
    assert f.app.params.update({"CTRL_CG": 0.68}) is not None           # design: refused in flight


def test_manoeuvre_sequence_commands(codec):
    f = Feed(_app(codec, MAN_KIND=3, MAN_T0=0.5, MAN_DT=0.5))
    ctrl = f.app.ctrl
    f.run(300)
    assert ctrl.beta_from_cmd and ctrl.beta_cmd == 0 and ctrl.phi_cmd == 0      # pull-out
    f.run(310)                                                                   # t = 0.61 s
    assert ctrl.phi_cmd == ANGLE_Q.from_float(90 * DEG) and not ctrl.beta_from_cmd
    f.run(500)                                                                   # 1.11 s
    assert ctrl.phi_cmd == ANGLE_Q.from_float(-45 * DEG)
    f.run(1000)                                                                  # 2.11 s: +10 deg sideslip
    assert ctrl.beta_from_cmd and ctrl.beta_cmd == ANGLE_Q.from_float(10 * DEG) and ctrl.phi_cmd == 0
    f.run(500)                                                                   # 2.61 s: -15 deg
    assert ctrl.beta_cmd == ANGLE_Q.from_float(-15 * DEG)
    f.run(500)                                                                   # 3.11 s: released
    assert not ctrl.beta_from_cmd


def test_elevon_frames_round_to_the_dbc(codec):
    f = Feed(_app(codec))
    out = f.run(100)
    d = f.app.ctrl.fast_loop.d
    for key, i in (("D_R", 0), ("D_L", 1)):
        assert abs(out["ELEVON_A"][key] * codec.scale("ELEVON_A", key) - d[i] * DEFL_Q.lsb) <= 2**-17
