"""Design-time trim tables of the seed 003 controller (Tables 5-1 and 5-2), generated from the
analytic aero model and written as integer literals into ``fsw/apps/mrv/coefficients.py``.

Usage: ``python -m tools.mrv.tables [--cg 0.69] [--check] --out PATH`` (the checked-in flight
file ``fsw/apps/mrv/coefficients.py`` is written by ``hil design mrv``, :mod:`tools.mrv.design`,
in the shared flight-image format with the same integers; ``--check``: exit 1
if the file differs from what the model gives, write nothing; exit 2 when no table can be
made: a node without trim, as at 70 % beyond aT ~ 19 deg where the elevons' piston-theory
moment peaks below the airframe's, or an ill-conditioned N).

Grid (design notes section 2 [C]): total angle of attack aT = 0 .. 22.5 deg in 1.40625 deg
steps (17 rows; 256 BAM16 counts), aerodynamic roll phia = 0 .. 354.375 deg in 5.625 deg steps
(64 columns, periodic; 1024 BAM16 counts). Row-major: index = i_aT * 64 + i_phia.

Fields (all at the controller's CG, static model at Mach 8, no damping, no model errors):

* Table 5-1 (9): ``aoatk_ref = atan2(w, u)`` and ``aosds_ref = atan2(v, u)`` of the node
  (rad), the trim elevon modes ``daatk_ref, dasds_ref, ddatk_ref, ddsds_ref`` (rad; exact
  nonlinear trim with ``ddatk = ddsds``, :mod:`plant_sim.mrv.trim`) and the body force
  coefficients there, ``cfbx_ref, cfby_ref, cfbz_ref``.
* Table 5-2 (30): ``cfb{x,y,z}_{aoatk,aosds,daatk,dasds,ddatk,ddsds}`` (per rad, the other
  five variables held at the node's values) and ``cmb{x,y,z}_{daatk,dasds,ddatk,ddsds}`` (per
  rad), by central differences (step 1e-6 rad). Modes (5-3): ``daatk = (d_r + d_l)/2``,
  ``dasds = (d_t + d_b)/2``, ``ddatk = d_r - d_l``, ``ddsds = d_t - d_b``.
* Derived for the flight code (11): the control matrix of (5-6) per unit ``qbar S L``,
  ``g_a = [[cmbx_ddatk + cmbx_ddsds, cmbx_daatk, cmbx_dasds], [cmby ...], [cmbz ...]]``, split
  as ``g_a = N D`` with ``D = diag(g_a)``: the off-diagonals ``n_xy .. n_zy`` of
  ``N = g_a D^-1`` (``n_ij = g_ij / g_jj``), the reciprocals ``rg_x, rg_y, rg_z = 1 / g_ii``
  (per rad), and the guidance's ``rcfbz_aoatk = 1 / cfbz_aoatk``, ``rcfby_aosds = 1 /
  cfby_aosds`` (rad). The tool refuses tables with ``|1 - det N| > 0.25`` anywhere (notes
  section 3: the flight 3x3 inverse's conditioning guard).

Quantisation: field f is stored as ``q = round(value x 2^e_f)`` with the per-field exponent
``e_f`` chosen so that ``2^22 <= max|q| < 2^23`` (24-bit signed values in int32 words, eight
bits of headroom for the flight code's interpolation products); LSB = 2^-e_f. Checksum:
CRC-32 of the canonical text of (fields, exponents, grid, data).
"""

from __future__ import annotations

import argparse
import math
import sys
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from plant_sim.mrv.aero import AeroModel
from plant_sim.mrv.params import MACH_REF
from plant_sim.mrv.trim import trim

TOOL_VERSION = "1"
#: Table grid (design notes section 2).
ALPHA_T_STEP_DEG = 1.40625
N_ALPHA_T = 17
PHI_A_STEP_DEG = 5.625
N_PHI_A = 64
#: Stored magnitudes: 2^22 <= max|q| < 2^23.
MAG_BITS = 23
#: Central-difference step of the derivatives, rad.
FD_STEP = 1e-6
#: Design-time conditioning guard on N (notes section 3).
DET_N_TOLERANCE = 0.25

MODES = ("daatk", "dasds", "ddatk", "ddsds")
ANGLES = ("aoatk", "aosds")
TABLE_5_1 = ("aoatk_ref", "aosds_ref", "daatk_ref", "dasds_ref", "ddatk_ref", "ddsds_ref",
             "cfbx_ref", "cfby_ref", "cfbz_ref")
