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
    """Frames as the plant sends them (``plant_sim.mrv.io``): 200 Hz IMU/IMU_R/INS_U/INS_V/
    INS_W/INS_VH/AIR, 100 Hz INS_ATT/INS_C33/INS_H/INS_HDOT, each with the low 16 bits of its
    sample tick; ``drop`` frames are left out, ``invalid`` ones flagged invalid, and ``lag``
    (frame -> ticks) delivers that frame's sample of ``lag`` ticks earlier (a late old sample)."""

    def __init__(self, app, h_ft=80_000.0, k0=0):
        self.app, self.k = app, k0
        self.wd = words(9000.0, 3 * DEG, 0.0, (0.0, 0.0, 0.0), 0.0, 3 * DEG, 3400.0, h_ft, 0.0, 8990.0)
        self.drop = set()
        self.invalid = set()
        self.lag = {}

    def tick(self):
        a, w, k = self.app, self.wd, self.k
        st = lambda n: 0 if n in self.invalid else 1  # noqa: E731
        frames = []
        if k % 5 == 0:
            frames += [("IMU", {"P": w["p"], "Q": w["q"]}), ("IMU_R", {"R": w["r"]}),
                       ("INS_U", {"U": w["u"]}), ("INS_V", {"V": w["v"]}), ("INS_W", {"W": w["w"]}),
                       ("INS_VH", {"VH": w["vh"]}), ("AIR", {"QBAR": w["qbar"]})]
        if k % 10 == 0:
            frames += [("INS_ATT", {"C31": w["c31"], "C32": w["c32"]}), ("INS_C33", {"C33": w["c33"], "PSI": w.get("psi", 0)}),
                       ("INS_H", {"H": w["h"]}), ("INS_HDOT", {"HDOT": w["hdot"]})]
        for name, sig in frames:
            if name not in self.drop:
                tick = (k - self.lag.get(name, 0)) & mrv.SAMPLE_MASK
                a.on_input(name, {"STATUS": st(name), "SAMPLE_TICK": tick, **sig})
        a.executive.run_tick(k)
        self.k += 1
        return dict(a.tx_frames(k))

    def run(self, n):
        """``n`` ticks; the newest elevon frames (sent at the 200 Hz fast-loop ticks only)."""
        out = None
        for _ in range(n):
            out = self.tick() or out
        return out


def test_dbc_scales_and_periods_are_the_laws(codec):
    for (frame, sig), lsb in mrv.LAW_SCALES.items():
        assert math.isclose(codec.scale(frame, sig), lsb)
    # the sensor LSBs of the plant (SensorScales) are the DBC's
    assert codec.scale("IMU", "P") == S.rate_rad_s and codec.scale("INS_U", "U") == S.vel_fps
    assert codec.scale("INS_ATT", "C31") == S.dcm and codec.scale("INS_H", "H") == S.h_ft
    assert codec.scale("INS_HDOT", "HDOT") == S.hdot_fps and codec.scale("AIR", "QBAR") == S.qbar_psf
    # every sensor frame carries its sample tick, and the build checks it (issue 9)
    for frame in mrv.SENSOR_FRAMES:
        assert mrv.LAW_SCALES[(frame, "SAMPLE_TICK")] == 1.0
        assert codec.scale(frame, "SAMPLE_TICK") == 1.0


def test_a_dbc_without_sample_ticks_is_refused(tmp_path):
    # a catalog whose IMU_R frame lost its SAMPLE_TICK (that input aged by arrival again)
    # does not fly: the build's contract check (fsw.contract) covers the sample ticks
    text = dbc_path(mrv.APP).read_text()
    head, frame = text.split("BO_ 273 IMU_R: 8 PLANT", 1)
    body, rest = frame.split("\n\n", 1)
    body = "\n".join(ln for ln in body.splitlines() if "SAMPLE_TICK" not in ln)
    rest = rest.replace('CM_ SG_ 273 SAMPLE_TICK', 'CM_ SG_ 273 R')
    bad = tmp_path / "mrv.dbc"
    bad.write_text(head + "BO_ 273 IMU_R: 8 PLANT" + body + "\n\n" + rest)
    codec = E2ECodec(bad, rx_names=mrv.RX_NAMES)
    with pytest.raises((KeyError, ValueError)):
        mrv.build(mrv.new_param_table(), None, codec, C)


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


# -- freshness by the sample's own tick (issue 9) ------------------------------------------

def _failsafe_after(codec, how):
    """A GUIDE app, then 30 ticks with ``how(feed)`` applied: (mode, health bits, elevons)."""
    f = Feed(_app(codec))
    f.run(200)
    assert f.app.mode == GUIDE
    how(f)
    out = f.run(30)
    return f, out


