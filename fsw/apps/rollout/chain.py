"""The whole roll-out control chain of seed 001 in fixed point, as the app runs it.

One object, two entry points (so a test can swap in the float reference of
``tests/fsw/rollout_float_reference.py``, which has the same constructor, methods and
attributes):

* :meth:`RolloutChain.step_guidance` (100 Hz): ground path, offset ``y`` -> ``psi_cmd``,
  ramped onto the 1 kHz loop (:class:`fsw.apps.rollout.heading_estimate.CommandRamp`);
* :meth:`RolloutChain.step_control` (1 kHz): heading (three axes), antiskid and torque split,
  torque -> pressure map, the two pressure loops.

The heading reference the three axes follow is the ground path's command, moving at most
``psi_slew_rad_s`` (1 deg/s; a whole number of PSI_FINE counts per tick, 45: 0.0176 rad/s, so
it stays an exact integer ramp), plus an engagement transition: when the axes engage
(touchdown, or the INS back after a loss) the reference starts at the measured heading
(bumpless) and the difference to the command decays as the free response of a critically
damped second-order model at ``psi_ref_wn_rad_s`` (2 rad/s;
:class:`fsw.apps.rollout.heading_reference.HeadingReferenceModel`), whose rate starts at zero and
never steps. Why: the model-inversion controllers are improper (one more zero than poles, kept
by the 200 Hz roll-off), so a reference moving at a rate r asks for about K r of command through
their derivative action (the rudder's K = -12.74 reaches its 25 deg limit at 2 deg/s), and a
step (a touchdown heading of 1.5 deg, found by the dispersion campaign) or the ground path
moving the reference at its own bandwidth (a 0.2 m offset, found by the review) saturated every
axis and grew into a 14-28 deg swing: the command keeps its slew. The touchdown heading used to
be slewed out at 1 deg/s too, while the vehicle drifted (3 deg: 6.3 m of nose-wheel excursion);
through the transition model it costs 4.5 m, 2 deg 3.0-3.1 m, 1.5 deg 2.0 m
(``tests/tools/rollout/test_touchdown_heading.py``). A flight with no heading error at
engagement (the chapter-5 cases) is unchanged bit for bit: the transition starts and stays at 0.

Until brake-on the transition model's target is not 0 but the spin-up track demand
(:class:`fsw.apps.rollout.track_demand.TrackDemand`, ``-sat(K_v dy/dt, 1 deg)`` on the INS
offset): while the main wheels slide, the heading is aimed past the centre line against the
drift, and from brake-on the target is 0 again, both through the same critically damped model
(no reference step). With no lateral velocity before brake-on (every chapter-5 case: the gust
comes at 3 s) the demand is 0 and the reference is the one above.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fsw.apps.rollout.antiskid import AntiskidBrakes
from fsw.apps.rollout.brake_pressure import PressureLoop, TorqueToPressure, spool_to_wire
from fsw.apps.rollout.ground_path import GroundPath
from fsw.apps.rollout.heading import PSI_FINE_LSB_RAD, HeadingControl
from fsw.apps.rollout.heading_reference import HeadingReferenceModel
from fsw.apps.rollout.track_demand import TrackDemand
from fsw.filters import RateLimiter
from fsw.apps.rollout.heading_estimate import CommandLag, CommandRamp


@dataclass(frozen=True)
class ChainConfig:
    """The chain's adjustable settings (SI units); the app fills it from its parameters. The
    designed controllers come from the generated coefficient tables instead (``tables``)."""

    slip_target: float = 0.1
    as_kp: float = 60.0             # N m per rad/s of wheel-speed error
    as_ki: float = 1500.0           # N m per rad of integrated wheel-speed error
    t_max_nm: float = 4000.0
    as_rise_nm_s: float = 10000.0   # fastest rise of the antiskid allowance (brake application)
    n_faces: int = 2
    pztp_bar: float = 15.0
    psi_limit_rad: float = math.radians(1.0)
    guidance_div: int = 10          # control ticks per guidance tick (Table 4.1: 1 kHz / 100 Hz)
    psi_cmd_tau_s: float = 0.05     # lag of the heading reference (fsw.apps.rollout.heading_estimate)
    psi_slew_rad_s: float = 0.0175  # fastest change of the heading reference (1 deg/s)
    psi_ref_wn_rad_s: float = 2.0   # natural frequency of the engagement transition model
    track_gain_rad_per_mps: float = 0.02  # [C] K_v of the spin-up track demand (0: none), flown 0.01-0.2
    track_limit_rad: float = 0.01745  # [C] its clamp: section 4.2's 1 deg bound on the heading demand
    track_tau_s: float = 0.05       # [C] lag smoothing the track demand's lateral velocity (5 INS samples)


_PI_FINE = round(math.pi / PSI_FINE_LSB_RAD)
_TRANSITION_RATE = _PI_FINE  # counts/s: a store bound of the transition model only (pi rad/s)


class RolloutChain:
    """Fixed-point chain; see the module docstring for the contract."""

    __slots__ = ("config", "guidance", "ramp", "lag", "slew", "transition", "track", "engaged", "heading", "antiskid", "map", "press_l", "press_r",
                 "psi_cmd", "dc", "t_left", "t_right", "p_dem_left", "p_dem_right",
                 "xv_left", "xv_right", "delta_s", "delta_r")

    def __init__(self, config: ChainConfig, tables) -> None:
        """``tables``: the app's generated coefficient module (``fsw.apps.rollout.coefficients``
        or one made for the run): PRESSURE, HEADING_STEERING/BRAKE/RUDDER, GROUND_PATH."""
        c = config
        self.config = c
        self.guidance = GroundPath(tables.GROUND_PATH, c.psi_limit_rad)
        self.ramp = CommandRamp(c.guidance_div)
        self.lag = CommandLag(c.psi_cmd_tau_s, 1e-3)
        self.slew = RateLimiter(c.psi_slew_rad_s / PSI_FINE_LSB_RAD, 1e-3, -_PI_FINE, _PI_FINE, frac=0)
        self.transition = HeadingReferenceModel(c.psi_ref_wn_rad_s, _TRANSITION_RATE, 1e-3, -_PI_FINE, _PI_FINE)
        self.track = TrackDemand(c.track_gain_rad_per_mps, c.track_limit_rad, c.track_tau_s, c.guidance_div * 1e-3)
        self.engaged = 0
        self.heading = HeadingControl(tables.HEADING_STEERING, tables.HEADING_BRAKE, tables.HEADING_RUDDER)
        self.antiskid = AntiskidBrakes(c.slip_target, c.as_kp, c.as_ki, c.t_max_nm,
                                       rise_nm_s=c.as_rise_nm_s)
        self.map = TorqueToPressure(c.n_faces, c.pztp_bar)
        self.press_l = PressureLoop(tables.PRESSURE, c.pztp_bar)
        self.press_r = PressureLoop(tables.PRESSURE, c.pztp_bar)
        self.psi_cmd = self.dc = self.t_left = self.t_right = 0
        self.p_dem_left = self.p_dem_right = 0
        self.xv_left = self.xv_right = self.delta_s = self.delta_r = 0

    def configure(self, config: ChainConfig) -> None:
        """New settings between ticks (parameters in flight): every coefficient derived from
        ``config`` is recomputed, every state, counter and latch is kept."""
        c = config
        self.config = c
        self.guidance.configure(c.psi_limit_rad)
        self.lag.configure(c.psi_cmd_tau_s, 1e-3)
        self.slew.configure(c.psi_slew_rad_s / PSI_FINE_LSB_RAD, 1e-3, -_PI_FINE, _PI_FINE)
        self.transition.configure(c.psi_ref_wn_rad_s, _TRANSITION_RATE, 1e-3, -_PI_FINE, _PI_FINE)
        self.track.configure(c.track_gain_rad_per_mps, c.track_limit_rad, c.track_tau_s, c.guidance_div * 1e-3)
        self.antiskid.configure(c.slip_target, c.as_kp, c.as_ki, c.t_max_nm, c.as_rise_nm_s)
        self.map.configure(c.n_faces, c.pztp_bar)
        self.press_l.configure(c.pztp_bar)
        self.press_r.configure(c.pztp_bar)

    def saturations(self) -> dict:
        """Counts of ticks at each limit (telemetry, not for step code)."""
        hd = self.heading
        return {"steering": hd.steer.sat_count, "rudder": hd.rudder.sat_count,
                "diff_brakes": hd.brake.sat_count, "psi_cmd": self.guidance.limit_count,
                "psi_track": self.track.limit_count,
                "spool_left": self.press_l.ctl.sat_count, "spool_right": self.press_r.ctl.sat_count}

    def reset_guidance(self) -> None:
        """INS lost: heading command back to the centre-line heading, filter at rest."""
        self.guidance.reset()
        self.ramp.reset()
        self.lag.reset()
        self.track.reset()
        self.psi_cmd = 0

    def step_guidance(self, y: int) -> None:
        """100 Hz: INS_NAV.Y counts in, ``psi_cmd`` (PSI_FINE counts) out."""
        self.psi_cmd = self.guidance.step(y)
        self.ramp.command(self.psi_cmd)
        self.track.step(y)

    def step_control(self, psi: int, w_left: int, w_right: int, w_ref: int, p_left: int,
                     p_right: int, armed: int, axes: int, wheels_ok: int, press_ok: int) -> None:
        """1 kHz: heading estimate (PSI_FINE counts, :mod:`fsw.apps.rollout.heading_estimate`), raw
        WHEEL_SPEED.W_LEFT/RIGHT, the free-rolling reference ``w_ref`` (wheel counts,
        :mod:`fsw.apps.rollout.wheel_reference`), raw BRAKE_PRESS.P_* in; wire commands out. Until
        ``armed`` (brake-on) both spools stay at return: a held zero-torque pressure put the
        pistons on the disks at touchdown and the chamber overshot (86 bar for 40 ms) while the
        wheels were still spinning up."""
        hd = self.heading
        ref = self.lag.step(self.ramp.step())
        if axes and not self.engaged:
            # bumpless: the reference starts at the measured heading, the difference from the
            # command decaying through the transition model
            self.slew.reset(ref)
            self.transition.reset(psi - ref)
        self.engaged = 1 if axes else 0
        r = self.slew.step(ref) + self.transition.step(0 if armed else self.track.value)
        if r > _PI_FINE:
            r = _PI_FINE
        elif r < -_PI_FINE:
            r = -_PI_FINE
        hd.step(r, psi, axes)
        self.delta_s = hd.delta_s
        self.delta_r = hd.delta_r
        self.dc = hd.dc
        ask = self.antiskid
        if wheels_ok:
            ask.step(w_left, w_right, w_ref, hd.dc, armed)
        else:
            ask.reset()
        self.t_left = ask.t_left
        self.t_right = ask.t_right
        self.p_dem_left = self.map.step(ask.t_left)
        self.p_dem_right = self.map.step(ask.t_right)
        if armed and wheels_ok and press_ok:
            self.xv_left = spool_to_wire(self.press_l.step(self.p_dem_left, p_left))
            self.xv_right = spool_to_wire(self.press_r.step(self.p_dem_right, p_right))
        else:
            self.xv_left = spool_to_wire(self.press_l.release())
            self.xv_right = spool_to_wire(self.press_r.release())
