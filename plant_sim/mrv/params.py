"""The one parameter file of the seed 003 maneuvering reentry vehicle (app ``mrv``).

US customary units throughout (ft, slug, lbf, s; angles in rad unless a name says ``_deg``).
Every number carries its source: the document (``003_c54b14ee71edd722.txt``: Table 7-1, the
section 7 run description), the design notes (``003-design-notes.md``, section 2: the analytic
aero model reconstructed because the document's HyTex data base is proprietary), or "[C]
chosen" with the reason. Tags as in the notes: [D] legible in the document, [R] reconstructed,
[C] chosen.

Geometry (body stations ``s`` in ft from the nose, aft positive; body axes x forward, y right,
z down, origin at the CG)::

    cone       sharp, 0 <= s <= 15.0, half angle 5 deg, base radius 1.3123 ft
    strakes    4 flat plates at roll positions psi = 0 (right, +y), 90 (bottom, +z),
               180 (left, -y), 270 deg (top, -z); 13.5 <= s <= 15.0, 1.184 ft above the cone
    elevons    hinged at the base s = 15.0, chord 1.5 ft aft, span as the strakes
    length     L_ref = l_v = 16.5 ft (nose to elevon trailing edge); S_ref = pi r_b^2
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# --- Earth and gravity ---------------------------------------------------------------------
M_PER_FT = 0.3048  # exact (international foot)
#: Mean Earth radius, ft: 6,371 km, the value of ``plant_sim.entry_trajectory`` (spherical,
#: non-rotating Earth of the seed 000 entry; the document gives no latitude or azimuth).
EARTH_RADIUS_FT = 6_371_000.0 / M_PER_FT
#: Earth's gravitational parameter, ft^3/s^2 (WGS-84 GM = 3.986004418e14 m^3/s^2).
MU_EARTH_FT3_S2 = 3.986004418e14 / M_PER_FT**3
#: Standard gravity, ft/s^2 (9.80665 m/s^2 exactly): weight <-> mass in the notes' mass figure.
G0_FPS2 = 9.80665 / M_PER_FT
#: Ratio of specific heats of air (Cp_max of the modified-Newtonian cone, notes section 2).
GAMMA_AIR = 1.4

# --- Aerodynamic reference state --------------------------------------------------------------
#: Mach number of the aero model and its tables [D]: figure title "HyTex Aero M = 8.0 cg = 69%";
#: the notes freeze it at 8 in the piston-theory fins and in Cp_max (plant and tables alike).
MACH_REF = 8.0


def pitot_cp_max(mach: float, gamma: float = GAMMA_AIR) -> float:
    """Stagnation pressure coefficient behind a normal shock (Rayleigh pitot formula).

    Modified Newtonian theory uses it as Cp_max (Lees); 1.8274 at M 8, gamma 1.4 (notes
    section 2), tending to 1.839 as M -> infinity.
    """
    m2 = mach * mach
    p02_p1 = ((gamma + 1.0) ** 2 * m2 / (4.0 * gamma * m2 - 2.0 * (gamma - 1.0))) ** (
        gamma / (gamma - 1.0)
    ) * (1.0 - gamma + 2.0 * gamma * m2) / (gamma + 1.0)
    return 2.0 / (gamma * m2) * (p02_p1 - 1.0)


@dataclass(frozen=True)
class Geometry:
    """Shape of the SWERVE-like cone / cruciform strake / elevon vehicle (notes section 2 [C])."""

    cone_length_ft: float = 15.0  # notes table: l_c
    cone_half_angle_rad: float = math.radians(5.0)  # notes table: theta_c
    strake_start_ft: float = 13.5  # notes table: strakes from s = 13.5 ...
    strake_end_ft: float = 15.0  # ... to the base
    fin_height_ft: float = 1.184  # notes table: strake and elevon span above the cone
    elevon_chord_ft: float = 1.5  # notes table: hinged at the base, 1.5 ft aft
    length_ft: float = 16.5  # notes table: l_v = L_ref = 15.0 + 1.5
    ca0: float = 0.030  # notes section 2: base and skin-friction axial force, CA0

    @property
    def base_radius_ft(self) -> float:
        """r_b = l_c tan(theta_c) = 1.3123 ft (notes table)."""
        return self.cone_length_ft * math.tan(self.cone_half_angle_rad)

    @property
    def s_ref_ft2(self) -> float:
        """Reference area pi r_b^2 = 5.410 ft^2 (notes table)."""
        return math.pi * self.base_radius_ft**2

    @property
    def l_ref_ft(self) -> float:
        """Reference length, the vehicle length (notes table; factor S L of eq 5-6)."""
        return self.length_ft

    def cone_radius_ft(self, s_ft: float) -> float:
        """Cone radius at station ``s_ft`` (ft from the nose)."""
        return s_ft * math.tan(self.cone_half_angle_rad)

    @property
    def cone_cp_station_ft(self) -> float:
        """Where the cone's transverse pressure force crosses the axis: 2/3 l_c / cos^2 theta_c.

        Every Newtonian pressure force on a cone is normal to the surface, so it crosses the
        axis at s / cos^2(theta_c); weighted by the strip force (proportional to s) the mean
        station is 2/3 l_c / cos^2(theta_c) = 10.077 ft, at every angle of attack (notes
        section 2).
        """
        return 2.0 / 3.0 * self.cone_length_ft / math.cos(self.cone_half_angle_rad) ** 2

    @property
    def strake_area_ft2(self) -> float:
        """One strake, a parallelogram of constant height above the cone: 1.776 ft^2."""
        return (self.strake_end_ft - self.strake_start_ft) * self.fin_height_ft

    @property
    def elevon_area_ft2(self) -> float:
        """One elevon: chord x span = 1.776 ft^2."""
        return self.elevon_chord_ft * self.fin_height_ft

    @property
    def strake_centroid(self) -> tuple[float, float]:
        """(station, radius) of a strake's centroid: mid-length, half the height above the cone."""
        s = 0.5 * (self.strake_start_ft + self.strake_end_ft)
        return s, self.cone_radius_ft(s) + 0.5 * self.fin_height_ft

    @property
    def elevon_centroid(self) -> tuple[float, float]:
        """(station, radius) of an elevon's centroid: (15.75, 1.904) ft (notes table)."""
        s = self.cone_length_ft + 0.5 * self.elevon_chord_ft
        return s, self.base_radius_ft + 0.5 * self.fin_height_ft


