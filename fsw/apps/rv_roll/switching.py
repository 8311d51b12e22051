"""Bang-bang-off roll switching function with hysteresis and switching dead time (seed 000).

The three-level switching function of Figure 15b drives the three-way thruster valve of
Figure 13 from the measured roll rate ``p_m``:

* valve off (u = 0): when ``p_m`` rises to ``pd`` the CW pair comes on (u = -1, negative roll
  torque); when ``p_m`` falls to ``pa`` the CCW pair comes on (u = +1);
* u = -1 stays on until ``p_m`` falls back to ``pc``; u = +1 stays on until ``p_m`` rises
  back to ``pb``. So pa < pb < pc < pd, and the band without thrust is (pb, pc) on the way in.

The switching dead time ``T_sd`` (eq 29-34) is a delay line of ``n = round(T_sd / T)`` ticks
on the switch output: what the switch decides at tick k reaches the valve at tick k + n.

Scaling: ``p_m`` arrives in :data:`RATE_Q` (int16, 2**-7 rad/s per LSB, the DBC's scale of
``RATE_SENSOR.ROLL_RATE``); thresholds are converted to the same format once, at init,
rounding to nearest. Comparisons only: no arithmetic can overflow. Output u in {-1, 0, +1}.
"""

from __future__ import annotations

from dataclasses import dataclass

from fsw.fixedpoint import QFormat

#: Scale of every roll-rate signal in flight code: rad/s, 16-bit word, 7 fractional bits.
RATE_Q = QFormat(16, 7)
#: longest switching dead time (base ticks): the delay line is allocated this long at init
MAX_DEAD_TICKS = 1000


@dataclass(frozen=True)
class RollSwitchingConfig:
    """Switch thresholds (rad/s) and switching dead time (base ticks)."""

    pa: float = 8.0
    pb: float = 13.0
    pc: float = 20.0
    pd: float = 25.0
    dead_ticks: int = 0

    def __post_init__(self) -> None:
        for name in ("pa", "pb", "pc", "pd"):
            if not RATE_Q.representable(getattr(self, name)):
                raise ValueError(f"{name} = {getattr(self, name)} rad/s is outside the rate range "
                                 f"[{RATE_Q.min_value}, {RATE_Q.max_value}]")
        q = self.quantized()
        if not (q[0] < q[1] < q[2] < q[3]):
            raise ValueError(f"switch thresholds need pa < pb < pc < pd as flown (in {RATE_Q.lsb:g} rad/s "
                             f"steps of the rate sensor), got {self.pa}, {self.pb}, {self.pc}, {self.pd} "
                             f"rad/s = {q[0]}, {q[1]}, {q[2]}, {q[3]} LSB")
        if not 0 <= self.dead_ticks <= MAX_DEAD_TICKS:
            raise ValueError(f"switching dead time of {self.dead_ticks} ticks is out of 0..{MAX_DEAD_TICKS}")

    def quantized(self) -> tuple[int, int, int, int]:
        """pa, pb, pc, pd in RATE_Q, rounded to nearest: the thresholds the law compares with."""
        return tuple(RATE_Q.from_float(getattr(self, n)) for n in ("pa", "pb", "pc", "pd"))


class RollSwitchingLaw:
    """State and step of the switching function. ``step(p_q7) -> u``, integer only."""

    __slots__ = ("pa", "pb", "pc", "pd", "state", "u", "_line", "_n", "_i")

    def __init__(self, config: RollSwitchingConfig) -> None:
        self._line = [0] * max(1, MAX_DEAD_TICKS)
        self._i = 0
        self._n = 0
        self.state = 0
        self.u = 0
        self.configure(config)

    def configure(self, config: RollSwitchingConfig) -> None:
        """New thresholds and dead time between steps (parameters in flight). The switch state
        is kept; a new dead time refills the delay line with the valve's present command, so
        the change itself toggles no valve."""
        self.pa, self.pb, self.pc, self.pd = config.quantized()
        if config.dead_ticks != self._n:
            line = self._line
            for k in range(len(line)):
                line[k] = self.u
            self._n = config.dead_ticks
            self._i = 0

    def reset(self) -> None:
        """Valve off and the dead-time line emptied (the safe state)."""
        line = self._line
        for k in range(len(line)):
            line[k] = 0
        self._i = 0
        self.state = 0
        self.u = 0

    def step(self, p_q7: int) -> int:
        """One base tick: measured roll rate (RATE_Q) in, valve command u out."""
        s = self.state
        if s == 0:
            if p_q7 >= self.pd:
                s = -1
            elif p_q7 <= self.pa:
                s = 1
        elif s < 0:
            if p_q7 <= self.pc:
                s = 0
        elif p_q7 >= self.pb:
            s = 0
        self.state = s
        if self._n:
            i = self._i
            out = self._line[i]
            self._line[i] = s
            i += 1
            if i == self._n:
                i = 0
            self._i = i
        else:
            out = s
        self.u = out
        return out
