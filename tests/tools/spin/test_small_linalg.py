"""numpy-only expm and CARE of tools.spin.small_linalg against scipy (the independent oracle)."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from hypothesis import given
from hypothesis import strategies as st

from tools.spin.small_linalg import care, expm


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 8), scale=st.floats(0.01, 30.0), cplx=st.booleans())
def test_expm_matches_scipy(seed, n, scale, cplx):
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n)) * scale
    if cplx:
        M = M + 1j * rng.standard_normal((n, n)) * scale
    want = sla.expm(M)
    assert np.abs(expm(M) - want).max() <= 1e-11 * max(1.0, np.abs(want).max())


@given(seed=st.integers(0, 2**32 - 1), n=st.integers(2, 3), rho=st.floats(0.01, 100.0))
def test_care_matches_scipy(seed, n, rho):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, 1))
    C = rng.standard_normal((1, n))
    Q = C.T @ C + 1e-3 * np.eye(n)
    R = np.array([[rho]])
    want = sla.solve_continuous_are(A, B, Q, R)
    assert np.abs(care(A, B, Q, R) - want).max() <= 1e-7 * max(1.0, np.abs(want).max())
