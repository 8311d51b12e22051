"""In-process closed loop of seed 002: a fixed-point (or float reference) autopilot on the plant.

Each 1 ms tick, as on the bench: the plant's sensors (body accelerations in G, rates, roll
angle as BAM32) are quantized to the law's input formats (:mod:`fsw.apps.spin.laws`), the
sine and cosine of the BAM32 angle are formed in Q2.30 (here by ``round(sin * 2**30)``: a
stand-in for the flight trig kernel), the law steps, and its body fin commands are held over
the plant's step. The inertial command is given in the roll-stabilized frame (at zero pitch
and heading it is the inertial frame), as ``A_yc + i A_zc`` in G. A *shadow* law may be fed the
same integer inputs every tick (2B beside 2R): the largest difference of their fin commands
is recorded in LSB.

For proofs and figure checks, not for the bench (that is the two-process run).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fsw.apps.spin.laws import (ACC_Q, FIN_Q, LAWS, RATE_Q, TRIG_Q, Gain, ThreeLoopTable,
                                TwoLoopTable)
from plant_sim.spin.model import BAM32, SpinPlant, bam32
from plant_sim.spin.params import DT_S, RK4_SUBSTEPS, SpinSettings
from tools.spin.design import integer_table
from tools.spin.gains import Gains
from tools.spin.reference import REFERENCES

_ACC = float(1 << ACC_Q.frac_bits)
_RATE = float(1 << RATE_Q.frac_bits)
_TRIG = float(1 << TRIG_Q.frac_bits)
_FIN_LSB = FIN_Q.lsb


def tables(g: Gains, dt_s: float = DT_S) -> tuple[TwoLoopTable, ThreeLoopTable]:
    """Integer tables of the laws for gain set ``g`` (the generator's quantization)."""
    t = {k: Gain(v, f) for k, (v, f, _) in integer_table(g, dt_s).items()}
    return (TwoLoopTable(t["2L_K_SS"], t["2L_K_A"], t["2L_K_Q"]),
            ThreeLoopTable(t["3L_K_SS"], t["3L_K_IA_T"], t["3L_K_THETA_T"], t["3L_K_Q"]))


def fixed_law(topology: str, g: Gains, fin_limit_rad: float, dt_s: float = DT_S, cls=None):
    """The fixed-point law of ``topology`` (or the class ``cls``, e.g. a mutant) for gains ``g``."""
    two, three = tables(g, dt_s)
    cls = cls or LAWS[topology]
    return cls(two if topology[0] == "2" else three, FIN_Q.from_float(fin_limit_rad))


def trig_q30(phi_bam32: int) -> tuple[int, int]:
    """``(sin, cos)`` of a BAM32 angle in Q2.30 (test stand-in for the flight trig kernel)."""
    x = phi_bam32 * (2.0 * math.pi / BAM32)
    return round(math.sin(x) * _TRIG), round(math.cos(x) * _TRIG)


def _q(x: float, scale: float, fmt) -> int:
    i = round(x * scale)
    return fmt.max_int if i > fmt.max_int else (fmt.min_int if i < fmt.min_int else i)


@dataclass
class SimResult:
    """Time histories at the ticks (before each step)."""

    t: np.ndarray  # s
    a_stab: np.ndarray  # complex, A_y + i A_z in the roll-stabilized frame, G (truth)
    fin_cmd: np.ndarray  # complex, body fin commands dP + i dY, rad
    fin_pos: np.ndarray  # complex, body fin positions, rad
    command: complex  # A_yc + i A_zc, G
    shadow_max_lsb: int | None = None

    @property
    def ratio(self) -> np.ndarray:
        """``A~ / A~_c``: in-plane (real) and out-of-plane (imaginary) response."""
        return self.a_stab / self.command

    def steady(self, window_s: float) -> complex:
        """Mean of :attr:`ratio` over the last ``window_s`` seconds."""
        n = max(1, int(round(window_s / (self.t[1] - self.t[0]))))
        return complex(self.ratio[-n:].mean())


def run(settings: SpinSettings, topology: str, g: Gains, command_g: complex = 0.5j, duration_s: float = 1.0,
        kind: str = "fixed", law=None, shadow=None, dt_s: float = DT_S, substeps: int = RK4_SUBSTEPS,
        stop_above_g: float | None = None, stop_above_fin_rad: float | None = None) -> SimResult:
    """Fly ``topology`` with gains ``g`` (``kind`` "fixed" or "float", or a given ``law``).

    The run ends early once ``|A~|`` exceeds ``stop_above_g`` or the fin command magnitude
    exceeds ``stop_above_fin_rad`` (divergence measurements stay in the linear range).
    """
    lim = settings.actuator.limit_rad
    if law is None:
        law = fixed_law(topology, g, lim, dt_s) if kind == "fixed" else REFERENCES[topology](g, lim, dt_s)
        is_fixed = kind == "fixed"
    else:
        is_fixed = not isinstance(law, tuple(REFERENCES.values()))
    plant = SpinPlant(settings, dt_s, substeps)
    n = int(round(duration_s / dt_s))
    t = np.arange(n) * dt_s
    a = np.zeros(n, complex)
    cmd = np.zeros(n, complex)
    pos = np.zeros(n, complex)
    ayc, azc = command_g.real, command_g.imag
    iayc, iazc = _q(ayc, _ACC, ACC_Q), _q(azc, _ACC, ACC_Q)
    worst = 0
    for k in range(n):
        ay, az = plant.accel_body_g()
        phi = plant.phi_rad
        a[k] = complex(math.cos(phi) * ay - math.sin(phi) * az, math.sin(phi) * ay + math.cos(phi) * az)
        s = plant.state
        pos[k] = complex(s[5], s[6])
        if is_fixed or shadow is not None:
            sn, cs = trig_q30(bam32(phi))
            args = (_q(ay, _ACC, ACC_Q), _q(az, _ACC, ACC_Q), _q(s[3], _RATE, RATE_Q), _q(s[4], _RATE, RATE_Q),
                    iayc, iazc, sn, cs)
        if is_fixed:
            law.step(*args)
            dp, dy = law.dp * _FIN_LSB, law.dy * _FIN_LSB
        else:
            law.step(ay, az, s[3], s[4], ayc, azc, math.sin(phi), math.cos(phi))
            dp, dy = law.dp, law.dy
        if shadow is not None:
            shadow.step(*args)
            worst = max(worst, abs(shadow.dp - law.dp), abs(shadow.dy - law.dy))
        cmd[k] = complex(dp, dy)
        plant.step(dp, dy)
        if (stop_above_g is not None and abs(a[k]) > stop_above_g) or \
                (stop_above_fin_rad is not None and abs(cmd[k]) > stop_above_fin_rad):
            n = k + 1
            t, a, cmd, pos = t[:n], a[:n], cmd[:n], pos[:n]
            break
    return SimResult(t, a, cmd, pos, command_g, worst if shadow is not None else None)


def growth_rate(t: np.ndarray, x: np.ndarray) -> float:
    """Least-squares slope of ``ln|x|`` against ``t`` (1/s)."""
    return float(np.polyfit(t, np.log(np.abs(x)), 1)[0])


def step_metrics(r: SimResult) -> dict:
    """Overshoot (fraction), 90 % rise time (s) and fin command peak (deg) of the in-plane response."""
    y = r.ratio.real
    above = np.nonzero(y >= 0.9)[0]
    return dict(overshoot=float(y.max() - 1.0), t90_s=float(r.t[above[0]]) if above.size else math.inf,
                fin_peak_deg=float(np.degrees(np.abs(r.fin_pos).max())),
                fin_cmd_peak_deg=float(np.degrees(np.abs(r.fin_cmd).max())))