def test_late_old_imu_sample_is_stale_as_a_silent_imu(codec):
    # the IMU keeps arriving every 5 ms, but each sample is 20 ticks old (deadline 12 ms =
    # 12 ticks, HLTH_IMU_TMO): aged by its SAMPLE_TICK it is stale -> FAILSAFE, elevons at
    # trim, exactly the reaction to a silent IMU (aged by arrival it would count as fresh)
    late, out_late = _failsafe_after(codec, lambda f: f.lag.update({"IMU_R": 20}))
    silent, out_silent = _failsafe_after(codec, lambda f: f.drop.add("IMU_R"))
    assert late.app.mode == silent.app.mode == FAILSAFE
    assert late.app.health_bits() == silent.app.health_bits() == mrv.HEALTH_IMU
    assert out_late == out_silent
    late.lag.clear()
    late.run(20)
    assert late.app.mode == GUIDE and late.app.health_bits() == 0


def test_sample_at_the_deadline_is_used_and_one_older_is_not(codec):
    # deadline 12 ticks: a sample taken 12 ticks before the fast task is fresh, 13 is stale;
    # the frames arrive at ticks = 0 mod 5, the fast task runs at the same ticks
    for lag, mode in ((12, GUIDE), (13, FAILSAFE)):
        f, _ = _failsafe_after(codec, lambda f, lag=lag: f.lag.update({"IMU": lag, "IMU_R": lag}))
        assert f.app.mode == mode, lag


def test_late_old_ins_sample_is_stale_as_a_silent_ins(codec):
    # INS deadline 30 ms: a 40-tick-old altitude sample is the same as no altitude
    late, _ = _failsafe_after(codec, lambda f: f.lag.update({"INS_H": 40}))
    silent, _ = _failsafe_after(codec, lambda f: f.drop.add("INS_H"))
    assert late.app.health_bits() == silent.app.health_bits() == mrv.HEALTH_INS
    held = list(late.app.ctrl.slow_loop.k)
    late.run(20)
    assert late.app.ctrl.slow_loop.k == held              # the slow loop is not run, as in silence


def test_sample_tick_unwraps_across_the_16_bit_wrap_and_ahead_counts_as_now(codec):
    f = Feed(_app(codec), k0=(1 << 16) - 300)      # 0.3 s before the sample tick wraps
    f.run(600)
    assert f.app.mode == GUIDE and f.app.health_bits() == 0
    assert all(m.stale_ticks <= 5 for m in f.app.monitors.values())   # the start-up only
    f.lag.update({"IMU": -3, "IMU_R": -3})           # a plant clock ahead (realtime): taken now
    f.run(30)
    assert f.app.mode == GUIDE


def test_elevon_frames_at_the_fast_loop_ticks_only(codec):
    # ELEVON_A/B go out with each fast-loop run (every 5th 1 ms tick, the DBC's cycle time);
    # nothing between: the plant holds the newest command
    f = Feed(_app(codec))
    sent = [bool(f.tick()) for _ in range(20)]
    assert sent == [k % mrv.FAST_DIV == 0 for k in range(20)]
    assert codec.cycle_time_s("ELEVON_A") == codec.cycle_time_s("ELEVON_B") == mrv.FAST_DIV / mrv.BASE_HZ


# -- split samples: the halves of one sample carry one tick ----------------------------------

def _skewed_tick(f, frame, old_signals):
    """One fast-loop tick of ``f`` in which ``frame`` carries the previous sample (its old
    words and the SAMPLE_TICK of 5 ticks before) while its partners carry this tick's."""
    k = f.k
    assert k % 10 == 0
    f.drop.add(frame)
    f.app.on_input(frame, {"STATUS": 1, "SAMPLE_TICK": (k - 5) & mrv.SAMPLE_MASK, **old_signals})
    f.tick()
    f.drop.discard(frame)


def test_imu_halves_of_different_ticks_are_not_used_as_one(codec):
    # p, q (IMU) of this tick with r (IMU_R) of the tick before: that sample never existed;
    # the fast loop keeps the last whole one (5 ticks old, within the 12 ms deadline: still
    # GUIDE), counts the mismatch, and takes the next whole sample (spin: fsw/apps/spin/app.py)
    f = Feed(_app(codec))
    f.run(200)
    a = f.app
    old = (a.p, a.q, a.r)
    f.wd.update(p=round(0.3 / S.rate_rad_s), q=round(-0.2 / S.rate_rad_s), r=round(0.1 / S.rate_rad_s))
    _skewed_tick(f, "IMU_R", {"R": old[2]})
    assert (a.p, a.q, a.r) == old and a.mode == GUIDE
    assert a.stats()["samples"]["IMU"]["mismatches"] == 1
    f.run(5)
    assert (a.p, a.q, a.r) == (f.wd["p"], f.wd["q"], f.wd["r"])


