"""The maneuvering reentry vehicle app (seed 003): dynamic inversion with trim-table lookup,
frames to the fixed-point chain (:class:`fsw.apps.mrv.controller.MrvController`) and back.

Inputs (DBC ``mrv``): ``IMU`` (p, q), ``IMU_R`` (r), ``INS_U``, ``INS_V``, ``INS_W`` (body
velocity), ``INS_VH`` (horizontal speed) and ``AIR`` (qbar) every 5th base tick (200 Hz);
``INS_ATT`` (c31, c32), ``INS_C33`` (c33, heading), ``INS_H`` and ``INS_HDOT`` every 10th (100 Hz). Every
sensor frame carries the low 16 bits of the tick its sample was taken at (``SAMPLE_TICK``);
each input is aged by that tick, not by its arrival (:mod:`fsw.health`): a sample that arrives
late is as stale as it is old, and a late IMU sample older than the deadline is FAILSAFE
exactly as a silent IMU. The 16-bit tick is unwrapped against the fast task's tick within
+-32,768 ticks (32.8 s). Outputs at every fast-loop tick (200 Hz, held by the plant
between): ``ELEVON_A`` (mode, right and left elevon), ``ELEVON_B`` (saturation flag, top and
bottom).

Rate groups (base 1 kHz, the bench's base tick; notes section 3 rates [C]):

=========  =======  ==========================================================
group      divisor  task
=========  =======  ==========================================================
guidance   50       altitude hold (20 Hz) and the manoeuvre sequence
slow       10       phi / alpha / beta inversion with the desired dynamics (100 Hz)
fast       5        health, modes, rate loop and elevon allocation (200 Hz)
telemetry  1000/TLM ATTITUDE, SERVO_OUTPUT_RAW, NAMED_VALUE_FLOAT
heartbeat  1000     HEARTBEAT, SYS_STATUS, parameter and command service
=========  =======  ==========================================================

The flow condition (aT, phia) and the tables' location are computed once per tick by the
first group that runs. Each guidance tick the outer loop's commands and wn go into a
:class:`fsw.apps.mrv.recorder.CommandRecorder` (``stats()["command_log"]``), and the fast
loop keeps the smallest and largest det N it inverted (``inv_det_min`` / ``_max``): the summary's tracking and
conditioning figures come from the fsw's own record. Modes (:mod:`fsw.apps.mrv.modes`): COAST above 250 kft (elevons 0),
INNER (rates to zero) below, GUIDE below 125 kft, INNER again while the INS or air data is
stale in GUIDE (the slow loop cannot see phi, alpha, beta: body rates held at zero, an
event), FAILSAFE while the IMU is stale or corrupt (elevons to the trim of the tables), back
to the latched phase when fresh rates return. Inputs, health and mode are taken once per
tick, before the first group runs, so guidance and slow loop fly the mode of their tick; the
first command of GUIDE comes from the first whole sample in GUIDE (the guidance runs then,
if that is not a guidance tick), never the zeros of before: a level start in GUIDE is
commanded its trim alpha from tick 0.
A sample of the IMU (p, q, r) or INS spans two or more 8-byte frames (classic CAN: no room
for 16 tick bits beside three 16-bit rates): the body rates (``IMU`` + ``IMU_R``), the body
velocity and horizontal speed (``INS_U``, ``INS_V``, ``INS_W``, ``INS_VH``), the DCM row
(``INS_ATT`` + ``INS_C33``) and the vertical channel (``INS_H`` + ``INS_HDOT``). The frames go
into staging words; once per tick, before the first group runs, a sample whose frames all
carry the same SAMPLE_TICK is taken whole into the words the laws read, and a sample whose
halves come from different ticks (a frame lost, or late) is not taken: the laws keep the last
whole one, which ages by its own tick (a per-sample :class:`~fsw.health.InputMonitor`), and the
mismatch is counted (``stats()["samples"]``, which lists the one-frame air data too). Each frame is also aged by its own SAMPLE_TICK;
the input is usable only while every frame of it and its last whole sample are fresh.
"""

from __future__ import annotations

import math

from fsw.apps.mrv.controller import MrvController
from fsw.apps.mrv.fast_loop import DET_MAX_NONE, DET_NONE
from fsw.apps.mrv.modes import COAST, FAILSAFE, GUIDE, INNER, MODES
from fsw.apps.mrv.recorder import CommandRecorder
from fsw.apps.mrv.scales import (ANGLE_Q, DCM_IN_FRAC, DEFL_Q, H_IN_FRAC, HDOT_IN_FRAC, NMAT_Q,
                                 QBAR_IN_FRAC, RATE_IN_FRAC, RATE_Q, VEL_IN_FRAC)
