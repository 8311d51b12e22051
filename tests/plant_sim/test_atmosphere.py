"""USSA-1976 density and speed of sound of plant_sim.atmosphere against published values.

Reference: *U.S. Standard Atmosphere, 1976*, NOAA-S/T 76-1562 (NOAA, NASA, USAF), Table I
(SI, geometric altitude) and its defining layer boundaries. Tolerances are half a unit in
the last printed figure of each tabulated value (doubled where the table prints four
figures), so passing means "agrees with the table to what the table says".
"""

import math

import pytest
from fluids.atmosphere import ATMOSPHERE_1976

from plant_sim.atmosphere import (
    FLUIDS_CEILING_FT,
    M_PER_FT,
    SLUG_FT3_PER_KG_M3,
    UPPER_SCALE_HEIGHT_FT,
    density_kg_m3,
    density_slug_ft3,
    speed_of_sound_fps,
)

#: Geopotential-to-geometric conversion of the 1976 standard (r0 = 6,356,766 m).
R0_M = 6_356_766.0


def geometric_from_geopotential_m(h_m: float) -> float:
    """Geometric altitude (m) of geopotential altitude h_m (m), USSA-1976 eq 18."""
    return R0_M * h_m / (R0_M - h_m)


# (geometric altitude m, density kg/m^3, relative tolerance) from USSA-1976 Table I.
TABLE_I_DENSITY = [
    (0.0, 1.2250, 5e-5),
    (11_000.0, 3.6480e-1, 2e-4),
    (20_000.0, 8.8910e-2, 2e-4),
    (30_000.0, 1.8410e-2, 2e-4),
    (50_000.0, 1.0269e-3, 2e-4),
    (80_000.0, 1.8458e-5, 2e-4),
    (86_000.0, 6.958e-6, 5e-4),
    (90_000.0, 3.416e-6, 5e-4),
]


@pytest.mark.parametrize("z_m, rho_ref, rel_tol", TABLE_I_DENSITY)
def test_density_matches_ussa1976_table_i(z_m, rho_ref, rel_tol):
    assert density_kg_m3(z_m) == pytest.approx(rho_ref, rel=rel_tol)


def test_density_sea_level_slug_ft3():
    # USSA-1976 sea level, English units: 2.3769e-3 slug/ft^3.
    assert density_slug_ft3(0.0) == pytest.approx(0.0023769, rel=3e-5)


def test_density_at_tropopause_slug_ft3():
    # 7.0612e-4 slug/ft^3 is the tropopause value: geopotential 36,089 ft (11 km), which is
    # geometric 36,152 ft. At *geometric* 36,089 ft the density is 0.24 % higher.
    h_geometric_ft = geometric_from_geopotential_m(11_000.0) / M_PER_FT
    assert h_geometric_ft == pytest.approx(36_151.8, abs=0.1)
    assert density_slug_ft3(h_geometric_ft) == pytest.approx(7.0612e-4, rel=1e-4)
    assert density_slug_ft3(36_089.24) / density_slug_ft3(h_geometric_ft) == pytest.approx(
        1.0024, abs=2e-4
    )


def test_unit_conversion_factor():
    # 1 kg/m^3 = 1.94032e-3 slug/ft^3.
    assert SLUG_FT3_PER_KG_M3 == pytest.approx(1.94032e-3, rel=1e-5)


@pytest.mark.parametrize(
    "z_m, a_ref_m_s",
    [(0.0, 340.294), (geometric_from_geopotential_m(11_000.0), 295.069), (50_000.0, 329.80)],
)
def test_speed_of_sound_matches_ussa1976(z_m, a_ref_m_s):
    assert speed_of_sound_fps(z_m / M_PER_FT) * M_PER_FT == pytest.approx(a_ref_m_s, rel=2e-5)


def test_speed_of_sound_sea_level_fps():
    assert speed_of_sound_fps(0.0) == pytest.approx(1116.45, rel=1e-5)


def test_speed_of_sound_held_above_86km():
    assert speed_of_sound_fps(300_000.0) == speed_of_sound_fps(FLUIDS_CEILING_FT)
    assert speed_of_sound_fps(300_000.0) == pytest.approx(899.27, rel=1e-4)


def test_upper_fit_is_continuous_at_86km():
    below = density_kg_m3(86_000.0)
    above = density_kg_m3(86_000.0 + 1e-6)
    assert above == pytest.approx(below, rel=1e-9)


def test_upper_fit_scale_height():
    # ln(6.958e-6 / 3.416e-6) over 4 km: 5,623 m.
    assert UPPER_SCALE_HEIGHT_FT * M_PER_FT == pytest.approx(5_622.7, abs=1.0)


def test_upper_fit_error_at_300kft_against_isothermal_continuation():
    # USSA-1976 is isothermal (186.87 K) from 86 to 91 km with nearly constant molecular
    # weight, so the hydrostatic isothermal continuation is the reference at 91.44 km.
    # The fit is 0.055 % below it; bar 0.1 %.
    z = 300_000.0 * M_PER_FT
    reference = ATMOSPHERE_1976(z).rho
    assert density_kg_m3(z) / reference - 1.0 == pytest.approx(0.0, abs=1e-3)
    assert density_slug_ft3(300_000.0) == pytest.approx(5.131e-9, rel=1e-3)


def test_upper_fit_error_at_100km_is_a_few_percent():
    # Table I: 5.604e-7 kg/m^3 at 100 km; the fit is 3.0 % high (temperature rises above
    # 91 km). Stated in the module docstring; bar 3.5 %.
    err = density_kg_m3(100_000.0) / 5.604e-7 - 1.0
    assert abs(err) < 0.035


def test_dynamic_pressure_at_entry_is_negligible():
    # q' at 300 kft, 25,000 ft/s: 1.6 lb/ft^2 against a 76.5e3 peak.
    q = 0.5 * density_slug_ft3(300_000.0) * 25_000.0**2
    assert q == pytest.approx(1.60, abs=0.01)


def test_density_decreases_monotonically():
    hs = [1_000.0 * i for i in range(0, 331)]
    rhos = [density_slug_ft3(h) for h in hs]
    assert all(b < a for a, b in zip(rhos, rhos[1:]))


def test_below_floor_is_refused():
    with pytest.raises(ValueError):
        density_slug_ft3(-2_100.0)
    with pytest.raises(ValueError):
        speed_of_sound_fps(-2_100.0)


def test_functions_return_python_floats():
    for h in (0.0, 50_000.0, 300_000.0):
        assert type(density_slug_ft3(h)) is float
        assert type(speed_of_sound_fps(h)) is float
        assert math.isfinite(density_slug_ft3(h))
