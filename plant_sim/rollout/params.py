"""The one parameter file of the seed 001 landing roll-out plant: vehicle and brakes.

SI units throughout (m, kg, s, N, rad). Every number carries its source: Table 1.1 (aircraft),
Table 4.4 (wheels), section 3.1 (the linearized heading transfer functions the controllers
invert), chapter 5 (test campaign), or a textbook / a stated reasoning. The values the thesis
leaves out (yaw inertia, tyre stiffnesses, lateral aerodynamic derivatives) were chosen by
calibrating the linearized model against the section 3.1 transfer functions: see
:mod:`plant_sim.rollout.linearize` and the module docstring there for the achieved match.

The brake's parameters (Table 4.3, and the values reconstructed from the printed GvGp of
section 2.3.3) are :class:`BrakeParams` at the end of this file; the model that uses them is
:mod:`plant_sim.rollout.brake`.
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


#: 1 kcal/(kg K) in J/(kg K): the unit we read Table 4.3's specific heat in (see ``cp``)
KCAL_PER_KG_K = 4186.8


@dataclass(frozen=True)
class BrakeParams:
    """Every value of Table 4.3 plus the values the thesis leaves out (each with its source).

    Pressures are in Pa, lengths in m, temperatures in deg C.
    """

    # --- Table 4.3, as printed unless said otherwise ------------------------------------
    cd: float = 0.6                      # Cd_servo, orifice discharge coefficient (Table 4.3)
    xv_max_m: float = 0.5e-3             # spool travel, +-0.5 mm (Table 4.3)
    t_lim_c: float = 800.0               # maximum brake temperature (Table 4.3): fade starts here
    t_amb_c: float = 30.0                # room temperature (Table 4.3): initial disk temperature
    rho_steel_kg_m3: float = 7800.0      # disk steel density (Table 4.3)
    # Table 4.3 prints "Cp 0.13 J/(Kg K)": steel is 460-550 J/(kg K), so 0.13 J/(kg K) is a unit
    # slip by a factor ~4000. 0.13 is exactly right in kcal/(kg K) (= cal/(g K) = BTU/(lb F)):
    # 0.13 * 4186.8 = 544 J/(kg K), the specific heat of carbon steel at ~300-400 C, the
    # working range of a brake heat sink. With 0.13 J/(kg K) one stop would heat the disks by
    # millions of kelvin.
    cp_j_kg_k: float = 0.13 * KCAL_PER_KG_K
    friction: float = 0.35               # disk friction coefficient f (Table 4.3)
    bd_max_m: float = 8e-3               # thickness of one disk, "Bd_max" (Table 4.3)
    r_ext_m: float = 0.15                # disk outer radius Rext (Table 4.3)
    r_int_m: float = 0.08                # disk inner radius Rint (Table 4.3)
    n_braking_wheels: int = 2            # Nr, braking wheels (Table 4.3): one brake each
    e_disk_pa: float = 2e8               # equivalent Young modulus of the disk stack (Table 4.3)
    n_pistons: int = 4                   # Np (Table 4.3)
    r_piston_m: float = 0.01             # piston radius (Table 4.3)
    m_piston_kg: float = 1.0             # mp, mass of one piston (Table 4.3)
    xa_max_m: float = 6e-3               # piston travel (Table 4.3)
    p_ztp_pa: float = 15e5               # zero-torque pressure 15 bar (Table 4.3)
    torque_max_nm: float = 4000.0        # maximum torque (Table 4.3)
    # Table 4.3 prints "Psmax 21 bar". Section 2.3.3 gives the 12-bit transducer resolution
    # (Ps_max - Pr)/2^12 = 0.05 bar, so Ps - Pr = 204.8 bar and Ps = 210 bar with Pr = 5 bar
    # (3000 psi, the usual aircraft system pressure). The torques agree: the 2.3.1 equilibrium
    # (1871 N m) needs P_a = 105 bar, and 210 bar gives 4067 N m, the 4000 N m maximum of
    # Table 4.3. "21 bar" is the step of Figure 2.13 (2200 -> 2650 N m is 21 bar * Np Ap L_dT
    # = 438 N m). A 21 bar supply could not brake at all above 1 bar over P_ztp.
    p_supply_pa: float = 210e5
    p_supply_printed_pa: float = 21e5    # the printed value, kept for the record, never used
    p_return_pa: float = 5e5             # return pressure 5 bar (Table 4.3, as printed)

    # --- values the thesis leaves out (fitted to the printed G_v G_p, sec 2.3.3) ----------
    # G_v G_p = 2.5075e19 (s^2+5000s+1.582e8)/((s+137.9)(s^2+527.8s+1.421e5)(s^2+5082s+2.524e8))
    n_disks: int = 2                     # Nd in L_dT and K_d: the Figure 2.13 step (21 bar ->
    #                                      ~440 N m) and Tmax = 4000 N m at Ps both need Nd = 2;
    #                                      K_d/Np = 1.5806e8 then fills the 1.582e8 of the numerator
    omega_v_rad_s: float = 2 * math.pi * 60.0  # servo-valve: s^2 + 527.8 s + 1.421e5 -> 377 rad/s
    zeta_v: float = 0.70                 # ... and 527.8 / (2 * 377) = 0.700
    c_damp_n_s_m: float = 5000.0         # C per piston: numerator C/mp = 5000
    k_spring_n_m: float = 1.46e5         # Ksa per piston: numerator k/mp = 1.582e8 minus K_d/Np
    #                                      leaves 1.4e5 +- 0.5e5 (4 printed digits); 1.46e5 puts the
    #                                      oil-column term A_p beta/(x_eq mp) = 9.38e7 of Delta(s)
    #                                      at beta = 1e9 (x_ztp = P_ztp A_p / Ksa = 3.23 mm)
    beta_pa: float = 1.0e9               # oil bulk modulus with entrained air, 1 GPa (mineral
    #                                      oil 1.4-1.6 GPa pure); fixes the s^1 term of Delta(s)
    rho_oil_kg_m3: float = 850.0         # MIL-H-5606 density; only w/sqrt(rho) matters
    w_m: float = 4.0e-3                  # orifice area gradient: K_v beta / V = 2.5075e19 / w_v^2
    r_cover_m: float = 2.55e-5           # negative cover: K_c beta / V = 219.9 (s^2 term of Delta)
    x_dead_m: float = 1e-4               # unswept chamber volume as piston travel: V = Np Ap (x_a
    #                                      + 0.1 mm) = 0.13 cm^3 at x_a = 0, so eq 2.1 never divides
    #                                      by zero; small so beta stays a round 1 GPa
    dp_lam_pa: float = 1e4               # laminar transition of the orifice law, 0.1 bar
    fade_span_c: float = 200.0           # friction fades linearly above T_lim over 200 C ...
    fade_min: float = 0.5                # ... down to half of f, then stays there (assumption)
    h_max_s: float = 1e-4                # integration sub-step bound (the thesis' 1e-4 s)

    # --- derived geometry ------------------------------------------------------------------
    @property
    def a_piston_m2(self) -> float:
        """Area of one piston, m^2."""
        return math.pi * self.r_piston_m ** 2

    @property
    def a_disk_m2(self) -> float:
        """Friction annulus area, m^2."""
        return math.pi * (self.r_ext_m ** 2 - self.r_int_m ** 2)

    @property
    def kd_n_m(self) -> float:
        """Disk-stack stiffness K_d = E A_disk / (Nd Bd_max): Nd disks in series, N/m."""
        return self.e_disk_pa * self.a_disk_m2 / (self.n_disks * self.bd_max_m)

    @property
    def x_ztp_m(self) -> float:
        """Piston travel at which the disks are reached: Ksa x_ztp = P_ztp A_p (no preload), m."""
        return self.p_ztp_pa * self.a_piston_m2 / self.k_spring_n_m

    @property
    def mean_radius_m(self) -> float:
        """Mean friction radius (2/3)(Rext^3 - Rint^3)/(Rext^2 - Rint^2), m."""
        return (2.0 / 3.0) * (self.r_ext_m ** 3 - self.r_int_m ** 3) / (
            self.r_ext_m ** 2 - self.r_int_m ** 2)

    @property
    def ldt_m(self) -> float:
        """L_dT = T / F_d = (4/3)(Rext^3-Rint^3)/(Rext^2-Rint^2) Nd f (sec 2.3.1), m."""
        return 2.0 * self.mean_radius_m * self.n_disks * self.friction

    @property
    def pressure_per_torque_pa_per_nm(self) -> float:
        """Slope of the static torque -> pressure map (1 + Ksa Np/K_d)/(L_dT Np A_p), Pa/(N m).

        With ``zero_torque_pressure_pa`` this is the constant pair the flight software's
        torque-demand -> pressure-demand map needs (fsw cannot import this module).
        """
        return (1.0 + self.k_spring_n_m * self.n_pistons / self.kd_n_m) / (
            self.ldt_m * self.n_pistons * self.a_piston_m2)

    @property
    def zero_torque_pressure_pa(self) -> float:
        """Intercept of the static map: pressure at which the pistons reach the disks, Pa."""
        return self.k_spring_n_m * self.x_ztp_m / self.a_piston_m2

    @property
    def heat_capacity_j_k(self) -> float:
        """Heat sink: Nd steel disks of the annulus area and Bd_max thickness, J/K."""
        return (self.rho_steel_kg_m3 * self.a_disk_m2 * self.bd_max_m * self.n_disks
                * self.cp_j_kg_k)
