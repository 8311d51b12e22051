"""Mode logic of the seed 003 app (section 7 phases, plus the IMU failsafe).

* COAST: above the inner-loop altitude (section 7: 250 kft) the elevons stay at zero;
* INNER: from the first INS altitude at or below 250 kft (latched), the rate loop holds the
  body rates at zero (w_c = 0);
* GUIDE: from the first altitude at or below the outer-loop altitude (section 7: 125 kft,
  latched), guidance, slow and fast loops;
* GUIDE with the INS (or air data) stale: INNER, the rate loop holds the body rates at zero
  (outer loop and guidance off) until a fresh sample returns. Blind to phi, alpha and beta,
  the slow loop's last rate commands would keep rotating the vehicle (a 90 deg roll's
  185 deg/s for as long as the INS is silent); rates held at zero stop it within the rate
  loop's 1/k (33 ms) and keep the attitude it had, the safe state of an airframe that is
  about neutrally stable in pitch and yaw. Back in GUIDE the desired-dynamics state starts
  from zero (the rates were held at zero) and the held commands resume;
* FAILSAFE: while the IMU (body rates) is stale, the elevons go to the trim of the tables at
  the last flow condition (u = u0); the latched phase resumes when fresh rates return.

Altitudes in the INS word (0.5 ft). Integer-only step; the phase latches never unlatch
(a climb back above 125 kft keeps guidance on, as the float reference's entry does).
"""

from __future__ import annotations

from fsw.apps.mrv.scales import H_IN_FRAC

MODES = ("COAST", "INNER", "GUIDE", "FAILSAFE")
COAST, INNER, GUIDE, FAILSAFE = 0, 1, 2, 3


class ModeLogic:
    """``step(h, imu_fresh, ins_fresh)`` -> mode; ``phase`` is the latched COAST/INNER/GUIDE."""

    __slots__ = ("_h_inner", "_h_outer", "phase", "mode", "transitions")

    def __init__(self, inner_on_ft: float = 250_000.0, outer_on_ft: float = 125_000.0) -> None:
        self._h_inner = round(inner_on_ft * 2**H_IN_FRAC)
        self._h_outer = round(outer_on_ft * 2**H_IN_FRAC)
        self.phase = COAST
        self.mode = COAST
        self.transitions = 0

    def step(self, h: int, imu_fresh: bool, ins_fresh: bool) -> int:
        """Advance the latches on a fresh altitude and return the mode; ``ins_fresh``: the
        INS and air-data inputs of the outer loop are fresh."""
        if ins_fresh:
            if self.phase == COAST and h <= self._h_inner:
                self.phase = INNER
            if self.phase == INNER and h <= self._h_outer:
                self.phase = GUIDE
        mode = self.phase if imu_fresh else FAILSAFE
        if mode == GUIDE and not ins_fresh:
            mode = INNER
        if mode != self.mode:
            self.transitions += 1
            self.mode = mode
        return mode