from fsw.apps.mrv.sequence import ManoeuvreSequence
from fsw.apps.mrv.slow_loop import CONSTANT, SCHEDULED, WN_MAX_RAD_S, WN_QBAR_HI_PSF, WN_QBAR_LO_PSF
from fsw.apps.app_base import (BASE_HZ, MAV_SEVERITY_NOTICE, MAV_SEVERITY_WARNING, TELEMETRY_KEYS,
                               FlightApp, deadline_ticks, telemetry_rate_param, telemetry_rate_problem)
from fsw.contract import check_build
from fsw.executive import RateGroup
from fsw.health import SAMPLE_MASK, InputMonitor, sample_tick
from fsw.params import BOOT, DESIGN, ParamDef, ParamTable

APP = "mrv"
FAST_DIV, SLOW_DIV, GUIDANCE_DIV = 5, 10, 50
HEALTH_IMU, HEALTH_INS, HEALTH_AIR = 1, 2, 4
ELEVON_FRAC = 16          #: ELEVON_A/B deflections: 2^-16 rad per count
HEADING_BITS = 16         #: INS_C33.PSI: heading, 2^-16 turn per count (BAM16, unsigned)
_HEADING_LSB = 2.0 * math.pi / (1 << HEADING_BITS)   #: rad per count (telemetry only)
_HEADING_HALF = 1 << (HEADING_BITS - 1)
_ELEVON_SHIFT = DEFL_Q.frac_bits - ELEVON_FRAC
_NO_FRAMES = ()
_MODE_TEXT = ("COAST: elevons at zero above the inner-loop altitude",
              "INNER: body-rate loop on (rates to zero)",
              "GUIDE: outer loop and guidance on",
              "FAILSAFE: IMU stale or corrupt, elevons to trim")
_INS_STALE_TEXT = "INNER: INS or air data stale in GUIDE, outer loop off, body rates held at zero"
_DET_LSB = 2.0 ** (-3 * NMAT_Q.frac_bits)   #: det N of fsw.mat3 (three NMAT_Q factors)

PARAMS = [
    ParamDef("CTRL_KP", 30.0, 1.0, 100.0, "rad/s", "roll-rate loop gain kp (4-12; notes: 30, 57 deg PM at 20 Hz)"),
    ParamDef("CTRL_KQ", 30.0, 1.0, 100.0, "rad/s", "pitch-rate loop gain kq"),
    ParamDef("CTRL_KR", 30.0, 1.0, 100.0, "rad/s", "yaw-rate loop gain kr"),
    ParamDef("CTRL_WN_MODE", 0, 0, 1, "", "desired-dynamics wn: 0 scheduled on qbar (7-1 reading A), 1 constant (Figure 7-16)", integer=True,
             choices=("scheduled", "constant")),
    ParamDef("CTRL_WN_CONST", 3.0, 0.5, 20.0, "rad/s", "wn when constant (section 7: 3.0)"),
    ParamDef("CTRL_WN_MAX", WN_MAX_RAD_S, 1.0, 30.0, "rad/s", "scheduled wn top W: W sqrt(qbar/CTRL_WN_QHI) in [W sqrt(CTRL_WN_QLO/CTRL_WN_QHI), W] (7-1 reading A: 3 sqrt(10))"),
    ParamDef("CTRL_WN_QLO", WN_QBAR_LO_PSF, 10.0, 50_000.0, "psf", "scheduled wn: lower break point, wn constant below (7-1 reading A: 1000)"),
    ParamDef("CTRL_WN_QHI", WN_QBAR_HI_PSF, 100.0, 100_000.0, "psf", "scheduled wn: upper break point, wn = W above (7-1 reading A: 10,000)"),
    ParamDef("CTRL_ORDER", 2, 1, 2, "", "outer-loop desired dynamics order (2 nominal, 1 Figure 7-15)", integer=True),
    ParamDef("CTRL_ZETA", 1.0, 0.3, 2.0, "", "desired-dynamics damping (section 7: one)"),
    ParamDef("CTRL_LIM", 20.0, 1.0, 45.0, "deg", "elevon command limit (Table 7-1: 20 deg); in a scenario run the plant's "
             "actuator.limit_deg (same range), given by the same key (PLANT_KEYS)"),
    ParamDef("CTRL_CG", 0.69, 0.60, 0.75, "", "controller CG of the trim tables, fraction of the length (section 7: 69 %; tables designable for ~0.608-0.691 only)", apply=DESIGN),
    ParamDef("GUID_H_CMD", 80000.0, 20000.0, 200000.0, "ft", "commanded altitude (section 7: 80 kft)"),
    ParamDef("GUID_ALPHA_LIM", 10.0, 1.0, 20.0, "deg", "guidance angle-of-attack limit (section 7: 10 deg)"),
    ParamDef("GUID_WH", 0.2, 0.02, 2.0, "rad/s", "guidance altitude-loop frequency [C]"),
    ParamDef("GUID_ZH", 1.0, 0.3, 2.0, "", "guidance altitude-loop damping [C]"),
    ParamDef("MODE_INNER_H", 250000.0, 50000.0, 400000.0, "ft", "inner loop on at this altitude (section 7: 250 kft)", apply=BOOT),
    ParamDef("MODE_OUTER_H", 125000.0, 30000.0, 400000.0, "ft", "outer loop and guidance on (section 7: 125 kft)", apply=BOOT),
    ParamDef("MAN_KIND", 0, 0, 4, "", "manoeuvres: 0 none, 1 rolls 90/-45/0, 2 sideslips +10/-15/0, 3 both, 4 slow 360 deg roll", integer=True),
    ParamDef("MAN_T0", 130.0, 0.0, 2000.0, "s", "time of the first manoeuvre step from boot"),
    ParamDef("MAN_DT", 15.0, 0.5, 100.0, "s", "time between manoeuvre steps"),
    ParamDef("MAN_ROLL_RATE", 0.0, 0.0, 90.0, "deg/s", "slow-roll rate (Figure 7-17)"),
    ParamDef("HLTH_IMU_TMO", 0.012, 0.006, 0.1, "s", "IMU frame deadline (two 5 ms frames missed)"),
    ParamDef("HLTH_INS_TMO", 0.03, 0.011, 1.0, "s", "INS / air-data frame deadline"),
    telemetry_rate_param(20),
]