@dataclass(frozen=True)
class MassProperties:
    """Mass and inertia (notes table [C]: 1.5x the 11 ft / 750 lb sketch, where the 70 % CG
    case ran away: the CG-shift perturbation qbar S L dCm_alpha / Iyy scales as 1/(k_y^2 l_v))."""

    mass_slug: float = 52.45  # notes table: 1,687 lbm
    ixx_slug_ft2: float = 40.0  # notes table
    iyy_slug_ft2: float = 690.0  # notes table
    izz_slug_ft2: float = 690.0  # notes table (axisymmetric body, cruciform fins)
    cg_frac_nominal: float = 0.69  # [D] section 7/8: "The center of gravity of the nominal
    #                                vehicle was chosen as 69% of vehicle length"


@dataclass(frozen=True)
class ShieldingParams:
    """Leeward shielding of the eight plates (notes section 2, empirical [C]).

    ``sigma_k = 1 - depth * S(aT) * max(0, -cos(psi_k - psi_w))^2`` with S = 0 up to
    ``start`` x theta_c, a half cosine to 1 at ``full`` x theta_c. It gives the document's
    "induced roll moments and roll-yaw coupling at high angles of attack" (section 8).
    """

    depth: float = 0.25  # notes: 25 % loss of dynamic pressure fully leeward
    start_cone_angles: float = 1.0  # notes: S = 0 up to theta_c (the lee side is in shadow beyond)
    full_cone_angles: float = 3.0  # notes: S = 1 at 3 theta_c


@dataclass(frozen=True)
class ActuatorParams:
    """Elevon servo, Table 7-1 [D]: second order 20 Hz, zeta 0.707, +-20 deg, 200 deg/s."""

    wn_hz: float = 20.0  # Table 7-1 natural frequency
    zeta: float = 0.707  # Table 7-1 damping constant
    limit_deg: float = 20.0  # Table 7-1 deflection limit
    rate_deg_s: float = 200.0  # Table 7-1 slew rate limit


@dataclass(frozen=True)
class EntryParams:
    """Initial state of the run, section 7 [D]: 300 kft, 12,500 ft/s, gamma -15 deg,
    roll, angle of attack and sideslip all zero."""

    h_ft: float = 300_000.0  # section 7
    v_fps: float = 12_500.0  # section 7
    gamma_deg: float = -15.0  # section 7
    heading_deg: float = 90.0  # [C] east along the equator: the local NED frame is never polar
    inner_on_h_ft: float = 250_000.0  # section 7: inner loop activated at 250 kft
    outer_on_h_ft: float = 125_000.0  # section 7: outer loop and guidance at 125 kft
    level_h_ft: float = 80_000.0  # section 7: commanded altitude


@dataclass(frozen=True)
class SensorScales:
    """LSB of every INS/IMU/air-data output (the raw integer is round(value / LSB)) [C].

    Chosen so that each quantisation is far below what the loops resolve: rate 2^-12 rad/s
    (0.014 deg/s), body velocity 2^-6 ft/s, direction cosines 2^-14, altitude 0.5 ft, vertical
    speed 2^-4 ft/s, dynamic pressure 2^-3 psf, heading 2^-16 turn (0.0055 deg). Ranges: the
    integers are signed 32 bit, the heading 16 bit unsigned (wrapped).
    """

    rate_rad_s: float = 2.0**-12
    vel_fps: float = 2.0**-6
    dcm: float = 2.0**-14
    h_ft: float = 0.5
    hdot_fps: float = 2.0**-4
    qbar_psf: float = 2.0**-3
    heading_rad: float = 2.0 * math.pi / 65536.0   #: BAM16: the heading wraps at 2 pi


@dataclass(frozen=True)
class SensorNoise:
    """1-sigma white noise of each output when noise is on (seeded) [C]: navigation-grade INS
    orders of magnitude (0.01 deg/s gyro, 0.1 ft/s velocity, 1e-4 attitude, 2 ft altitude,
    0.5 % dynamic pressure)."""

    rate_rad_s: float = math.radians(0.01)
    vel_fps: float = 0.1
    dcm: float = 1e-4
    h_ft: float = 2.0
    hdot_fps: float = 0.2
    qbar_frac: float = 0.005


GEOMETRY = Geometry()
MASS = MassProperties()
SHIELDING = ShieldingParams()
ACTUATOR = ActuatorParams()
ENTRY = EntryParams()
SENSOR_SCALES = SensorScales()
SENSOR_NOISE = SensorNoise()

#: Plant integration step, s [C]: RK4 at 1 ms (notes section 3: 5 substeps per 5 ms tick);
#: the 20 Hz actuator gives wn dt = 0.126, the roll mode (Ixx = 40) far less.
DT_S = 0.001
