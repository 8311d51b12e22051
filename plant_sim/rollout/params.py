"""The one parameter file of the seed 001 landing roll-out vehicle (everything but the brake).

SI units throughout (m, kg, s, N, rad). Every number carries its source: Table 1.1 (aircraft),
Table 4.4 (wheels), section 3.1 (the linearized heading transfer functions the controllers
invert), chapter 5 (test campaign), or a textbook / a stated reasoning. The values the thesis
leaves out (yaw inertia, tyre stiffnesses, lateral aerodynamic derivatives) were chosen by
calibrating the linearized model against the section 3.1 transfer functions: see
:mod:`plant_sim.rollout.linearize` and the module docstring there for the achieved match.

The brake's own parameters (Table 4.3, eqs 2.1-2.7) live in :mod:`plant_sim.rollout.brake`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

G0 = 9.80665  # m/s^2, standard gravity
RHO_SL = 1.225  # kg/m^3, ISA sea-level air density (runway at sea level assumed)
FT = 0.3048  # m per ft


@dataclass(frozen=True)
class VehicleParams:
    """Rigid aircraft, gear, tyres, aerodynamics and actuators of the roll-out plant (SI)."""

    # --- Aircraft, Table 1.1 -------------------------------------------------------------
    mass_kg: float = 4536.0  # Table 1.1 m_ac
    span_m: float = 10.4  # Table 1.1 b
    area_m2: float = 21.5  # Table 1.1 S
    chord_m: float = 2.14  # Table 1.1 c-bar
    track_m: float = 4.93  # Table 1.1 l_gear, main gear width (wheel to wheel)
    main_x_m: float = -0.74  # Table 1.1 b_M, main gear 0.74 m behind the CG
    nose_x_m: float = 4.19  # Table 1.1 b_N, nose gear 4.19 m ahead of the CG
    cg_height_m: float = 1.0  # Table 1.1 h_0, CG above the runway, struts fully extended
    # Inertias: not in the thesis. Ixx, Iyy from Roskam, Airplane Design Part V, non-dimensional
    # radii of gyration of business jets (Rx = 0.30 of the span, Ry = 0.30 of a 13 m length):
    # I = m (b R / 2)^2. Izz: calibrated against section 3.1 (linearize.py); Roskam's
    # Rz = 0.44 gives about 3.0e4 kg m^2 for comparison.
    ixx_kgm2: float = 11000.0  # Roskam Part V, R_x = 0.30
    iyy_kgm2: float = 17000.0  # Roskam Part V, R_y = 0.30 (fuselage length ~13 m)
    izz_kgm2: float = 79700.0  # section 3.1 calibration (linearize.py); Roskam R_z=0.44: 3.0e4

    # --- Shock absorbers (oleo struts), linear spring-damper; not in the thesis -------------
    # Static loads: the mains take 85 % of the weight (section 2.3.1, also 4.19/4.93 from the
    # gear geometry), the nose 15 %. Stiffness for a static stroke of 0.10 m under the full
    # weight; damping for a heave damping ratio near 0.5 (Currey, Aircraft Landing Gear
    # Design: typical oleo damping; no-bounce roll-out).
    k_main_n_m: float = 189000.0  # 0.425 W / 0.10 m (each main strut)
    c_main_ns_m: float = 19000.0  # heave zeta ~0.5 with the nose strut (each main strut)
    k_nose_n_m: float = 67000.0  # 0.15 W / 0.10 m
    c_nose_ns_m: float = 6700.0  # same damping-to-stiffness ratio as the mains
    tyre_kz_main_n_m: float = 1.0e6  # tyre vertical stiffness: 19 kN -> 19 mm crush S_m
    tyre_kz_nose_n_m: float = 0.5e6  # 6.7 kN -> 13 mm crush S_n

    # --- Wheels, Table 4.4 ------------------------------------------------------------------
    wheel_radius_m: float = 0.275  # Table 4.4 R_r (unloaded)
    wheel_inertia_kgm2: float = 20.0  # Table 4.4 I_w (mains and nose, as printed)
    nose_c_wn_kgm2_s: float = 80.0  # Table 4.4 C_wn (used in the nose-wheel lag, gear.py)

    # --- Tyres (Dugoff), not in the thesis ------------------------------------------------
    # Longitudinal stiffness per unit slip ratio: about 10 times the static load (Pacejka,
    # Tire and Vehicle Dynamics, ch. 1: C_Fk / F_z ~ 10-20 for car tyres; aircraft tyres are
    # at the low end, Smiley & Horne NASA TR R-64). Cornering stiffnesses: section 3.1 calib.
    cx_main_n: float = 2.0e5  # ~10.5 F_z,static (each main tyre)
    cy_main_n_rad: float = 6.31e4  # section 3.1 calibration (each main tyre): 5.3 F_z / rad
    cx_nose_n: float = 7.0e4  # ~10.5 F_z,static
    cy_nose_n_rad: float = 2.35e4  # section 3.1 calibration: 5.4 F_z / rad at 50 m/s
    rolling_resistance: float = 0.02  # Raymer, Aircraft Design, table 17.1: concrete 0.02
    v_eps_mps: float = 0.5  # speed floor in the slip definitions (run stops at 1 m/s)

    # --- Aerodynamics, constant coefficients (chapter 4 hypothesis) --------------------------
    cl: float = 0.5  # ground attitude, landing flaps (Raymer 17.8: CL_ground ~0.3-0.6)
    cd: float = 0.05  # gives ~1.6 kN at 50 m/s = 2 x ~800 N per engine of Figure 5.1
    cm0: float = 0.0  # pitch trim taken at zero (ground loads set the attitude)
    cm_q: float = -15.0  # pitch damping, per rad (q c / 2V); Roskam Learjet 24 value ~ -13
    cy_beta: float = -0.377  # per rad; section 3.1 calibration (Roskam Part VI: -0.3 .. -0.8)
    cn_beta: float = 0.142  # per rad; section 3.1 calibration (Learjet 24, Roskam: 0.127)
    cl_beta: float = -0.10  # per rad; Roskam business jets
    cl_p: float = -0.45  # per rad (p b / 2V)
    cn_r: float = -0.121  # per rad (r b / 2V); section 3.1 calibration (Roskam: -0.1 .. -0.2)
    cy_dr: float = 0.0968  # per rad rudder, side force to +y for delta_r > 0 (TE left); 3.1 calib.
    cn_dr: float = -0.0646  # per rad (< 0: delta_r > 0 yaws the nose left); 3.1 calibration

    # --- Actuators --------------------------------------------------------------------------
    # Nose-wheel steering: H_steer = 2700/((s+20)(s+135)) (section 3.1), rate limit and
    # saturation from Figure 4.18: a rate-limited triangle of +-5 deg at 0.64 Hz needs
    # 4 * 5 * 0.64 = 12.8 deg/s; the saturation is put just above the triangle's peaks.
    steer_rate_rad_s: float = math.radians(13.0)  # Figure 4.18 sawtooth slope
    steer_max_rad: float = math.radians(6.0)  # Figure 4.18 peaks ~5 deg, saturation above
    # Rudder: first order 25 rad/s (the "first order with bandwidth 25 rad/s" of section 3.1's
    # old actuator; the thesis says the rudder actuator was unchanged). Figure 4.19: triangle
    # of ~27 deg at 0.64 Hz -> 4 * 27 * 0.64 = 69 deg/s, peaks within +-30 deg.
    rudder_bw_rad_s: float = 25.0  # section 3.1
    rudder_rate_rad_s: float = math.radians(70.0)  # Figure 4.19 sawtooth slope
    rudder_max_rad: float = math.radians(30.0)  # Figure 4.19

    # --- Gust, chapter 5 (CS-23.341) ----------------------------------------------------------
    gust_ude_mps: float = 50.0 * FT  # chapter 5: U_de = 50 ft/s
    gust_length_chords: float = 25.0  # CS-23.341: wavelength 25 c-bar

    def weight_n(self) -> float:
        """Aircraft weight, N."""
        return self.mass_kg * G0

    def dynamic_pressure(self, v_mps: float) -> float:
        """Sea-level dynamic pressure at airspeed v, Pa."""
        return 0.5 * RHO_SL * v_mps * v_mps


DEFAULT = VehicleParams()