def test_a_persistent_imu_skew_is_a_stale_imu(codec):
    # IMU_R always one fast tick behind IMU: no whole sample is ever taken again, the last
    # ages past the 12 ms deadline: FAILSAFE (elevons at trim), back when the halves agree
    f, _ = _failsafe_after(codec, lambda f: f.lag.update({"IMU_R": 5}))
    assert f.app.mode == FAILSAFE and f.app.health_bits() == mrv.HEALTH_IMU
    assert f.app.sample_monitors["IMU"].stale_episodes == 1
    f.lag.clear()
    f.run(10)
    assert f.app.mode == GUIDE


def test_dcm_row_halves_of_different_ticks_are_not_used_as_one(codec):
    # c31, c32 (INS_ATT) of this tick with c33 (INS_C33) of the one before: the slow loop's
    # phi = atan2(c32, c33) would mix two attitudes; the row is kept whole
    f = Feed(_app(codec))
    f.run(200)
    a = f.app
    old = (a.c31, a.c32, a.c33)
    f.wd.update(c32=round(0.5 / S.dcm), c33=round(0.85 / S.dcm))
    _skewed_tick(f, "INS_C33", {"C33": old[2], "PSI": 0})
    assert (a.c31, a.c32, a.c33) == old
    assert a.stats()["samples"]["INS_ATT"]["mismatches"] == 1
    f.run(10)
    assert (a.c32, a.c33) == (f.wd["c32"], f.wd["c33"])


class _Tlm:
    """A telemetry sink that keeps every ATTITUDE and NAMED_VALUE_FLOAT it is given."""

    def __init__(self):
        self.att, self.nvf = [], {}

    def attitude(self, ms, roll, pitch, yaw, p, q, r):
        self.att.append((roll, pitch, yaw, p, q, r))

    def named_value_float(self, ms, name, value):
        self.nvf[name] = value

    def __getattr__(self, name):
        return lambda *a, **k: None


def test_attitude_telemetry_is_roll_and_pitch_of_the_ins():
    # ATTITUDE carries the Euler roll phi = atan2(c32, c33) (4-13) and the pitch
    # theta = asin(-c31) of the INS DCM row (3-2-1 Euler angles; not the angle of attack)
    # and the yaw of the INS heading (INS_C33.PSI, BAM16: 0.0055 deg per count) in
    # [-180, 180) deg as MAVLink has it: 250 deg is sent as -110 deg (before: yaw 0 always)
    p = mrv.new_param_table()
    tlm = _Tlm()
    app = mrv.build(p, tlm, E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES), C)
    f = Feed(app)
    f.wd.update(words(9000.0, 6 * DEG, 0.0, (0.0, 0.0, 0.0), 20 * DEG, -7 * DEG, 3400.0, 80_000.0,
                      0.0, 8990.0))
    for heading, yaw_deg in ((30.0, 30.0), (250.0, -110.0)):
        f.wd["psi"] = round(heading / 360.0 * 65536)
        f.run(200)
        roll, pitch, yaw = tlm.att[-1][:3]
        assert math.degrees(roll) == pytest.approx(20.0, abs=0.01)      # DCM LSB 2^-14: 0.004 deg
        assert math.degrees(pitch) == pytest.approx(-7.0, abs=0.01)
        assert math.degrees(yaw) == pytest.approx(yaw_deg, abs=0.003)   # half a BAM16 count
    assert math.degrees(tlm.nvf["alpha"]) == pytest.approx(6.0, abs=0.01)


def test_wn_schedule_top_and_guidance_damping_are_parameters(codec):
    # (7-1) reading A with W = CTRL_WN_MAX: W sqrt(qbar / 1e4) clipped to [W/sqrt(10), W];
    # section 7's W = 3 sqrt(10) by default; W = 6 rad/s in flight: 6 sqrt(0.4) = 3.795 rad/s
    # at 4000 psf, 6 at 20,000 psf, 6/sqrt(10) = 1.897 at 50 psf (1 LSB of RATE_Q: 6e-8)
    f = Feed(_app(codec))
    f.run(50)
    sl = f.app.ctrl.slow_loop
    q = lambda psf: round(psf / S.qbar_psf)  # noqa: E731
    assert sl.schedule(q(4000.0)) * 2.0**-24 == pytest.approx(3.0 * math.sqrt(10.0) * math.sqrt(0.4), abs=1e-6)
    assert f.app.params.update({"CTRL_WN_MAX": 6.0, "GUID_ZH": 0.7}) is None
    f.app.apply_param_changes()
    assert sl.schedule(q(4000.0)) * 2.0**-24 == pytest.approx(6.0 * math.sqrt(0.4), abs=1e-6)
    assert sl.schedule(q(20000.0)) * 2.0**-24 == pytest.approx(6.0, abs=1e-6)
    assert sl.schedule(q(50.0)) * 2.0**-24 == pytest.approx(6.0 / math.sqrt(10.0), abs=1e-6)
    g = f.app.ctrl.guide
    assert g._twz == round(2.0 * 0.7 * 0.2 * 2**30)      # 2 zh wh, Q30 (GUID_WH 0.2 rad/s)
    assert mrv.SCENARIO_KEYS["control.wn_max"] == "CTRL_WN_MAX" and mrv.SCENARIO_KEYS["guidance.zh"] == "GUID_ZH"


