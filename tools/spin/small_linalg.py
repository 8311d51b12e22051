"""Matrix exponential and continuous Riccati solution for the small (<= 8 states) matrices of seed 002.

Why not scipy's: on the shared 2-core machines scipy's bundled multi-threaded OpenBLAS spends
~20 ms in a 6x6 ``scipy.linalg.expm`` or ``solve_continuous_are`` (threads spinning; 16 us with
``OPENBLAS_NUM_THREADS=1``), and the onset scans and the hypothesis proofs call them thousands
of times. These use numpy only; the tests check both against scipy and python-control.
"""

from __future__ import annotations

import numpy as np


def expm(M: np.ndarray) -> np.ndarray:
    """``exp(M)`` by scaling and squaring with a degree-18 Taylor polynomial (real or complex).

    After scaling ``||M / 2**s||_1 <= 1/2``, the truncation error of the series is below
    ``0.5**19 / 19! < 1e-22`` relative: machine precision for these well-conditioned uses.
    """
    norm = np.abs(M).sum(axis=0).max()
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    X = M / (2.0 ** s)
    n = M.shape[0]
    E = np.eye(n, dtype=X.dtype)
    term = np.eye(n, dtype=X.dtype)
    for k in range(1, 19):
        term = term @ X / k
        E = E + term
    for _ in range(s):
        E = E @ E
    return E


def care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Stabilizing solution X of ``A'X + XA - XBR^-1B'X + Q = 0`` (Hamiltonian eigenvectors).

    MacFarlane-Potter: the stable invariant subspace ``[U1; U2]`` of the Hamiltonian
    ``[[A, -B R^-1 B'], [-Q, -A']]`` gives ``X = U2 U1^-1``. Adequate for the 2-3 state,
    well-separated designs here (no eigenvalues near the imaginary axis).
    """
    n = A.shape[0]
    G = B @ np.linalg.solve(R, B.T)
    H = np.block([[A, -G], [-Q, -A.T]])
    w, V = np.linalg.eig(H)
    stable = V[:, w.real < 0]
    if stable.shape[1] != n:
        raise ValueError("Hamiltonian has eigenvalues on the imaginary axis: no stabilizing solution")
    X = np.linalg.solve(stable[:n].T, stable[n:].T).T
    X = X.real
    return 0.5 * (X + X.T)
