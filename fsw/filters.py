"""Fixed-point filter kernels: section cascade, integrator, rate limiter, saturation.

Each kernel is an init (floats allowed: it derives every integer and preallocates the state)
and a ``step`` that is integer-only and allocation-free (proved in ``tests/fsw`` with
:mod:`tests.stepcheck`). Signals are Python ints; their formats are named at init.
"""

from __future__ import annotations

from fsw.coefficients import Cascade
from fsw.fixedpoint import QFormat


class _Section:
    """Coefficients and state of one direct-form-I section (made at init, written by step)."""

    __slots__ = ("b0", "b1", "b2", "sh", "a1", "a2", "fa", "ha", "k1", "k2", "g", "hg",
                 "wmin", "wmax", "x1", "x2", "w1", "w2", "e1", "e2", "y")

    def __init__(self, t) -> None:
        self.b0, self.b1, self.b2 = t.b
        self.sh = t.sh
        self.a1, self.a2 = t.a
        self.fa = t.fa
        self.ha = (1 << t.fa) >> 1
        self.k1, self.k2 = t.k
        self.g = t.guard
        self.hg = (1 << t.guard) >> 1
        # wide-state limits chosen so that round(w * 2**-g) stays within [-out_max-1, out_max]
        self.wmax = (t.out_max << t.guard) + ((1 << t.guard) - 1) // 2
        self.wmin = ((-t.out_max - 1) << t.guard) - self.hg
        self.x1 = self.x2 = self.w1 = self.w2 = self.e1 = self.e2 = self.y = 0


class SosCascade:
    """Cascade of direct-form-I sections with double-width feedback state and error feedback.

    Section ``i`` computes, with Python ints (an exact accumulator of any width)::

        acc = ((b0 u[n] + b1 u[n-1] + b2 u[n-2]) << sh) - a1 w[n-1] - a2 w[n-2]
              + k1 e[n-1] + k2 e[n-2]
        w[n] = sat((acc + 2**(fa-1)) >> fa)          # feedback state, out_frac + guard bits
        e[n] = acc - (w[n] << fa)                    # requantization error, |e| <= 2**(fa-1)
        y[n] = (w[n] + 2**(guard-1)) >> guard        # section output, out_frac bits

    and ``y`` is the next section's ``u``. The first sections may be *marginal* (poles at
    z = 1 and/or z = -1): integer coefficients, ``fa = guard = 0``, so they are exact
    integer recursions (``w = u + w[n-1]``, ``w = u + w[n-2]``...) in which no rounding error
    can accumulate; their state saturates at the declared level (anti-windup).

    Scaling and overflow behaviour: the input is an integer at ``table.in_frac`` fractional
    bits with ``|x| <= table.in_max``. Each section's output is a 32-bit word whose exponent
    was chosen at design from the worst-case (L1) gain of the cascade up to it, so for inputs
    in the declared range no store saturates, including for the worst-case sign sequence.
    The accumulator is exact (a C port needs ``acc_bits`` bits, see :meth:`acc_bits`). The
    feedback state ``w`` carries ``guard`` extra bits (64-bit for guard = 32), so its rounding
    error seen at the output is ``0.5 * L1(NTF) * 2**-guard`` LSB, where the error feedback
    ``(k1, k2)`` makes ``NTF = (1 - k1 z^-1 - k2 z^-2) / A(z)`` small for poles near z = 1.
    Against the exact (rational) response with the same integer coefficients each section is
    within ``0.5 + 0.5 L1(NTF) 2**-guard`` LSB (< 1 LSB), and with zero input the output
    settles to exactly 0 once the exact response is below half an LSB (no limit cycle reaches
    the output word). Every store of ``w`` is saturated; a saturation zeroes the error state
    and increments :attr:`overflow_count`. The output is at ``table.out_frac`` bits.
    """

    __slots__ = ("sections", "overflow_count", "table")

    def __init__(self, table: Cascade) -> None:
        if not table.sections:
            raise ValueError("empty cascade")
        self.table = table
        self.sections = [_Section(t) for t in table.sections]
        self.overflow_count = 0

    @property
    def out_q(self) -> QFormat:
        return QFormat(32, self.table.out_frac)

    def reset(self) -> None:
        """Zero every state and the overflow counter (glitch-free restart)."""
        for s in self.sections:
            s.x1 = s.x2 = s.w1 = s.w2 = s.e1 = s.e2 = s.y = 0
        self.overflow_count = 0

    def set_state(self, i: int, x1: int, x2: int, y1: int, y2: int, frac1: int = 0, frac2: int = 0) -> None:
        """Init/test helper: section ``i`` previous inputs, outputs (its LSB) and wide fractions."""
        s = self.sections[i]
        s.x1, s.x2 = x1, x2
        s.w1 = (y1 << s.g) + frac1
        s.w2 = (y2 << s.g) + frac2
        s.e1 = s.e2 = 0

    def acc_bits(self) -> int:
        """Accumulator width (bits) a fixed-width port needs, from the design bounds."""
        worst = 0
        prev_max = self.table.in_max
        for s, t in zip(self.sections, self.table.sections):
            num = (abs(s.b0) + abs(s.b1) + abs(s.b2)) * prev_max << s.sh
            den = (abs(s.a1) + abs(s.a2)) * max(abs(s.wmax), abs(s.wmin))
            worst = max(worst, (num + den + (abs(s.k1) + abs(s.k2)) * (1 << s.fa)).bit_length() + 1)
            prev_max = t.out_max
        return worst

    def step(self, x: int) -> int:
        """One sample through every section; integer in (``in_frac``), integer out (``out_frac``)."""
        for s in self.sections:
            acc = ((s.b0 * x + s.b1 * s.x1 + s.b2 * s.x2) << s.sh) \
                - s.a1 * s.w1 - s.a2 * s.w2 + s.k1 * s.e1 + s.k2 * s.e2
            w = (acc + s.ha) >> s.fa
            if w > s.wmax:
                w = s.wmax
                e = 0
                self.overflow_count += 1
            elif w < s.wmin:
                w = s.wmin
                e = 0
                self.overflow_count += 1
            else:
                e = acc - (w << s.fa)
            s.x2 = s.x1
            s.x1 = x
            s.w2 = s.w1
            s.w1 = w
            s.e2 = s.e1
            s.e1 = e
            x = (w + s.hg) >> s.g
            s.y = x
        return x


