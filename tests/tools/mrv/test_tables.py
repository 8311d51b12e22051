"""Seed 003 trim tables: the checked-in coefficient file is what the model gives, the stored
integers reproduce the model at the nodes within their LSB (independent oracles), and the
interpolation error at the cell centres is what an independent interpolator gives."""

import importlib
import math

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator
from scipy.optimize import fsolve

from plant_sim.mrv.aero import AeroModel
from plant_sim.mrv.trim import deflections, moments
from tools.mrv import tables as T


@pytest.fixture(scope="module")
def ts():
    return T.build(0.69)


def test_checked_in_file_is_the_regenerated_tables(ts, tmp_path):
    # the flight image's file (hil design mrv, tools/mrv/design.py) carries these integers
    import fsw.apps.mrv.coefficients as checked_in
    assert checked_in.DATA == tuple(ts.ints[f] for f in T.FIELDS)
    assert checked_in.EXPONENTS == tuple(ts.exponents[f] for f in T.FIELDS)
    assert checked_in.CHECKSUM == T.checksum(ts)
    own = tmp_path / "own.py"
    assert T.main(["--out", str(own)]) == 0
    assert T.main(["--check", "--out", str(own)]) == 0
    assert own.read_text() == T.render(ts)
    # --check fails on a stale file and does not touch it
    stale = tmp_path / "coefficients.py"
    stale.write_text(T.render(ts).replace("CHECKSUM = 0x", "CHECKSUM = 0x1"))
    before = stale.read_text()
    assert T.main(["--check", "--out", str(stale)]) == 1
    assert stale.read_text() == before
    # a different controller CG gives a different file (the tables follow --cg)
    out = tmp_path / "c68.py"
    assert T.main(["--cg", "0.68", "--out", str(out)]) == 0
    assert "SOURCE_CG_FRAC_PPM = 680000" in out.read_text()
    # at 70 % there is no trim beyond ~19 deg (the elevon moment saturates): refused, exit 2
    assert T.main(["--cg", "0.70", "--out", str(tmp_path / "c70.py")]) == 2
    assert not (tmp_path / "c70.py").exists()


def test_coefficient_module_layout(ts):
    coeffs = importlib.import_module("fsw.apps.mrv.coefficients")
    assert coeffs.FIELDS == T.FIELDS and len(coeffs.FIELDS) == 50
    assert len(T.TABLE_5_1) == 9 and len(T.TABLE_5_2) == 30  # the document's 39 fields
    assert coeffs.N_ALPHA_T * coeffs.N_PHI_A == 1088
    # 1.40625 and 5.625 deg in BAM16 (65536 counts per turn)
    assert coeffs.ALPHA_T_STEP_BAM16 * 360 / 65536 == 1.40625
    assert coeffs.PHI_A_STEP_BAM16 * 360 / 65536 == 5.625
    assert coeffs.CHECKSUM == T.checksum(ts)
    assert coeffs.SOURCE_CG_FRAC_PPM == 690000
    for k, field in enumerate(coeffs.FIELDS):
        q = coeffs.DATA[k]
        assert getattr(coeffs, "I_" + field.upper()) == k
        assert len(q) == 1088 and all(type(v) is int for v in q)
        peak = max(abs(v) for v in q)
        assert peak < 2**23
        assert peak == 0 or peak >= 2**22  # each field uses its 24 bits


def _nodes(n, seed=5):
    rng = np.random.default_rng(seed)
    return [(int(i), int(j)) for i, j in zip(rng.integers(0, 17, n), rng.integers(0, 64, n))]


def test_reference_angles_and_trim_at_nodes_within_lsb(ts):
    # Table 5-1: aoatk/aosds from the closed form; trim deflections against scipy's fsolve
    # (a different root finder from the tool's Newton); both within 1 LSB of the stored value
    model = AeroModel(0.69)
    a_nodes, p_nodes = T.alpha_t_nodes_rad(), T.phi_a_nodes_rad()
    for i, j in _nodes(40):
        a, p = a_nodes[i], p_nodes[j]
        k = i * 64 + j

        def stored(f):
            return ts.ints[f][k] * ts.lsb(f)

        assert abs(stored("aoatk_ref") - math.atan(math.tan(a) * math.cos(p))) <= ts.lsb("aoatk_ref")
        assert abs(stored("aosds_ref") - math.atan(math.tan(a) * math.sin(p))) <= ts.lsb("aosds_ref")
        u = fsolve(lambda x: moments(model, a, p, x), [0.0, 0.0, 0.0], xtol=1e-11,
                   full_output=True)[0]
        assert max(abs(x) for x in moments(model, a, p, u)) < 1e-9  # fsolve converged
        assert abs(stored("ddatk_ref") - u[0]) <= ts.lsb("ddatk_ref")
        assert abs(stored("ddsds_ref") - u[0]) <= ts.lsb("ddsds_ref")
        assert abs(stored("daatk_ref") - u[1]) <= ts.lsb("daatk_ref")
        assert abs(stored("dasds_ref") - u[2]) <= ts.lsb("dasds_ref")
        c = model.static(a, p, *deflections(*u))
        for n, axis in enumerate("xyz"):
            assert abs(stored(f"cfb{axis}_ref") - c[n]) <= ts.lsb(f"cfb{axis}_ref")


