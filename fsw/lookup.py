"""Table lookup with linear (1-D) and bilinear (2-D) interpolation on uniform breakpoints.

For the seed 003 aerodynamic tables (functions of the total angle of attack and the
aerodynamic roll angle, 2-D linear interpolation, Tables 5-1/5-2) and for 1-D gain schedules
(e.g. on dynamic pressure).

Breakpoints are uniform with a power-of-two step in the input's LSBs, so the cell index is a
shift and the interpolation weight is the exact remainder (no division):

* :class:`Axis`: breakpoints ``origin + k * 2**shift``, k = 0 .. n-1; an input outside
  ``[origin, origin + (n-1) * 2**shift]`` is clamped to the end and counted in :attr:`Axis.clamps`.
* :class:`PeriodicAxis`: a BAM32 angle (2**32 = one turn) with ``n * 2**shift == 2**32``
  breakpoints around the circle (e.g. the aero roll angle in 64 steps of 5.625 deg, shift 26);
  it wraps and never clamps.

An axis object holds the location of its last input (:attr:`i0`, :attr:`i1`, :attr:`f`), so
many tables on the same grid (the ~50 fields of seed 003) share their axes: the first table's
``step(x, y)`` locates the point, the others ``read()`` at that location.

Tables are row-major integer lists (``table[i * ny + j]`` is the value at x-breakpoint i,
y-breakpoint j), all in the one declared format ``value_q`` (a :class:`fsw.fixedpoint.QFormat`:
its fractional bits are the table's exponent). The result is in the same format.

Error bound: the interpolation is computed exactly in integers (weights ``f / 2**shift``
exact) and rounded once to nearest: **|error| <= 0.5 LSB** of ``value_q`` against the exact
(real) bilinear or linear interpolation of the same integer table at the same input point;
proved against scipy's ``RegularGridInterpolator`` and ``numpy.interp`` in
``tests/fsw/test_lookup.py``. (The model error of the table itself, h**2/8 max|f''|, is a
design-time figure.)

Scaling and overflow: the result is a convex combination of table entries, so it lies within
[min, max] of the table and fits ``value_q``: no store saturates. The exact accumulator of
the bilinear step needs ``value bits + 2 + shift_x + shift_y`` bits (86 for 32-bit values and
two 26-bit BAM weights: Python ints are exact; a 64-bit C port rounds the weights to 15 bits,
adding at most ``2**-16 * |table difference|`` per axis).
"""

from __future__ import annotations

from fsw.fixedpoint import QFormat
from fsw.trig import BAM32_Q

_MASK32 = BAM32_Q.max_int


class Axis:
    """Uniform clamped axis: breakpoints ``origin + k * 2**shift``, k = 0..n-1 (input LSBs)."""

    __slots__ = ("origin", "shift", "n", "_span", "i0", "i1", "f", "clamps")

    def __init__(self, origin: int, shift: int, n: int) -> None:
        if n < 2 or shift < 0:
            raise ValueError(f"axis needs n >= 2 breakpoints and shift >= 0, got n={n}, shift={shift}")
        self.origin, self.shift, self.n = origin, shift, n
        self._span = (n - 1) << shift
        self.i0, self.i1, self.f = 0, 1, 0
        self.clamps = 0

    def locate(self, v: int) -> None:
        """Cell ``[i0, i1]`` and weight ``f`` (of ``2**shift``) of input ``v``; clamps counted."""
        u = v - self.origin
        if u < 0:
            u = 0
            self.clamps += 1
        elif u > self._span:
            u = self._span
            self.clamps += 1
        i = u >> self.shift
        if i == self.n - 1:                  # on the last breakpoint: full weight on it
            i -= 1
        self.i0 = i
        self.i1 = i + 1
        self.f = u - (i << self.shift)


