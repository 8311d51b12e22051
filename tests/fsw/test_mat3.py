"""3x3 fixed-point inverse (fsw.mat3) against numpy.linalg.inv, and its conditioning guard."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, strategies as st

from fsw.fixedpoint import QFormat
from fsw.mat3 import OK, SATURATED, SINGULAR, Inverse3
from tests.fsw.kernel_alloc import assert_allocation_free
from tests.stepcheck import assert_step_source_is_pure

IN_Q = QFormat(32, 30)
TOL = 1e-3                 # numpy's own error, in LSB (kappa <= 1000 times 1e-16 times 2**31)


def _exact_det(a: list[int]) -> int:
    """Determinant of the integer matrix by the rule of Sarrus (in LSB**3 of IN_Q)."""
    return (a[0] * a[4] * a[8] + a[1] * a[5] * a[6] + a[2] * a[3] * a[7]
            - a[2] * a[4] * a[6] - a[0] * a[5] * a[7] - a[1] * a[3] * a[8])


def _check_against_numpy(m: Inverse3, a: list[int]) -> None:
    ref = np.linalg.inv(np.array(a, dtype=float).reshape(3, 3) * IN_Q.lsb).ravel() / m.out_q.lsb
    lsb = m.out_q.lsb
    for got, want in zip(m.inv, ref):
        # module docstring: 0.5 + 0.51 * 2**-29 * |inv_ij| LSB of out_q
        assert abs(got - want) <= 0.5 + 0.51 * 2.0**-29 * abs(want) + TOL, (got, want, lsb)


def _q(x: float) -> int:
    return IN_Q.from_float(x)


near_identity = st.lists(st.floats(-0.1, 0.1), min_size=9, max_size=9).map(
    lambda e: [_q(float(i % 4 == 0) + v) for i, v in enumerate(e)])
bounded = st.lists(st.integers(-_q(1.99), _q(1.99)), min_size=9, max_size=9)


@given(near_identity)
@example([_q(v) for v in (1, 0.13, -0.13, 0.1, 1, 0.05, -0.05, 0.13, 1.0)])   # 003 notes: max|N - I| 0.13
def test_near_identity_bound_against_numpy(a):
    # the 003 effectiveness matrix N = g_a diag(g_a)^-1 is within 0.13 of I (design notes, [N])
    m = Inverse3(entry_max=1.25, cond_max=100)
    m.a[:] = a
    status = m.invert()
    if abs(_exact_det(a)) * IN_Q.lsb**3 >= m.det_min_real:
        assert status == OK
        _check_against_numpy(m, a)
    else:
        assert status == SINGULAR and m.inv == [0] * 9


@given(bounded)
def test_guard_promises_conditioning_and_fit(a):
    # |a_ij| <= 1.99, output Q3.28: whenever the inverse is accepted, kappa_inf <= cond_max,
    # every entry fits and is within the bound; refused exactly when |det| < det_min
    m = Inverse3(entry_max=1.99, cond_max=1000, out_q=QFormat(32, 28))
    m.a[:] = a
    status = m.invert()
    det = abs(_exact_det(a)) * IN_Q.lsb**3
    if det >= m.det_min_real:
        assert status == OK
        _check_against_numpy(m, a)
        am = np.array(a, dtype=float).reshape(3, 3) * IN_Q.lsb
        assert np.linalg.cond(am, np.inf) <= 1000
    else:
        assert status == SINGULAR


def test_exact_inverses():
    m = Inverse3(entry_max=1.0, cond_max=100, out_q=QFormat(32, 28))
    one = 1 << 28
    for a, want in (((1, 0, 0, 0, 1, 0, 0, 0, 1), (one, 0, 0, 0, one, 0, 0, 0, one)),
                    ((1, 0, 0, 0, 0.5, 0, 0, 0, -1), (one, 0, 0, 0, 2 * one, 0, 0, 0, -one)),
                    ((0, 1, 0, 0, 0, 1, 1, 0, 0), (0, 0, one, one, 0, 0, 0, one, 0))):
        m.a[:] = [_q(v) for v in a]
        assert m.invert() == OK and m.inv == list(want)


def test_near_singular_is_refused_and_the_last_good_inverse_kept():
    m = Inverse3(entry_max=1.25, cond_max=100)
    m.a[:] = [_q(v) for v in (1, 0.2, 0, 0, 1, 0.3, 0.1, 0, 1)]
    assert m.invert() == OK
    good = list(m.inv)
    r1, r2 = (0.5, 0.2, 0.3), (0.4, -0.6, 0.5)
    for eps in (0.0, 1e-6, 0.01):          # third row = r1 + r2 + eps: det = eps * cofactor
        m.a[:] = [_q(v) for v in (*r1, *r2, r1[0] + r2[0], r1[1] + r2[1], r1[2] + r2[2] + eps)]
        assert m.invert() == SINGULAR and m.inv == good
    m.a[:] = [0] * 9
    assert m.invert() == SINGULAR and m.inv == good and m.refusals == 4


def test_inputs_beyond_the_declared_bound_saturate_and_are_refused():
    # declared |a_ij| <= 0.5, so the guard is 2 * 0.25 / 4 = 0.125; diag(0.2, 1, 1) has det 0.2
    # but its inverse entry 5 does not fit Q2.29 (max 4)
    m = Inverse3(entry_max=0.5, cond_max=100)
    assert m.det_min_real == pytest.approx(max(18 * 0.125 / 100, 0.125), rel=1e-8)
    m.a[:] = [_q(v) for v in (0.2, 0, 0, 0, 1, 0, 0, 0, 1)]
    assert m.invert() == SATURATED and m.inv == [0] * 9 and m.refusals == 1


def test_init_refuses_inconsistent_formats():
    with pytest.raises(ValueError):
        Inverse3(entry_max=3.0, cond_max=10)               # does not fit Q2.30
    with pytest.raises(ValueError):
        Inverse3(entry_max=1.0, cond_max=10, out_q=QFormat(128, 100))


def test_invert_is_pure_and_allocation_free():
    assert_step_source_is_pure(Inverse3.invert)
    rng = np.random.default_rng(3)
    mats = [[_q(float(i % 4 == 0) + v) for i, v in enumerate(rng.uniform(-0.2, 0.2, 9))] for _ in range(48)]
    mats += [[0] * 9, [_q(1.0)] * 9]                    # two refusals in the cycle
    m = Inverse3(entry_max=1.25, cond_max=100)

    def load_and_invert(k):
        m.a[:] = mats[k]
        m.invert()
    assert_allocation_free(load_and_invert, [(k,) for k in range(len(mats))])