def test_derivatives_at_nodes_within_lsb(ts):
    # Table 5-2 against finite differences of the model with a 10x larger step (1e-5 rad),
    # the oracle's own truncation error estimated by halving that step: stored value within
    # 1 LSB + that estimate
    model = AeroModel(0.69)
    a_nodes, p_nodes = T.alpha_t_nodes_rad(), T.phi_a_nodes_rad()
    names = T.ANGLES + T.MODES
    for i, j in _nodes(25, seed=9):
        k = i * 64 + j
        f = {name: ts.values[name][i, j] for name in T.FIELDS}
        ref = [f["aoatk_ref"], f["aosds_ref"], f["daatk_ref"], f["dasds_ref"], f["ddatk_ref"],
               f["ddsds_ref"]]

        def diff(jv, h):
            up, dn = list(ref), list(ref)
            up[jv] += h
            dn[jv] -= h
            cp = T.body_coefficients(model, up[0], up[1], up[2:])
            cm = T.body_coefficients(model, dn[0], dn[1], dn[2:])
            return [(x - y) / (2 * h) for x, y in zip(cp, cm)]

        for jv, name in enumerate(names):
            d1, d2 = diff(jv, 1e-5), diff(jv, 5e-6)
            for n, axis in enumerate("xyz"):
                keys = [(f"cfb{axis}_{name}", n)]
                if name in T.MODES:
                    keys.append((f"cmb{axis}_{name}", 3 + n))
                for key, idx in keys:
                    tol = ts.lsb(key) + 2 * abs(d1[idx] - d2[idx]) + 1e-12
                    assert abs(ts.ints[key][k] * ts.lsb(key) - d2[idx]) <= tol, (key, i, j)
    del a_nodes, p_nodes


def test_derived_fields_are_consistent_with_the_table_5_2_moments(ts):
    # N = g_a diag(g_a)^-1 and the reciprocals, rebuilt from the dequantised Table 5-2 fields:
    # agreement to the quantisation (a few LSB of the inputs propagated)
    deq = {f: ts.dequantised(f) for f in T.FIELDS}
    g = np.empty((3, 3) + deq["cmbx_daatk"].shape)
    for r, a in enumerate("xyz"):
        g[r, 0] = deq[f"cmb{a}_ddatk"] + deq[f"cmb{a}_ddsds"]
        g[r, 1] = deq[f"cmb{a}_daatk"]
        g[r, 2] = deq[f"cmb{a}_dasds"]
    for r, a in enumerate("xyz"):
        np.testing.assert_allclose(deq[f"rg_{a}"], 1.0 / g[r, r], rtol=1e-5)
        for c, b in enumerate("xyz"):
            if r != c:
                np.testing.assert_allclose(deq[f"n_{a}{b}"], g[r, c] / g[c, c], rtol=1e-4,
                                           atol=1e-6)
    np.testing.assert_allclose(deq["rcfbz_aoatk"], 1.0 / deq["cfbz_aoatk"], rtol=1e-5)
    # cruciform symmetry: yaw quantities at phia + 90 deg are the pitch ones at phia
    np.testing.assert_allclose(np.roll(deq["rg_z"], -16, axis=1), -deq["rg_y"], rtol=1e-6)


def test_bilinear_against_scipy_and_interpolation_errors_reported(ts):
    # the tool's bilinear against scipy's RegularGridInterpolator on the periodic extension
    table = ts.dequantised("daatk_ref")
    a_deg = T.ALPHA_T_STEP_DEG * np.arange(17)
    p_deg = T.PHI_A_STEP_DEG * np.arange(65)
    ref = RegularGridInterpolator((a_deg, p_deg), np.hstack([table, table[:, :1]]))
    rng = np.random.default_rng(2)
    for a, p in zip(rng.uniform(0, 22.5, 200), rng.uniform(0, 360, 200)):
        got = T.bilinear(table, math.radians(a), math.radians(p))
        assert got == pytest.approx(float(ref([[a, p]])[0]), abs=1e-12)
    # reported errors: the closed-form field aoatk_ref checked independently at the centres
    errs = T.interpolation_errors(ts, max_alpha_t_deg=16.0)
    a_c = np.radians(a_deg[:-1] + T.ALPHA_T_STEP_DEG / 2)
    a_c = a_c[a_c <= math.radians(16.0)]
    p_c = np.radians(T.PHI_A_STEP_DEG * (np.arange(64) + 0.5))
    aoa = ts.dequantised("aoatk_ref")
    worst = max(abs(T.bilinear(aoa, a, p) - math.atan(math.tan(a) * math.cos(p)))
                for a in a_c for p in p_c)
    assert errs["aoatk_ref"].max_abs == pytest.approx(worst, rel=1e-9)
    assert errs["aoatk_ref"].max_lsb == pytest.approx(worst / ts.lsb("aoatk_ref"), rel=1e-9)
    # bilinear error bound h_a^2/8 max|f_aa| + h_p^2/8 max|f_pp| of f = atan(tan a cos p)
    # (second derivatives by differences over the cells up to 16 deg + one cell)
    fa = np.radians(np.linspace(0.0, 16.0 + T.ALPHA_T_STEP_DEG, 200))
    fp = np.radians(np.linspace(0.0, 360.0, 721))
    grid = np.arctan(np.tan(fa)[:, None] * np.cos(fp)[None, :])
    f_aa = np.abs(np.diff(grid, 2, axis=0)).max() / (fa[1] - fa[0]) ** 2
    f_pp = np.abs(np.diff(grid, 2, axis=1)).max() / (fp[1] - fp[0]) ** 2
    bound = math.radians(T.ALPHA_T_STEP_DEG) ** 2 / 8 * f_aa + math.radians(T.PHI_A_STEP_DEG) ** 2 / 8 * f_pp
    assert 0.5 * bound < worst <= bound
    # physically: the trim deflection tables interpolate to better than 0.05 deg below 16 deg
    for f in ("daatk_ref", "dasds_ref", "ddatk_ref"):
        assert math.degrees(errs[f].max_abs) < 0.05
    assert set(errs) == set(T.FIELDS)
