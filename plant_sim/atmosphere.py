"""US Standard Atmosphere 1976: air density and speed of sound versus geometric altitude.

Plant-side environment model for the RV reentry of seed document 000 (US customary
units: ft, slug, s). Inputs are geometric altitude above sea level in feet; outputs are
density in slug/ft^3 and speed of sound in ft/s. Pure functions, float arithmetic (plant
code, never flight code).

Source of the numbers
---------------------
From -2,000 ft to 86 km (282,152 ft) the values are those of ``fluids.atmosphere.
ATMOSPHERE_1976``, a direct implementation of the defining layers of *U.S. Standard
Atmosphere, 1976* (NOAA-S/T 76-1562, NOAA/NASA/USAF, Washington 1976; Part 1, eqs 33a/33b
and Table 4). Its density reproduces Table I of that report to its four printed figures
(checked in ``tests/plant_sim/test_atmosphere.py``).

Above 86 km (the Castor entry starts at 300 kft = 91.44 km) the 1976 standard is no longer
a hydrostatic, constant-molecular-weight model and ``fluids`` stops being valid. This module
continues the density with one exponential::

    rho(z) = rho(86 km) * exp(-(z - 86 km) / H_up),
    H_up   = (90 km - 86 km) / ln(rho(86 km) / rho_1976(90 km)) = 5,622.8 m = 18,447 ft

continuous in value with ``fluids`` at 86 km and passing exactly through the tabulated
1976 value at 90 km, rho_1976(90 km) = 3.416e-6 kg/m^3 (Table I). Error it introduces:

* at 300 kft (91.44 km) it gives 2.644e-6 kg/m^3 = 5.131e-9 slug/ft^3. The 1976 standard is
  isothermal (T = 186.87 K) from 86 to 91 km with a molecular weight that falls by less than
  0.1 %, so its hydrostatic continuation (``fluids`` run past 86 km: 2.646e-6 kg/m^3) agrees
  with the fit to 0.06 %; the error at the entry point is therefore well under 1 %.
* at 100 km it is 3 % above the tabulated 5.604e-7 kg/m^3 (the standard's temperature
  rises above 91 km); nothing in this project flies there.
* the log-slope jumps at 86 km (scale height 6.0 km just below, 5.62 km above) because the
  standard's -2 K/km lapse ends there; the density itself is continuous.

Why it does not matter for q': at 300 kft and 25,000 ft/s, q' = rho V^2 / 2 = 1.6 lb/ft^2,
against a 76.5e3 lb/ft^2 peak; the whole flight above 86 km lasts 2.1 s and adds less
than 1e-5 of the reentry's q' integral (asserted in ``tests/plant_sim/
test_entry_trajectory.py``), so even a 10 % density error there changes nothing visible.

The speed of sound above 86 km is held at its 86 km value (274.1 m/s = 899.3 ft/s): the 1976
standard defines no speed of sound above 86 km (the air there is not a continuum for
acoustic purposes) and its temperature is constant up to 91 km.
"""

import math

from fluids.atmosphere import ATMOSPHERE_1976

#: One foot in metres (exact, international foot).
M_PER_FT = 0.3048
#: One slug in kilograms (1 lbf s^2/ft with g0 = 9.80665 m/s^2).
KG_PER_SLUG = 14.593902937206364
#: Conversion factor from kg/m^3 to slug/ft^3.
SLUG_FT3_PER_KG_M3 = M_PER_FT**3 / KG_PER_SLUG

#: Ceiling of the ``fluids`` implementation of the 1976 layers, geometric altitude in m.
FLUIDS_CEILING_M = 86_000.0
#: Same ceiling in ft.
FLUIDS_CEILING_FT = FLUIDS_CEILING_M / M_PER_FT
#: Lowest altitude the 1976 standard (and ``fluids``) covers, geometric, m.
FLOOR_M = -610.0

#: USSA-1976 Table I density at 90 km geometric altitude, kg/m^3 (anchor of the upper fit).
RHO_1976_90KM_KG_M3 = 3.416e-6

_RHO_86KM_KG_M3 = ATMOSPHERE_1976(FLUIDS_CEILING_M).rho
_A_86KM_M_S = ATMOSPHERE_1976(FLUIDS_CEILING_M).v_sonic

#: Density scale height of the exponential continuation above 86 km, m.
UPPER_SCALE_HEIGHT_M = (90_000.0 - FLUIDS_CEILING_M) / math.log(
    _RHO_86KM_KG_M3 / RHO_1976_90KM_KG_M3
)
#: Same scale height in ft.
UPPER_SCALE_HEIGHT_FT = UPPER_SCALE_HEIGHT_M / M_PER_FT


def density_kg_m3(z_m: float) -> float:
    """Air density in kg/m^3 at geometric altitude ``z_m`` (m), USSA-1976 plus the fit above 86 km.

    Valid from -610 m upward; below that a ValueError is raised (no extrapolation into
    altitudes the standard does not define).
    """
    if z_m < FLOOR_M:
        raise ValueError(f"altitude {z_m} m is below the USSA-1976 floor of {FLOOR_M} m")
    if z_m <= FLUIDS_CEILING_M:
        return ATMOSPHERE_1976(z_m).rho
    return _RHO_86KM_KG_M3 * math.exp(-(z_m - FLUIDS_CEILING_M) / UPPER_SCALE_HEIGHT_M)


def density_slug_ft3(h_ft: float) -> float:
    """Air density in slug/ft^3 at geometric altitude ``h_ft`` (ft above sea level)."""
    return density_kg_m3(h_ft * M_PER_FT) * SLUG_FT3_PER_KG_M3


def speed_of_sound_fps(h_ft: float) -> float:
    """Speed of sound in ft/s at geometric altitude ``h_ft`` (ft); held at its 86 km value above."""
    z_m = h_ft * M_PER_FT
    if z_m < FLOOR_M:
        raise ValueError(f"altitude {z_m} m is below the USSA-1976 floor of {FLOOR_M} m")
    if z_m <= FLUIDS_CEILING_M:
        return ATMOSPHERE_1976(z_m).v_sonic / M_PER_FT
    return _A_86KM_M_S / M_PER_FT