TABLE_5_2 = tuple(f"cfb{a}_{v}" for a in "xyz" for v in ANGLES + MODES) + tuple(
    f"cmb{a}_{m}" for a in "xyz" for m in MODES)
DERIVED = ("n_xy", "n_xz", "n_yx", "n_yz", "n_zx", "n_zy", "rg_x", "rg_y", "rg_z",
           "rcfbz_aoatk", "rcfby_aosds")
FIELDS = TABLE_5_1 + TABLE_5_2 + DERIVED



def alpha_t_nodes_rad() -> np.ndarray:
    """The 17 total-angle-of-attack nodes, rad."""
    return np.radians(ALPHA_T_STEP_DEG * np.arange(N_ALPHA_T))


def phi_a_nodes_rad() -> np.ndarray:
    """The 64 aerodynamic-roll nodes, rad (periodic: node 64 is node 0)."""
    return np.radians(PHI_A_STEP_DEG * np.arange(N_PHI_A))


def modes_to_deflections(daatk: float, dasds: float, ddatk: float, ddsds: float):
    """Elevon angles (right, left, top, bottom) of the four modes (5-3 inverted)."""
    return (daatk + 0.5 * ddatk, daatk - 0.5 * ddatk, dasds + 0.5 * ddsds, dasds - 0.5 * ddsds)


def body_coefficients(model: AeroModel, aoatk: float, aosds: float, modes) -> tuple:
    """Static (cx, cy, cz, cl, cm, cn) at the cruciform angles (rad) and elevon modes (rad)."""
    u, v, w = 1.0, math.tan(aosds), math.tan(aoatk)
    return model.coefficients(u, v, w, 0.0, 0.0, 0.0, *modes_to_deflections(*modes))


def node_fields(model: AeroModel, alpha_t: float, phi_a: float) -> dict[str, float]:
    """All :data:`FIELDS` at one flow condition (rad), in physical units (rad, per rad)."""
    dx, dy, dz = trim(model, alpha_t, phi_a)
    aoatk = math.atan(math.tan(alpha_t) * math.cos(phi_a))
    aosds = math.atan(math.tan(alpha_t) * math.sin(phi_a))
    ref = [aoatk, aosds, dy, dz, dx, dx]  # the six variables: angles then modes
    names = ANGLES + MODES
    out = {"aoatk_ref": aoatk, "aosds_ref": aosds, "daatk_ref": dy, "dasds_ref": dz,
           "ddatk_ref": dx, "ddsds_ref": dx}
    c_ref = body_coefficients(model, ref[0], ref[1], ref[2:])
    for k, axis in enumerate("xyz"):
        out[f"cfb{axis}_ref"] = c_ref[k]
    for j, name in enumerate(names):
        up, dn = list(ref), list(ref)
        up[j] += FD_STEP
        dn[j] -= FD_STEP
        cp = body_coefficients(model, up[0], up[1], up[2:])
        cm = body_coefficients(model, dn[0], dn[1], dn[2:])
        d = [(a - b) / (2.0 * FD_STEP) for a, b in zip(cp, cm)]
        for k, axis in enumerate("xyz"):
            out[f"cfb{axis}_{name}"] = d[k]
            if name in MODES:
                out[f"cmb{axis}_{name}"] = d[3 + k]
    g = control_matrix(out)
    for i, a in enumerate("xyz"):
        for j, b in enumerate("xyz"):
            if i != j:
                out[f"n_{a}{b}"] = g[i][j] / g[j][j]
        out[f"rg_{a}"] = 1.0 / g[i][i]
    out["rcfbz_aoatk"] = 1.0 / out["cfbz_aoatk"]
    out["rcfby_aosds"] = 1.0 / out["cfby_aosds"]
    return out


def control_matrix(f: dict[str, float]) -> list[list[float]]:
    """g_a of (5-6) per unit qbar S L (rows: roll, pitch, yaw moment; columns: dx, dy, dz)."""
    return [[f[f"cmb{a}_ddatk"] + f[f"cmb{a}_ddsds"], f[f"cmb{a}_daatk"], f[f"cmb{a}_dasds"]]
            for a in "xyz"]


def n_matrix(f: dict[str, float]) -> np.ndarray:
    """N = g_a diag(g_a)^-1 (unit diagonal)."""
    g = np.array(control_matrix(f))
    return g / np.diag(g)[None, :]


