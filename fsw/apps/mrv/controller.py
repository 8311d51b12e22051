"""The seed 003 dynamic-inversion chain in one object: tables, CORDIC angles, fast loop,
slow loop, guidance and the mode logic, with one method per rate group. The app
(:mod:`fsw.apps.mrv.app`) feeds it the decoded sensor words; the in-process closed-loop
tests feed it the plant's quantised sensor outputs.

Rate groups (notes section 3 [C]): :meth:`locate` once per tick first (flow angles, table
location), :meth:`fast` 200 Hz (mode, rate loop and allocation, or trim / zero by mode; the
app steps the mode once per tick before its groups, :meth:`mode_step`, then
:meth:`fast_at_mode`), :meth:`slow` 100 Hz (exact-kinematics
inversion with the desired dynamics), :meth:`guidance` 20 Hz (altitude hold). Inputs are the
sensor words of ``interfaces/can/mrv.dbc`` (LSBs in :mod:`fsw.apps.mrv.scales`); outputs the
four elevon deflections ``fast.d`` (DEFL_Q, 2^-29 rad).

Commands: ``phi_cmd`` and ``beta_cmd`` (ANGLE_Q), ``beta_from_cmd`` (False: beta_c from the
guidance, the slow roll), set by the caller (the app's manoeuvre sequencer or a test).
"""

from __future__ import annotations

from fsw.apps.mrv.aero_tables import AeroTables
from fsw.apps.mrv.fast_loop import FastLoop
from fsw.apps.mrv.flow import FlowAngles
from fsw.apps.mrv.guidance import Guidance
from fsw.apps.mrv.modes import COAST, FAILSAFE, GUIDE, INNER, ModeLogic
from fsw.apps.mrv.slow_loop import SCHEDULED, SlowLoop


class MrvController:
    """The DI chain; state in the member laws, made once."""

    __slots__ = ("tables", "flow", "fast_loop", "slow_loop", "guide", "modes", "phi_cmd",
                 "beta_cmd", "beta_from_cmd")

    def __init__(self, k_rad_s=(30.0, 30.0, 30.0), outer_order: int = 2,
                 wn_mode: int = SCHEDULED, wn_const_rad_s: float = 3.0,
                 h_cmd_ft: float = 80_000.0, elevon_limit_deg: float = 20.0,
                 inner_on_ft: float = 250_000.0, outer_on_ft: float = 125_000.0,
                 slow_dt_s: float = 0.01, tables_module=None) -> None:
        self.tables = AeroTables() if tables_module is None else AeroTables(tables_module)
        self.flow = FlowAngles()
        self.fast_loop = FastLoop(self.tables, k_rad_s, elevon_limit_deg)
        self.slow_loop = SlowLoop(self.tables, self.flow, self.fast_loop, slow_dt_s,
                                  order=outer_order, wn_mode=wn_mode,
                                  wn_const_rad_s=wn_const_rad_s)
        self.guide = Guidance(self.tables, self.slow_loop, h_cmd_ft)
        self.modes = ModeLogic(inner_on_ft, outer_on_ft)
        self.phi_cmd = 0
        self.beta_cmd = 0
        self.beta_from_cmd = True

    def locate(self, u: int, v: int, w: int) -> None:
        """Flow angles (aT, phia) of the body velocity and the tables' location: once per
        tick, before the groups that read the tables."""
        self.flow.locate_flow(u, v, w)
        self.tables.locate(self.flow.alpha_t_bam, self.flow.phi_a_bam)

    def fast(self, p: int, q: int, r: int, qbar: int, h: int, imu_fresh: bool,
             ins_fresh: bool) -> int:
        """Mode (:meth:`mode_step`) and elevons (:meth:`fast_at_mode`); returns the mode."""
        self.mode_step(h, imu_fresh, ins_fresh)
        return self.fast_at_mode(p, q, r, qbar)

    def mode_step(self, h: int, imu_fresh: bool, ins_fresh: bool) -> int:
        """The mode at this tick (:class:`~fsw.apps.mrv.modes.ModeLogic`; ``ins_fresh``: INS
        and air data); entering GUIDE from INNER (the first time, or a fresh INS after a
        stale one) starts the desired dynamics from zero. Returns the mode."""
        before = self.modes.mode
        mode = self.modes.step(h, imu_fresh, ins_fresh)
        if mode == GUIDE and before == INNER:
            self.slow_loop.reset()
        return mode

    def fast_at_mode(self, p: int, q: int, r: int, qbar: int) -> int:
        """Elevons (``fast_loop.d``) at the located flow in the current mode: zero (COAST),
        trim (FAILSAFE), rates to zero (INNER) or to the slow loop's commands (GUIDE)."""
        mode = self.modes.mode
        fl = self.fast_loop
        if mode == COAST:
            fl.zero()
        elif mode == FAILSAFE:
            fl.trim_step()
        else:
            if mode == INNER:
                wc = fl.w_cmd
                wc[0] = 0
                wc[1] = 0
                wc[2] = 0
            fl.step(p, q, r, qbar)
        return mode

    def slow(self, u: int, v: int, w: int, c31: int, c32: int, c33: int, qbar: int) -> None:
        """Slow loop in GUIDE (rate commands into the fast loop); nothing otherwise."""
        if self.modes.mode != GUIDE:
            return
        self.slow_loop.step(u, v, w, c31, c32, c33, qbar)

    def guidance(self, h: int, hdot: int, vh: int, c32: int, c33: int, qbar: int) -> None:
        """Guidance in GUIDE: x_cmd = (phi_cmd, alpha_c, beta_c); nothing otherwise."""
        if self.modes.mode != GUIDE:
            return
        self.slow_loop.x_cmd[0] = self.phi_cmd
        self.guide.step(h, hdot, vh, c32, c33, qbar, self.beta_cmd, self.beta_from_cmd)