def test_wn_schedule_break_points_are_parameters(codec):
    # (7-1) reading A with break points Q_lo, Q_hi (CTRL_WN_QLO / CTRL_WN_QHI):
    # W sqrt(qbar / Q_hi) clipped to [W sqrt(Q_lo / Q_hi), W]. Defaults 1000 / 10,000 psf:
    # the document's 3 rad/s below 1000 psf and 3 sqrt(4000 / 1000) = 6 rad/s at 4000 psf.
    # Moved in flight to 2000 / 8000 psf (W = 3 sqrt(10) = 9.487): W / 2 = 4.743 below 2000,
    # W sqrt(4000 / 8000) = 6.708 at 4000, W above 8000 psf (1 LSB of RATE_Q: 6e-8 rad/s).
    # Before: no such parameters (the break points were constants of slow_loop.py).
    f = Feed(_app(codec))
    f.run(50)
    sl = f.app.ctrl.slow_loop
    q = lambda psf: round(psf / S.qbar_psf)  # noqa: E731
    wn = lambda psf: sl.schedule(q(psf)) * 2.0**-24  # noqa: E731
    w = 3.0 * math.sqrt(10.0)
    assert wn(500.0) == pytest.approx(3.0, abs=1e-6) and wn(4000.0) == pytest.approx(6.0, abs=1e-6)
    assert f.app.params.update({"CTRL_WN_QLO": 2000.0, "CTRL_WN_QHI": 8000.0}) is None
    f.app.apply_param_changes()
    assert wn(1000.0) == pytest.approx(w / 2.0, abs=1e-6)
    assert wn(4000.0) == pytest.approx(w * math.sqrt(0.5), abs=1e-6)
    assert wn(9000.0) == pytest.approx(w, abs=1e-6)
    assert mrv.SCENARIO_KEYS["control.wn_qbar_lo_psf"] == "CTRL_WN_QLO"
    assert mrv.SCENARIO_KEYS["control.wn_qbar_hi_psf"] == "CTRL_WN_QHI"


@pytest.mark.parametrize("changes, words", [
    ({"CTRL_WN_QLO": 10_000.0, "CTRL_WN_QHI": 5000.0}, ("CTRL_WN_QLO", "below", "CTRL_WN_QHI")),
    ({"CTRL_WN_QLO": 10_000.0}, ("CTRL_WN_QLO", "below")),          # equal to the default Q_hi
    ({"CTRL_WN_QHI": 50.0}, ("CTRL_WN_QHI",)),                      # under its 100 psf minimum
    ({"CTRL_WN_QLO": 0.0}, ("CTRL_WN_QLO",)),                       # under its 10 psf minimum
])
def test_wn_break_points_out_of_order_or_range_are_refused(codec, changes, words):
    p = mrv.new_param_table()
    why = p.update(changes)
    assert why is not None and all(w in why for w in words), why
    assert p.values()["CTRL_WN_QLO"] == 1000.0 and p.values()["CTRL_WN_QHI"] == 10_000.0  # unchanged


def test_air_data_staleness_is_counted_with_the_samples(codec):
    # review 12c: fsw_stats app.samples listed the IMU and INS samples only; a silent AIR
    # frame (qbar, the wn schedule's input) for 60 ticks, past its deadline (HLTH_INS_TMO
    # 30 ms), is one stale episode there as in the frame monitors, with no mismatch (one frame)
    f, _ = _failsafe_after(codec, lambda f: f.drop.add("AIR"))
    f.run(30)
    assert f.app.health_bits() == mrv.HEALTH_AIR
    f.drop.clear()
    f.run(20)
    air = f.app.stats()["samples"]["AIR"]
    assert air["stale_episodes"] == 1 and air["mismatches"] == 0
    assert 0 < air["stale_ticks"] == f.app.stats()["inputs"]["AIR"]["stale_ticks"]
