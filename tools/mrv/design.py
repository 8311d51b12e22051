"""Design-time generation of the seed 003 flight tables for ``hil design mrv [--check]``:
the trim and derivative tables of :mod:`tools.mrv.tables` (Tables 5-1/5-2 and the derived
fields, 50 fields on the 17 x 64 grid, per-field exponents) at the controller's CG, written in
the shared flight-image format (:func:`tools.design.codegen.render`: DESIGN, SOURCE, DIGEST)
with the names the flight laws read (FIELDS, I_<FIELD>, EXPONENTS, DATA, grid constants) and
the tables tool's CRC-32 CHECKSUM.

``DESIGN_PARAMS``: the fsw parameter the tables depend on, ``CTRL_CG`` (the controller's CG,
fraction of the length; section 7: 0.69 nominal; the off-nominal runs keep the 69 % tables).
"""

from __future__ import annotations

from tools.errors import UsageError

from tools.mrv import tables as T

DESIGN_PARAMS = ("CTRL_CG",)
DEFAULTS = {"CTRL_CG": 0.69}   # section 7/8: "the nominal vehicle ... 69% of vehicle length"


def coefficient_tables(cg_frac: float) -> dict:
    """The flight tables at ``cg_frac`` (ValueError/RuntimeError when refused, as tables.build)."""
    ts = T.build(cg_frac)
    out = {"TOOL_VERSION": T.TOOL_VERSION, "SOURCE_CG_FRAC_PPM": round(cg_frac * 1e6),
           "MACH": 8, "N_ALPHA_T": T.N_ALPHA_T, "N_PHI_A": T.N_PHI_A,
           "ALPHA_T_STEP_BAM16": 256, "PHI_A_STEP_BAM16": 1024, "FIELDS": T.FIELDS}
    for k, f in enumerate(T.FIELDS):
        out[f"I_{f.upper()}"] = k
    out["EXPONENTS"] = tuple(ts.exponents[f] for f in T.FIELDS)
    out["DATA"] = tuple(ts.ints[f] for f in T.FIELDS)
    out["CHECKSUM"] = T.checksum(ts)
    return out


def generate(design: dict | None = None) -> str:
    """The text of ``fsw/apps/mrv/coefficients.py`` for ``design`` (default: CTRL_CG 0.69)."""
    from tools.design.codegen import render, tool_version

    d = dict(DEFAULTS) if design is None else {k: float(design[k]) for k in DESIGN_PARAMS}
    try:
        tables = coefficient_tables(d["CTRL_CG"])
    except (ValueError, RuntimeError) as exc:   # no trim at this CG: the tables cannot be built
        raise UsageError(f"control.cg_frac={d['CTRL_CG']:g}: no flight tables at this CG ({exc})") from None
    source = {"aero": f"plant_sim.mrv.aero analytic model at Mach 8, CG {d['CTRL_CG']:g}, no damping",
              "grid": "aT 0..22.5 deg every 1.40625 deg (17), phia every 5.625 deg (64, periodic)",
              "tools": f"tools.mrv.tables v{T.TOOL_VERSION} and tools.design of {tool_version()}"}
    return render("Trim aero tables of the seed 003 controller (Tables 5-1, 5-2 and derived fields).",
                  "hil design mrv", d, source, tables)