@dataclass(frozen=True)
class TableSet:
    """The generated tables: float values, exponents and integers per field."""

    cg_frac: float
    values: dict[str, np.ndarray]  # field -> (17, 64) float
    exponents: dict[str, int]
    ints: dict[str, tuple[int, ...]]  # field -> 1088 ints, row-major

    def dequantised(self, field: str) -> np.ndarray:
        """The stored integers of ``field`` back in physical units, shape (17, 64)."""
        q = np.array(self.ints[field], dtype=float).reshape(N_ALPHA_T, N_PHI_A)
        return q * 2.0 ** -self.exponents[field]

    def lsb(self, field: str) -> float:
        """Physical value of one count of ``field``."""
        return 2.0 ** -self.exponents[field]


def exponent_for(max_abs: float) -> int:
    """e with 2^(MAG_BITS-1) <= max_abs 2^e < 2^MAG_BITS (0 for an all-zero field)."""
    if max_abs == 0.0:
        return 0
    e = MAG_BITS - 1 - math.floor(math.log2(max_abs))
    while round(max_abs * 2.0**e) >= 2**MAG_BITS:
        e -= 1
    return e


def grid_values(model: AeroModel, alphas, phis) -> dict[str, np.ndarray]:
    """Every field at every (alpha_t, phi_a) pair of the two node lists (rad)."""
    values = {f: np.zeros((len(alphas), len(phis))) for f in FIELDS}
    for i, a in enumerate(alphas):
        for j, p in enumerate(phis):
            node = node_fields(model, float(a), float(p))
            for f in FIELDS:
                values[f][i, j] = node[f]
    return values


def build(cg_frac: float = 0.69) -> TableSet:
    """Generate the tables at the controller's CG; ValueError if N is ill-conditioned."""
    model = AeroModel(cg_frac=cg_frac, mach=MACH_REF, damping=False)
    values = grid_values(model, alpha_t_nodes_rad(), phi_a_nodes_rad())
    worst = 0.0
    for i in range(N_ALPHA_T):
        for j in range(N_PHI_A):
            node = {f: values[f][i, j] for f in FIELDS}
            worst = max(worst, abs(1.0 - float(np.linalg.det(n_matrix(node)))))
    if worst > DET_N_TOLERANCE:
        raise ValueError(f"|1 - det N| reaches {worst:.3f} > {DET_N_TOLERANCE}: tables refused")
    exponents = {f: exponent_for(float(np.max(np.abs(values[f])))) for f in FIELDS}
    ints = {f: tuple(int(round(v * 2.0 ** exponents[f])) for v in values[f].ravel())
            for f in FIELDS}
    return TableSet(cg_frac, values, exponents, ints)


def checksum(ts: TableSet) -> int:
    """CRC-32 of the canonical text of (fields, exponents, grid, data)."""
    text = repr((FIELDS, tuple(ts.exponents[f] for f in FIELDS), N_ALPHA_T, N_PHI_A,
                 tuple(ts.ints[f] for f in FIELDS)))
    return zlib.crc32(text.encode("ascii"))


def render(ts: TableSet) -> str:
    """Text of ``fsw/apps/mrv/coefficients.py`` (plain integer literals)."""
    cg_ppm = round(ts.cg_frac * 1e6)
    lines = [
        '"""Trim aero tables of the seed 003 controller (Tables 5-1, 5-2 and derived fields).',
        "",
        f"Generated by ``python -m tools.mrv.tables --cg {ts.cg_frac:g}`` (tool version "
        f"{TOOL_VERSION}); do not edit.",
        "Source: the analytic aero model of ``plant_sim.mrv.aero`` at Mach 8, CG at "
        f"{ts.cg_frac:g} of the length.",
        "Grid: alpha_t row i at i x 256 BAM16 (1.40625 deg), i = 0..16; phi_a column j at",
        "j x 1024 BAM16 (5.625 deg), j = 0..63, periodic. DATA[k][i * 64 + j] x 2**-EXPONENTS[k]",
        "is field FIELDS[k] in rad, per rad or dimensionless (see tools/mrv/tables.py).",
        '"""',
        "",
        f'TOOL_VERSION = "{TOOL_VERSION}"',
        f"SOURCE_CG_FRAC_PPM = {cg_ppm}",
        f"MACH = {round(MACH_REF)}",
        f"N_ALPHA_T = {N_ALPHA_T}",
        f"N_PHI_A = {N_PHI_A}",
        "ALPHA_T_STEP_BAM16 = 256",
        "PHI_A_STEP_BAM16 = 1024",
        "FIELDS = (",
    ]
    lines += [f'    "{f}",' for f in FIELDS]
    lines.append(")")
    for k, f in enumerate(FIELDS):
        lines.append(f"I_{f.upper()} = {k}")
    lines.append("EXPONENTS = (" + ", ".join(str(ts.exponents[f]) for f in FIELDS) + ")")
    lines.append("DATA = (")
    for f in FIELDS:
        lines.append(f"    (  # {f}")
        q = ts.ints[f]
        for start in range(0, len(q), 8):
            lines.append("        " + ", ".join(str(v) for v in q[start:start + 8]) + ",")
        lines.append("    ),")
    lines.append(")")
    lines.append(f"CHECKSUM = 0x{checksum(ts):08x}")
    return "\n".join(lines) + "\n"