#: scenario keys (``hil run --set``) that map onto parameters of this app
SCENARIO_KEYS = {
    "control.kp": "CTRL_KP", "control.kq": "CTRL_KQ", "control.kr": "CTRL_KR",
    "control.wn_mode": "CTRL_WN_MODE", "control.wn_const": "CTRL_WN_CONST",
    "control.outer_order": "CTRL_ORDER", "control.zeta": "CTRL_ZETA",
    "control.wn_max": "CTRL_WN_MAX", "guidance.zh": "GUID_ZH",
    "control.wn_qbar_lo_psf": "CTRL_WN_QLO", "control.wn_qbar_hi_psf": "CTRL_WN_QHI",
    "control.cg_frac": "CTRL_CG",
    "guidance.h_cmd_ft": "GUID_H_CMD", "guidance.alpha_limit_deg": "GUID_ALPHA_LIM",
    "guidance.wh_rad_s": "GUID_WH", "manoeuvre.kind": "MAN_KIND", "manoeuvre.t0_s": "MAN_T0",
    "manoeuvre.dt_s": "MAN_DT", "manoeuvre.roll_rate_deg_s": "MAN_ROLL_RATE",
    "control.imu_deadline_s": "HLTH_IMU_TMO", "control.ins_deadline_s": "HLTH_INS_TMO",
    **TELEMETRY_KEYS,
}

#: plant settings (scenario keys) the flight software is given too, as these parameters: the
#: servos' position limit is the allocation's clip, so the two cannot disagree in a scenario run
PLANT_KEYS = {"actuator.limit_deg": "CTRL_LIM"}

_IMU_FRAMES = ("IMU", "IMU_R")
_INS_FRAMES = ("INS_U", "INS_V", "INS_W", "INS_VH", "INS_ATT", "INS_C33", "INS_H", "INS_HDOT")
SENSOR_FRAMES = _IMU_FRAMES + _INS_FRAMES + ("AIR",)
RX_NAMES = ("TICK",) + SENSOR_FRAMES
_SLOT = {name: i for i, name in enumerate(SENSOR_FRAMES)}   #: frame -> index of its state
_IMU_SLOTS = tuple(_SLOT[n] for n in _IMU_FRAMES)
_INS_SLOTS = tuple(_SLOT[n] for n in _INS_FRAMES)
_AIR_SLOT = _SLOT["AIR"]
_ALL_SLOTS = tuple(range(len(SENSOR_FRAMES)))
#: samples split over frames that must carry one SAMPLE_TICK to be used together
SAMPLES = (("IMU", _IMU_FRAMES), ("INS_VEL", ("INS_U", "INS_V", "INS_W", "INS_VH")),
           ("INS_ATT", ("INS_ATT", "INS_C33")), ("INS_VERT", ("INS_H", "INS_HDOT")))
