"""Fixed-point arithmetic shared by all flight code.

A signal is a Python ``int`` holding a two's-complement fixed-point value. Its scale is
declared once, as a :class:`QFormat` (word length and fractional bits), at module or init
level; step code only ever sees the integers and the precomputed bounds and shifts.

Conventions (the same in every law and filter):

* **Round to nearest** on every right shift: ``(x + 2**(n-1)) >> n``. Ties go towards
  +infinity (the CMSIS-DSP and ARM ``SQRDMULH`` convention); the error of one rounding is in
  [-1/2, +1/2) LSB of the result.
* **Saturate on store**: a value leaving an accumulator for a word of ``word_bits`` is clamped
  to ``[min_int, max_int]`` of that word, never wrapped.
* **No division in step**: reciprocals are precomputed at init as Q-format integers.
* Conversions from and to float (:meth:`QFormat.from_float`, :meth:`QFormat.to_float`) are for
  init, telemetry and tests only, never for a step.

Scaling and overflow behaviour: Python ints never overflow, so a product or a sum is always
exact until it is stored; the store is where the word length is enforced, by :func:`sat`.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class QFormat:
    """A two's-complement fixed-point format: ``word_bits`` bits, ``frac_bits`` of them fractional.

    The real value of an integer ``i`` in this format is ``i * 2**-frac_bits`` in the unit of
    the signal (the unit is named where the format is declared, e.g. ``RATE_Q = QFormat(16, 7)``
    for rad/s). ``signed=False`` gives an unsigned word.
    """

    word_bits: int
    frac_bits: int
    signed: bool = True

    def __post_init__(self) -> None:
        if not 1 <= self.word_bits <= 128:
            raise ValueError(f"word_bits must be in 1..128, got {self.word_bits}")
        if self.frac_bits < -self.word_bits or self.frac_bits > 2 * self.word_bits:
            raise ValueError(f"frac_bits {self.frac_bits} is out of range for a {self.word_bits}-bit word")

    @property
    def min_int(self) -> int:
        """Smallest integer the word holds."""
        return -(1 << (self.word_bits - 1)) if self.signed else 0

    @property
    def max_int(self) -> int:
        """Largest integer the word holds."""
        return (1 << (self.word_bits - 1)) - 1 if self.signed else (1 << self.word_bits) - 1

    @property
    def lsb(self) -> float:
        """Value of one least significant bit, in the signal's unit."""
        return 2.0 ** -self.frac_bits

    @property
    def min_value(self) -> float:
        return self.min_int * self.lsb

    @property
    def max_value(self) -> float:
        return self.max_int * self.lsb

    def from_float(self, x: float) -> int:
        """Nearest representable integer to ``x`` (ties away from zero), saturated. Init/test only."""
        if x != x:  # NaN
            raise ValueError("cannot convert NaN to fixed point")
        scaled = x * (1 << self.frac_bits) if self.frac_bits >= 0 else x / (1 << -self.frac_bits)
        if scaled >= self.max_int:
            return self.max_int
        if scaled <= self.min_int:
            return self.min_int
        i = int(abs(scaled) + 0.5)
        return i if scaled >= 0 else -i

    def to_float(self, i: int) -> float:
        """Real value of the integer ``i``. Init, telemetry and tests only."""
        return i * self.lsb

    def representable(self, x: float) -> bool:
        """True when ``x`` lies within the format's range (to within half an LSB)."""
        return self.min_value - self.lsb / 2 <= x <= self.max_value + self.lsb / 2


def sat(x: int, lo: int, hi: int) -> int:
    """Clamp ``x`` to ``[lo, hi]``: the saturating store. Integer in, integer out."""
    if x > hi:
        return hi
    if x < lo:
        return lo
    return x


def rshift_round(x: int, n: int) -> int:
    """``x * 2**-n`` rounded to nearest (ties towards +inf); ``n >= 1``. Integer only."""
    return (x + (1 << (n - 1))) >> n


def mul_round(a: int, b: int, n: int) -> int:
    """``a * b * 2**-n`` rounded to nearest; the exact product is formed first. ``n >= 1``."""
    return (a * b + (1 << (n - 1))) >> n


def requantize(x: int, from_frac: int, to: QFormat) -> int:
    """Move ``x`` from ``from_frac`` fractional bits to format ``to``: round, then saturate."""
    shift = from_frac - to.frac_bits
    if shift > 0:
        x = (x + (1 << (shift - 1))) >> shift
    elif shift < 0:
        x = x << -shift
    return sat(x, to.min_int, to.max_int)