def bilinear(table: np.ndarray, alpha_t: float, phi_a: float) -> float:
    """Float bilinear interpolation of a (17, 64) table at (rad), phi_a periodic, alpha_t
    clamped to the grid."""
    x = min(max(math.degrees(alpha_t) / ALPHA_T_STEP_DEG, 0.0), N_ALPHA_T - 1.0)
    y = (math.degrees(phi_a) / PHI_A_STEP_DEG) % N_PHI_A
    i = min(int(x), N_ALPHA_T - 2)
    j = int(y) % N_PHI_A
    fx, fy = x - i, y - int(y)
    j1 = (j + 1) % N_PHI_A
    return float((1 - fx) * ((1 - fy) * table[i, j] + fy * table[i, j1])
                 + fx * ((1 - fy) * table[i + 1, j] + fy * table[i + 1, j1]))


def cell_centres_rad() -> tuple[np.ndarray, np.ndarray]:
    """The 16 x 64 cell centres (alpha_t, phi_a), rad: where bilinear error is largest."""
    return alpha_t_nodes_rad()[:-1] + math.radians(ALPHA_T_STEP_DEG / 2), \
        phi_a_nodes_rad() + math.radians(PHI_A_STEP_DEG / 2)


@dataclass(frozen=True)
class InterpError:
    """Largest |bilinear(stored tables) - model| of one field over the cell centres."""

    max_abs: float  # physical units of the field
    max_lsb: float  # in counts of the field
    alpha_t_deg: float  # where
    phi_a_deg: float


def interpolation_errors(ts: TableSet, max_alpha_t_deg: float = 22.5) -> dict[str, InterpError]:
    """Per field, the interpolation error at the cell centres with alpha_t below
    ``max_alpha_t_deg``: the stored (dequantised) tables interpolated against the model
    evaluated at the centre (trim solved there)."""
    model = AeroModel(cg_frac=ts.cg_frac, mach=MACH_REF, damping=False)
    alphas, phis = cell_centres_rad()
    alphas = alphas[alphas <= math.radians(max_alpha_t_deg)]
    exact = grid_values(model, alphas, phis)
    out = {}
    for f in FIELDS:
        table = ts.dequantised(f)
        err = np.array([[bilinear(table, a, p) - exact[f][i, j] for j, p in enumerate(phis)]
                        for i, a in enumerate(alphas)])
        i, j = np.unravel_index(int(np.argmax(np.abs(err))), err.shape)
        e = float(abs(err[i, j]))
        out[f] = InterpError(e, e / ts.lsb(f), math.degrees(alphas[i]), math.degrees(phis[j]))
    return out


def main(argv: list[str] | None = None) -> int:
    """Command line: generate (or ``--check``) the coefficient file."""
    ap = argparse.ArgumentParser(prog="python -m tools.mrv.tables", description=__doc__.split("\n")[0])
    ap.add_argument("--cg", type=float, default=0.69, help="controller CG, fraction of the length")
    ap.add_argument("--check", action="store_true", help="compare with the file, write nothing")
    ap.add_argument("--out", type=Path, required=True,
                    help="output file (the flight image's file is written by `hil design mrv`)")
    args = ap.parse_args(argv)
    try:
        text = render(build(args.cg))
    except (RuntimeError, ValueError) as exc:  # no trim at a node, or N ill-conditioned
        sys.stderr.write(f"tables for CG {args.cg:g} refused: {exc}\n")
        return 2
    if args.check:
        current = args.out.read_text() if args.out.exists() else ""
        if current != text:
            sys.stderr.write(f"{args.out}: differs from the model's tables (regenerate)\n")
            return 1
        return 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