_SAMPLE_SLOTS = tuple(tuple(_SLOT[n] for n in frames) for _, frames in SAMPLES)
S_IMU, S_VEL, S_ATT, S_VERT = 0, 1, 2, 3      #: index of each sample in SAMPLES
_INS_SAMPLES = (S_VEL, S_ATT, S_VERT)
#: staging words of the split samples (index into MrvApp.staged)
_P, _Q, _R, _U, _V, _W, _VH, _C31, _C32, _C33, _PSI, _H, _HDOT = range(13)

#: (frame, signal) -> the scale the laws are built for; build() refuses a DBC that differs
LAW_SCALES = {
    ("IMU", "P"): 2.0**-RATE_IN_FRAC, ("IMU", "Q"): 2.0**-RATE_IN_FRAC, ("IMU_R", "R"): 2.0**-RATE_IN_FRAC,
    ("INS_U", "U"): 2.0**-VEL_IN_FRAC, ("INS_V", "V"): 2.0**-VEL_IN_FRAC,
    ("INS_W", "W"): 2.0**-VEL_IN_FRAC, ("INS_VH", "VH"): 2.0**-VEL_IN_FRAC,
    ("INS_ATT", "C31"): 2.0**-DCM_IN_FRAC, ("INS_ATT", "C32"): 2.0**-DCM_IN_FRAC,
    ("INS_C33", "C33"): 2.0**-DCM_IN_FRAC, ("INS_C33", "PSI"): _HEADING_LSB, ("INS_H", "H"): 2.0**-H_IN_FRAC,
    ("INS_HDOT", "HDOT"): 2.0**-HDOT_IN_FRAC, ("AIR", "QBAR"): 2.0**-QBAR_IN_FRAC,
    ("ELEVON_A", "D_R"): 2.0**-ELEVON_FRAC, ("ELEVON_A", "D_L"): 2.0**-ELEVON_FRAC,
    ("ELEVON_B", "D_T"): 2.0**-ELEVON_FRAC, ("ELEVON_B", "D_B"): 2.0**-ELEVON_FRAC,
    # every sensor frame is aged by its own sample tick, in base ticks (issue 9)
    **{(f, "SAMPLE_TICK"): 1.0 for f in SENSOR_FRAMES},
}
#: frame -> period the rate groups assume (s)
LAW_PERIODS = {**{f: FAST_DIV / BASE_HZ for f in ("IMU", "IMU_R", "INS_U", "INS_V", "INS_W", "INS_VH", "AIR")},
               **{f: SLOW_DIV / BASE_HZ for f in ("INS_ATT", "INS_C33", "INS_H", "INS_HDOT")},
               "ELEVON_A": FAST_DIV / BASE_HZ, "ELEVON_B": FAST_DIV / BASE_HZ}

#: parameters per configure() call
FAST_PARAMS = frozenset({"CTRL_KP", "CTRL_KQ", "CTRL_KR", "CTRL_LIM"})
SLOW_PARAMS = frozenset({"CTRL_ZETA", "CTRL_ORDER", "CTRL_WN_MODE", "CTRL_WN_CONST", "CTRL_WN_MAX",
                         "CTRL_WN_QLO", "CTRL_WN_QHI"})
GUID_PARAMS = frozenset({"GUID_H_CMD", "GUID_WH", "GUID_ZH", "GUID_ALPHA_LIM"})
MAN_PARAMS = frozenset({"MAN_KIND", "MAN_T0", "MAN_DT", "MAN_ROLL_RATE"})


def check_params(v: dict[str, float]) -> str | None:
    """Cross-parameter checks: telemetry divisor, phase altitudes in order, wn break points
    in order."""
    why = telemetry_rate_problem(v)
    if why:
        return why
    if v["MODE_OUTER_H"] > v["MODE_INNER_H"]:
        return "MODE_OUTER_H must not be above MODE_INNER_H (the inner loop comes on first)"
    if v["CTRL_WN_QLO"] >= v["CTRL_WN_QHI"]:
        return (f"CTRL_WN_QLO={v['CTRL_WN_QLO']:g} psf must be below CTRL_WN_QHI={v['CTRL_WN_QHI']:g} psf "
                "(the wn schedule's break points, 7-1)")
    return None


