"""Signal formats and vehicle constants of the seed 003 flight laws (app ``mrv``).

Every signal of the laws is an int in one of the :class:`fsw.fixedpoint.QFormat` below; the
sensor inputs keep the LSBs of the DBC (``interfaces/can/mrv.dbc``, the plant's
``SensorScales``). US customary units (ft, s, rad, slug, lbf, psf) as the document.

Vehicle constants (notes section 2 table [C]; the same numbers as ``plant_sim.mrv.params``,
checked by ``tests/fsw/apps/mrv/test_scales.py``: flight code may not import the plant):
mass 52.45 slug, inertias 40 / 690 / 690 slug ft^2, S_ref = pi (15 tan 5 deg)^2 = 5.4102 ft^2,
L_ref = 16.5 ft, g = 9.80665 / 0.3048 ft/s^2 (4-32: vertical, constant), Earth radius
6,371 km (spherical, the plant's).
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field

from fsw.fixedpoint import QFormat


@dataclass(frozen=True)
class Word(QFormat):
    """A :class:`~fsw.fixedpoint.QFormat` whose integer bounds are stored at init (``lo``,
    ``hi``): :func:`sat` reads them as plain attributes in step, where ``QFormat.min_int`` /
    ``max_int`` are properties that compute them on every store."""

    lo: int = field(init=False, compare=False)
    hi: int = field(init=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "lo", self.min_int)
        object.__setattr__(self, "hi", self.max_int)


# --- sensor inputs (raw DBC integers) ------------------------------------------------------
RATE_IN_FRAC = 12     #: p, q, r: 2^-12 rad/s
VEL_IN_FRAC = 6       #: u, v, w, vh: 2^-6 ft/s
DCM_IN_FRAC = 14      #: c31, c32, c33: 2^-14
H_IN_FRAC = 1         #: h: 0.5 ft
HDOT_IN_FRAC = 4      #: hdot: 2^-4 ft/s
QBAR_IN_FRAC = 3      #: qbar: 2^-3 psf

# --- internal signals ----------------------------------------------------------------------
ANGLE_Q = Word(32, 28)         #: rad: alpha, beta, phi, their commands, elevon modes u
RATE_Q = Word(32, 24)          #: rad/s: rate commands w_c, desired rates, a(x); 1/s: wn
TORQUE_Q = Word(32, 12)        #: ft lbf: moment demand tau (+-524,288)
COEF_Q = Word(32, 28)          #: dimensionless: moment / force coefficients
ACC_Q = Word(32, 16)           #: ft/s^2: specific forces, guidance accelerations
DEFL_Q = Word(32, 29)          #: rad: elevon deflections (d = 2 dy + dx exactly, section 5)
NMAT_Q = Word(32, 30)          #: N = g_a D^-1 entries (input of the 3x3 inverse)
NINV_Q = Word(32, 29)          #: N^-1 entries
BMAT_Q = Word(32, 28)          #: B(x) of (4-33..4-37)
BINV_Q = Word(32, 27)          #: B^-1 entries
GAIN_FRAC = 30                 #: dimensionless run-time factors (zeta wn dt, 1/(1 + zeta wn dt))

# --- vehicle (notes section 2 [C]) ---------------------------------------------------------
MASS_SLUG = 52.45
INERTIA_SLUG_FT2 = (40.0, 690.0, 690.0)
S_REF_FT2 = math.pi * (15.0 * math.tan(math.radians(5.0))) ** 2
L_REF_FT = 16.5
G_FPS2 = 9.80665 / 0.3048
EARTH_RADIUS_FT = 6_371_000.0 / 0.3048

INERTIA_FRAC = 8               #: slug ft^2 and ft lbf s constants: Q8
SL_FRAC = 16                   #: S L, ft^3: Q16
S_FRAC = 21                    #: S, ft^2: Q21
MASS_FRAC = 24                 #: slug: Q24 (52.45 slug to 6e-8 relative)
S_OVER_M_FRAC = 34             #: S / m, ft^2/slug: Q34
EARTH_RADIUS_Q1 = round(EARTH_RADIUS_FT * 2)   #: ft, in the altitude's LSB
G_Q16 = round(G_FPS2 * 2**16)                  #: ft/s^2, ACC_Q
PI_Q29 = round(math.pi * 2**29)                #: BAM32 -> ANGLE_Q factor (see flow.py)
TWO_PI_Q28 = round(2 * math.pi * 2**28)        #: one turn in ANGLE_Q


def rescale(x: int, shift: int) -> int:
    """``x * 2**-shift`` rounded to nearest (ties up) when ``shift > 0``, exact left shift
    when ``shift <= 0``: moving a value between two fractional-bit counts. Integer only."""
    if shift > 0:
        return (x + (1 << (shift - 1))) >> shift
    if shift < 0:
        return x << -shift
    return x


def sat(x: int, q: Word) -> int:
    """Saturating store of ``x`` into ``q``."""
    if x > q.hi:
        return q.hi
    if x < q.lo:
        return q.lo
    return x