class Integrator:
    """Saturating forward-Euler integrator with clamping anti-windup: ``y += ki * u * dt``.

    Init: ``gain`` (per second, float) and ``dt`` are folded into one Q-format multiplier
    ``m = round(gain * dt * 2**frac)``; the state is in the output format, with ``frac``
    extra fractional bits kept as an exact remainder.

    Scaling and overflow behaviour: ``acc = s + m * u`` is exact; the state ``s`` (output
    format plus ``frac`` bits) is clamped to ``[lo, hi] * 2**frac`` on every store, so it never
    winds up beyond the limits (the clamp is the anti-windup); ``hold`` freezes it
    (conditional integration, e.g. while the actuator saturates). Each clamp increments
    :attr:`sat_count`. Output ``round(s * 2**-frac)`` is within ``[lo, hi]``.
    """

    __slots__ = ("m", "frac", "half", "slo", "shi", "s", "sat_count")

    def __init__(self, gain: float, dt: float, lo: int, hi: int, frac: int = 30) -> None:
        self.frac = frac
        self.half = 1 << (frac - 1)
        self.s = 0
        self.sat_count = 0
        self.configure(gain, dt, lo, hi)

    def configure(self, gain: float, dt: float, lo: int, hi: int) -> None:
        """New gain and limits between steps (parameters in flight): the state is kept, and
        clamped into the new limits."""
        if not lo < hi:
            raise ValueError("integrator limits must satisfy lo < hi")
        self.m = int(round(gain * dt * (1 << self.frac)))
        self.slo = lo << self.frac
        self.shi = hi << self.frac
        self.s = min(max(self.s, self.slo), self.shi)

    def reset(self, value: int = 0) -> None:
        self.s = value << self.frac
        self.sat_count = 0

    def step(self, u: int, hold: int = 0) -> int:
        """Integrate ``u`` (same format as the output unless ``gain`` rescales); ``hold`` != 0 freezes."""
        if not hold:
            acc = self.s + self.m * u
            if acc > self.shi:
                acc = self.shi
                self.sat_count += 1
            elif acc < self.slo:
                acc = self.slo
                self.sat_count += 1
            self.s = acc
        return (self.s + self.half) >> self.frac


class RateLimiter:
    """Output follows the input with a slew of at most ``rate * dt`` per step.

    Scaling and overflow behaviour: input and output share one format; the per-step limit
    ``d = rate * dt`` is kept with ``frac`` extra bits (so fractional LSB per step are
    exact on average); the state is clamped to ``[lo, hi]``; every step that limits the slew
    increments :attr:`limit_count`.
    """

    __slots__ = ("d", "frac", "half", "slo", "shi", "s", "limit_count")

    def __init__(self, rate: float, dt: float, lo: int, hi: int, frac: int = 16) -> None:
        self.frac = frac
        self.half = (1 << frac) >> 1   # 0 for frac = 0: whole counts per step
        self.s = 0
        self.limit_count = 0
        self.configure(rate, dt, lo, hi)

    def configure(self, rate: float, dt: float, lo: int, hi: int) -> None:
        """New slew and travel between steps: the state is kept, clamped into the new travel."""
        if rate <= 0 or dt <= 0:
            raise ValueError("rate and dt must be positive")
        if not lo < hi:
            raise ValueError("rate limiter travel must satisfy lo < hi")
        self.d = max(1, int(round(rate * dt * (1 << self.frac))))
        self.slo = lo << self.frac
        self.shi = hi << self.frac
        self.s = min(max(self.s, self.slo), self.shi)

    def reset(self, value: int = 0) -> None:
        self.s = value << self.frac
        self.limit_count = 0

    def step(self, u: int) -> int:
        target = u << self.frac
        delta = target - self.s
        if delta > self.d:
            target = self.s + self.d
            self.limit_count += 1
        elif delta < -self.d:
            target = self.s - self.d
            self.limit_count += 1
        if target > self.shi:
            target = self.shi
        elif target < self.slo:
            target = self.slo
        self.s = target
        return (target + self.half) >> self.frac


class Saturation:
    """Clamp to ``[lo, hi]`` with a counter.

    Scaling and overflow behaviour: integer in, same format out; no arithmetic beyond the two
    comparisons; :attr:`count` increments on every clamped sample.
    """

    __slots__ = ("lo", "hi", "count")

    def __init__(self, lo: int, hi: int) -> None:
        if not lo <= hi:
            raise ValueError("saturation limits must satisfy lo <= hi")
        self.lo = lo
        self.hi = hi
        self.count = 0

    def step(self, u: int) -> int:
        if u > self.hi:
            self.count += 1
            return self.hi
        if u < self.lo:
            self.count += 1
            return self.lo
        return u