def new_param_table() -> ParamTable:
    return ParamTable(PARAMS, check_params)


def build(params: ParamTable, telemetry, codec, tables) -> "MrvApp":
    """The app for ``params`` with the coefficient tables ``tables``; refuses a DBC whose
    scales or cycle times differ from the laws', and tables made for other design parameters."""
    check_build(codec, LAW_SCALES, LAW_PERIODS, params, tables)
    return MrvApp(params, telemetry, tables)


class MrvApp(FlightApp):
    """The app's state, tasks and frame mapping; driven by :class:`fsw.node.FswNode`."""

    rx_names = RX_NAMES
    MODES = MODES
    FLYING_MODES = HEALTHY_MODES = (COAST, INNER, GUIDE)   # every mode but FAILSAFE
    FAILSAFE_MODE = FAILSAFE
    LOAD_GROUP, LOAD_HZ = 2, BASE_HZ // FAST_DIV   # the fast group (200 Hz)

    def __init__(self, params: ParamTable, telemetry, tables) -> None:
        super().__init__(params, telemetry, tables)
        self.p = self.q = self.r = 0
        self.u = self.v = self.w = self.vh = 0
        self.c31, self.c32, self.c33 = 0, 0, 1 << DCM_IN_FRAC
        self.psi = 0              # INS heading, BAM16 (telemetry only)
        self.h = self.hdot = self.qbar = 0
        n = len(SENSOR_FRAMES)
        self.valid = [0] * n      # STATUS bit 0 of each frame's newest sample
        self.sample = [0] * n     # its SAMPLE_TICK (16 bits)
        self.pending = [0] * n    # 1: a sample arrived since the last intake
        self.staged = [0] * 13    # the split samples' words as they arrive (_P ... _HDOT)
        self.staged[_C33] = self.c33
        self.mismatches = [0] * len(SAMPLES)   # samples refused: halves of different ticks
        self.imu_ok = self.ins_ok = self.air_ok = 0
        self._located = -1
        self.guide_tick = -1
        self.commanded = 0        # 1 once the guidance has written the outer loop's commands
        v = params.values()
        self.ctrl = MrvController((v["CTRL_KP"], v["CTRL_KQ"], v["CTRL_KR"]), int(v["CTRL_ORDER"]),
                                  CONSTANT if v["CTRL_WN_MODE"] else SCHEDULED, v["CTRL_WN_CONST"],
                                  v["GUID_H_CMD"], v["CTRL_LIM"], v["MODE_INNER_H"], v["MODE_OUTER_H"],
                                  SLOW_DIV / BASE_HZ, tables)
        self.ctrl.slow_loop.configure(v["CTRL_ZETA"], int(v["CTRL_ORDER"]),
                                      CONSTANT if v["CTRL_WN_MODE"] else SCHEDULED, v["CTRL_WN_CONST"],
                                      v["CTRL_WN_MAX"], v["CTRL_WN_QLO"], v["CTRL_WN_QHI"])
        self.ctrl.guide.configure(v["GUID_H_CMD"], v["GUID_WH"], v["GUID_ZH"], v["GUID_ALPHA_LIM"])
        self.mode = self.ctrl.modes.mode
        self.recorder = CommandRecorder(GUIDANCE_DIV)
        self.seq = ManoeuvreSequence(int(v["MAN_KIND"]), round(v["MAN_T0"] * BASE_HZ),
                                     round(v["MAN_DT"] * BASE_HZ), v["MAN_ROLL_RATE"], BASE_HZ)
        imu, ins = deadline_ticks(v["HLTH_IMU_TMO"]), deadline_ticks(v["HLTH_INS_TMO"])
        self.monitors = {name: InputMonitor(name, imu if name in _IMU_FRAMES else ins)
                         for name in SENSOR_FRAMES}
        self.mon_imu = self.monitors["IMU"]
        self._mons = tuple(self.monitors[name] for name in SENSOR_FRAMES)
        #: the last whole sample of each split input, aged by its own tick
        self.sample_monitors = {name: InputMonitor(name, imu if name == "IMU" else ins)
                                for name, _ in SAMPLES}
        self._smons = tuple(self.sample_monitors[name] for name, _ in SAMPLES)
        self._elevon_a = {"MODE": 0, "D_R": 0, "D_L": 0}
        self._elevon_b = {"SAT": 0, "D_T": 0, "D_B": 0}
        self._tx = (("ELEVON_A", self._elevon_a), ("ELEVON_B", self._elevon_b))
        self._start([
            RateGroup("guidance", self._guidance, GUIDANCE_DIV, 0, budget_us=2000),
            RateGroup("slow", self._slow, SLOW_DIV, 0, budget_us=2000),
            RateGroup("fast", self._fast, FAST_DIV, 0, budget_us=1000),
            RateGroup("telemetry", self._telemetry, self.telemetry_divisor(), 0, budget_us=3000),
            RateGroup("heartbeat", self._heartbeat, BASE_HZ, 0, budget_us=5000),
        ])

    # -- parameters, applied between ticks ------------------------------------------------

    def _apply(self, changed: set[str], v: dict[str, float]) -> None:
        """Between ticks: apply exactly the changed parameters through the laws' configure
        methods; states, latches and counters are kept."""
        c = self.ctrl
        if changed & FAST_PARAMS:
            c.fast_loop.configure((v["CTRL_KP"], v["CTRL_KQ"], v["CTRL_KR"]), v["CTRL_LIM"])
        if changed & SLOW_PARAMS:
            c.slow_loop.configure(v["CTRL_ZETA"], int(v["CTRL_ORDER"]),
                                  CONSTANT if v["CTRL_WN_MODE"] else SCHEDULED, v["CTRL_WN_CONST"],
                                  v["CTRL_WN_MAX"], v["CTRL_WN_QLO"], v["CTRL_WN_QHI"])
        if changed & GUID_PARAMS:
            c.guide.configure(v["GUID_H_CMD"], v["GUID_WH"], v["GUID_ZH"], v["GUID_ALPHA_LIM"])
        if changed & MAN_PARAMS:
            self.seq.configure(int(v["MAN_KIND"]), round(v["MAN_T0"] * BASE_HZ),
                               round(v["MAN_DT"] * BASE_HZ), v["MAN_ROLL_RATE"], BASE_HZ)
        if "HLTH_IMU_TMO" in changed:
            for name in _IMU_FRAMES:
                self.monitors[name].deadline_ticks = deadline_ticks(v["HLTH_IMU_TMO"])
            self.sample_monitors["IMU"].deadline_ticks = deadline_ticks(v["HLTH_IMU_TMO"])
        if "HLTH_INS_TMO" in changed:
            for name, m in list(self.monitors.items()) + list(self.sample_monitors.items()):
                if name not in _IMU_FRAMES:
                    m.deadline_ticks = deadline_ticks(v["HLTH_INS_TMO"])

    # -- inputs -----------------------------------------------------------------------------

    def on_input(self, name: str, signals: dict[str, int]) -> None:
        """A decoded sensor frame: its words into the staging words (split samples) or the
        laws' word (AIR), its status and sample tick kept for the next intake; a frame older
        than its input's newest sample is dropped (counted by the monitor)."""
        mon = self.monitors.get(name)
        if mon is not None and not mon.accept(sample_tick(self.tick + 1, signals["SAMPLE_TICK"]), self.tick + 1):
            return
        st = self.staged
        if name == "IMU":
            st[_P] = signals["P"]
            st[_Q] = signals["Q"]
        elif name == "IMU_R":
            st[_R] = signals["R"]
        elif name == "INS_U":
            st[_U] = signals["U"]
        elif name == "INS_V":
            st[_V] = signals["V"]
        elif name == "INS_W":
            st[_W] = signals["W"]
        elif name == "INS_VH":
            st[_VH] = signals["VH"]
        elif name == "INS_ATT":
            st[_C31] = signals["C31"]
            st[_C32] = signals["C32"]
        elif name == "INS_C33":
            st[_C33] = signals["C33"]
            st[_PSI] = signals["PSI"]
        elif name == "INS_H":
            st[_H] = signals["H"]
        elif name == "INS_HDOT":
            st[_HDOT] = signals["HDOT"]
        elif name == "AIR":
            self.qbar = signals["QBAR"]
        else:
            return
        i = _SLOT[name]
        self.valid[i] = signals.get("STATUS", 0) & 1
        self.sample[i] = signals["SAMPLE_TICK"]
        self.pending[i] = 1

    # -- tasks ------------------------------------------------------------------------------

    def _locate(self, tick: int) -> None:
        """Once per tick (first group to run): the frames that arrived since the last tick
        are aged by their sample ticks, the split samples whose frames all carry one tick are
        taken whole, then the flow angles and the table location."""
        if self._located == tick:
            return
        self._located = tick
        m, pend, smp = self._mons, self.pending, self.sample
        for i in _ALL_SLOTS:
            if pend[i]:   # the sample's full tick from its low 16 bits (fsw.health.sample_tick)
                m[i].arrived(sample_tick(tick, smp[i]))
        st = self.staged
        if self._whole(S_IMU, tick):
            self.p = st[_P]
            self.q = st[_Q]
            self.r = st[_R]
        if self._whole(S_VEL, tick):
            self.u = st[_U]
            self.v = st[_V]
            self.w = st[_W]
            self.vh = st[_VH]
        if self._whole(S_ATT, tick):
            self.c31 = st[_C31]
            self.c32 = st[_C32]
            self.c33 = st[_C33]
            self.psi = st[_PSI]
        if self._whole(S_VERT, tick):
            self.h = st[_H]
            self.hdot = st[_HDOT]
        for i in _ALL_SLOTS:
            pend[i] = 0
        self._health(tick)
        mode = self.ctrl.mode_step(self.h, self.imu_ok == 1, self.ins_ok == 1 and self.air_ok == 1)
        if mode != self.mode:
            self._announce(mode, tick)
        self.ctrl.locate(self.u, self.v, self.w)

    def _health(self, tick: int) -> None:
        """Freshness of the IMU, INS and air data at ``tick`` (frames and whole samples)."""
        m, val, sm = self._mons, self.valid, self._smons
        imu = 1 if sm[S_IMU].update(tick) else 0
        for i in _IMU_SLOTS:
            if not (m[i].update(tick) and val[i]):
                imu = 0
        self.imu_ok = imu
        ins = 1
        for s in _INS_SAMPLES:
            if not sm[s].update(tick):
                ins = 0
        for i in _INS_SLOTS:
            if not (m[i].update(tick) and val[i]):
                ins = 0
        self.ins_ok = ins
        self.air_ok = 1 if (m[_AIR_SLOT].update(tick) and val[_AIR_SLOT]) else 0

    def _whole(self, s: int, tick: int) -> bool:
        """True when a frame of split sample ``s`` arrived since the last intake and all its
        frames carry one SAMPLE_TICK (its monitor then told the sample's tick); a new frame
        whose sample tick differs from its partners' is a mismatch, counted, not taken."""
        slots = _SAMPLE_SLOTS[s]
        pend, smp = self.pending, self.sample
        first = smp[slots[0]]
        new = 0
        same = 1
        for i in slots:
            if pend[i]:
                new = 1
            if smp[i] != first:
                same = 0
        if not new:
            return False
        if not same:
            self.mismatches[s] += 1
            return False
        self._smons[s].arrived(sample_tick(tick, first))
        return True

    def _guidance(self, tick: int) -> None:
        self._locate(tick)
        self._command(tick)
        sl = self.ctrl.slow_loop
        self.recorder.record(sl.x_cmd, sl.wn)

    def _command(self, tick: int) -> None:
        """The manoeuvre sequence and, in GUIDE with the INS and air data fresh, the guidance:
        the outer loop's commands x_cmd."""
        if self.guide_tick < 0 and self.mode == GUIDE:
            self.guide_tick = tick
        self.seq.step(tick, self.guide_tick, self.ctrl)
        if self.mode == GUIDE and self.ins_ok and self.air_ok:
            self.ctrl.guidance(self.h, self.hdot, self.vh, self.c32, self.c33, self.qbar)
            self.commanded = 1

    def _slow(self, tick: int) -> None:
        self._locate(tick)
        if self.ins_ok and self.air_ok:
            if not self.commanded:   # GUIDE began after the last guidance tick: the commands
                self._command(tick)  # from this whole sample, not the zeros of before
            self.ctrl.slow(self.u, self.v, self.w, self.c31, self.c32, self.c33, self.qbar)

    def _fast(self, tick: int) -> None:
        self.tick = tick
        self._locate(tick)
        self.ctrl.fast_at_mode(self.p, self.q, self.r, self.qbar)

    def _announce(self, mode: int, tick: int) -> None:
        self.mode = mode
        self.mode_changes += 1
        stale = mode == INNER and self.ctrl.modes.phase == GUIDE
        text = _INS_STALE_TEXT if stale else _MODE_TEXT[mode]
        self.log.record(tick, MAV_SEVERITY_WARNING if (mode == FAILSAFE or stale) else MAV_SEVERITY_NOTICE,
                        text)

    def _send_telemetry(self, tlm, ms: int, tick: int) -> None:
        c = self.ctrl
        fl = c.flow
        a, rq = ANGLE_Q.lsb, 2.0**-RATE_IN_FRAC
        # pitch theta = asin(-c31) from the DCM row; yaw the INS heading, into [-pi, pi)
        theta = math.asin(max(-1.0, min(1.0, -self.c31 * 2.0**-DCM_IN_FRAC)))
        psi = self.psi
        yaw = (psi - 2 * _HEADING_HALF if psi >= _HEADING_HALF else psi) * _HEADING_LSB
        tlm.attitude(ms, fl.phi * a, theta, yaw, self.p * rq, self.q * rq, self.r * rq)
        d = c.fast_loop.d
        lim = c.fast_loop.limit          # CTRL_LIM in DEFL_Q: +-500 us is the full limit
        tlm.servo_output_raw(ms * 1000, [1500 + round(500 * x / lim) for x in d])
        for name, value in (("alpha", fl.alpha * a), ("beta", fl.beta * a), ("phi", fl.phi * a),
                            ("alpha_c", c.slow_loop.x_cmd[1] * a), ("beta_c", c.slow_loop.x_cmd[2] * a),
                            ("phi_c", c.slow_loop.x_cmd[0] * a),
                            ("qbar", self.qbar * 2.0**-QBAR_IN_FRAC), ("wn", c.slow_loop.wn * RATE_Q.lsb),
                            ("det", c.fast_loop.inv.det * _DET_LSB), ("mode", float(self.mode)),
                            ("d_r", d[0] * DEFL_Q.lsb), ("d_l", d[1] * DEFL_Q.lsb),
                            ("d_t", d[2] * DEFL_Q.lsb), ("d_b", d[3] * DEFL_Q.lsb)):
            tlm.named_value_float(ms, name, value)

    # -- outputs ----------------------------------------------------------------------------

    def tx_frames(self, tick: int):
        """ELEVON_A/B with the fast loop's deflections (2^-16 rad), at the fast loop's ticks
        only (200 Hz: the plant holds the newest command, nothing changes between). The pairs
        and dicts are the app's own, made at init and updated in place: encode (or copy) them
        before the next tick."""
        if tick != self.tick:          # the fast task did not run at this tick
            return _NO_FRAMES
        fl = self.ctrl.fast_loop
        d = fl.d
        s = _ELEVON_SHIFT
        h = 1 << (s - 1)
        a = self._elevon_a
        a["MODE"] = self.mode
        a["D_R"] = (d[0] + h) >> s
        a["D_L"] = (d[1] + h) >> s
        b = self._elevon_b
        b["SAT"] = 1 if fl.saturated else 0
        b["D_T"] = (d[2] + h) >> s
        b["D_B"] = (d[3] + h) >> s
        return self._tx

    def health_bits(self) -> int:
        return ((0 if self.imu_ok else HEALTH_IMU) | (0 if self.ins_ok else HEALTH_INS)
                | (0 if self.air_ok else HEALTH_AIR))

    def stats(self) -> dict:
        c = self.ctrl
        return {"mode": MODES[self.mode], "mode_changes": self.mode_changes,
                **self.log.stats(),
                "inputs": self.input_stats(),
                "samples": {**{name: {"stale_ticks": m.stale_ticks, "stale_episodes": m.stale_episodes,
                                      "mismatches": self.mismatches[i]}
                               for i, (name, m) in enumerate(self.sample_monitors.items())},
                            # air data is one frame: its sample is that frame (no halves to mismatch)
                            "AIR": {"stale_ticks": self.monitors["AIR"].stale_ticks,
                                    "stale_episodes": self.monitors["AIR"].stale_episodes,
                                    "mismatches": 0}},
                "saturations": {"elevon_sat_ticks": c.fast_loop.sat_count},
                "inv_refusals": {"n": c.fast_loop.inv_refusals, "b": c.slow_loop.inv_refusals},
                "table_clamp_count": c.tables.clamp_count,
                "inv_det_min": None if c.fast_loop.det_min == DET_NONE else c.fast_loop.det_min * _DET_LSB,
                "inv_det_max": None if c.fast_loop.det_max == DET_MAX_NONE else c.fast_loop.det_max * _DET_LSB,
                "command_log": self.recorder.export(BASE_HZ),
                "timing": self.executive.stats(),
                "params": self.params.values()}