class PeriodicAxis:
    """BAM32 circle of ``n = 2**(32 - shift)`` breakpoints ``origin + k * 2**shift``; wraps."""

    __slots__ = ("origin", "shift", "n", "_fmask", "_imask", "i0", "i1", "f", "clamps")

    def __init__(self, origin: int, shift: int) -> None:
        if not 1 <= shift <= 31:
            raise ValueError(f"periodic BAM32 axis needs shift in 1..31, got {shift}")
        self.origin, self.shift, self.n = origin & _MASK32, shift, 1 << (32 - shift)
        self._fmask = (1 << shift) - 1
        self._imask = self.n - 1
        self.i0, self.i1, self.f = 0, 1, 0
        self.clamps = 0                      # always 0: kept so both axis kinds read alike

    def locate(self, v: int) -> None:
        """Cell ``[i0, i1]`` (wrapping) and weight ``f`` (of ``2**shift``) of BAM32 input ``v``."""
        u = (v - self.origin) & _MASK32
        i = u >> self.shift
        self.i0 = i
        self.i1 = (i + 1) & self._imask
        self.f = u & self._fmask


def _checked_table(table, size: int, value_q: QFormat) -> list[int]:
    if len(table) != size:
        raise ValueError(f"table has {len(table)} entries, the axes need {size}")
    bad = [v for v in table if not (isinstance(v, int) and value_q.min_int <= v <= value_q.max_int)]
    if bad:
        raise ValueError(f"{len(bad)} table entries are not ints of {value_q}, e.g. {bad[0]!r}")
    return list(table)


class Linear1D:
    """``step(x)``: linear interpolation of ``table`` (n values in ``value_q``) on ``axis``."""

    __slots__ = ("table", "axis", "value_q", "_half")

    def __init__(self, table, axis: Axis, value_q: QFormat = QFormat(32, 0)) -> None:
        self.table = _checked_table(table, axis.n, value_q)
        self.axis, self.value_q = axis, value_q
        self._half = (1 << axis.shift) >> 1

    def step(self, x: int) -> int:
        self.axis.locate(x)
        return self.read()

    def read(self) -> int:
        """Interpolated value at the axis' last located input (shared-axis tables)."""
        ax = self.axis
        t0 = self.table[ax.i0]
        return t0 + (((self.table[ax.i1] - t0) * ax.f + self._half) >> ax.shift)

    @property
    def clamp_count(self) -> int:
        return self.axis.clamps


class Bilinear:
    """``step(x, y)``: bilinear interpolation of a row-major ``table`` (x rows, y columns)."""

    __slots__ = ("table", "x", "y", "value_q", "_half", "_shift")

    def __init__(self, table, x_axis: Axis, y_axis: Axis | PeriodicAxis,
                 value_q: QFormat = QFormat(32, 0)) -> None:
        self.table = _checked_table(table, x_axis.n * y_axis.n, value_q)
        self.x, self.y, self.value_q = x_axis, y_axis, value_q
        self._shift = x_axis.shift + y_axis.shift
        self._half = (1 << self._shift) >> 1

    def step(self, x: int, y: int) -> int:
        self.x.locate(x)
        self.y.locate(y)
        return self.read()

    def read(self) -> int:
        """Interpolated value at the axes' last located inputs (shared-axis tables)."""
        ax = self.x
        ay = self.y
        t = self.table
        r0 = ax.i0 * ay.n
        r1 = ax.i1 * ay.n
        t00 = t[r0 + ay.i0]
        t01 = t[r0 + ay.i1]
        a = (t00 << ax.shift) + (t[r1 + ay.i0] - t00) * ax.f     # along x at y_j, * 2**sx
        b = (t01 << ax.shift) + (t[r1 + ay.i1] - t01) * ax.f     # along x at y_j+1
        return ((a << ay.shift) + (b - a) * ay.f + self._half) >> self._shift

    @property
    def clamp_count(self) -> int:
        """Inputs clamped at a table edge (both axes, since they were made)."""
        return self.x.clamps + self.y.clamps
