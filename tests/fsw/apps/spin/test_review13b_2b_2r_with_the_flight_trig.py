"""Review of issue 13 (13b): 2B and 2R with the flight sin/cos kernel, over the sensors' range.

Issue 13: "2B and 2R are the same autopilot (... their commands agree within 2 LSB every tick,
fixed point ...)". ``tests/fsw/apps/spin/test_laws.py::test_2b_and_2r_agree_with_a_table_trig_error``
states the bound: the table's error makes the rotation non-orthogonal by ``|c^2 + s^2 - 1| <=
2**-20``, "2R's fins are 2B's times that, so they stay within 2 LSB (1/2 + 1/2 rounding + 2**-20 *
2**20) while |fin| <= 1 rad"; it draws accelerations and rates of at most 2.5 G and 2.5 rad/s
(inputs / 8). But the non-orthogonality does not multiply the fin: 2R is
``R^T (K_A (K_SS A_c - R A) + K_q R w)``, so ``R^T R`` multiplies the measurement terms
``K_A A`` and ``K_q w``, which can be several rad while their sum, the fin, is under 1 rad. The
closed-loop proofs (tools/spin/sim.py) use ``round(sin * 2**30)``, not the flight kernel, and the
bench compares FIN_CMD counts (2**-13 rad = 128 LSB of FIN_Q), so neither sees it.

Reproduction: the flight kernel ``fsw.trig`` at the BAM32 angle 559419174 (46.9 deg, where
``|c^2 + s^2 - 1|`` is largest, 5.9e-7), A = (14.78, 3.76) G, rates (-0.26, 4.01) rad/s (inside the
IMU's +-16 G and +-32 rad/s and the laws' documented |A|, rates < 64), a command that brings the
fins under 1 rad (-0.94, +0.83 rad), the document gains, a 1 rad clamp: 2B and 2R differ by 3 LSB
of FIN_Q in dY. Found by a seeded search of 20 000 such inputs (one case above 2 LSB).

Resolution (h-spin4): the 2 LSB claim is false over the sensors' range; the derived bound is
stated instead. With ``n = c^2 + s^2`` (the table's sine and cosine) 2R's rotation in then out
multiplies the measurement terms by ``R^T R = n I`` exactly, and not the command:
``dP(2R) - dP(2B) = (n - 1) (K_q Q - K_A A_z)``, ``dY(2R) - dY(2B) = (n - 1) (K_A A_y + K_q R)``.
Each law is its exact float value plus at most ``DELTA`` (the 28-bit rotations, 40-bit sums and
2**-30 gain quantization: < 0.02 LSB) before its output rounding (1/2 LSB), and the fin clamp
does not widen a difference, so per axis ``|2R - 2B| <= floor(1 + 2 DELTA + |n - 1| M / LSB)``
with ``M`` = ``K_A |A_z| + K_q |Q|`` (dP) or ``K_A |A_y| + K_q |R|`` (dY). The flight kernel's
``|n - 1|`` is at most 5.9e-7 (0.62 LSB of FIN_Q per rad of ``M``): within 2 LSB while ``M``
<= 1.6 rad, within 7 LSB over the sensors' +-16 G and +-32 rad/s (``M`` <= 9.67 rad). The case
above has ``M`` = 3.32 rad on dY: bound 3, read 3.
"""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st

from fsw.apps.spin.laws import ACC_Q, FIN_Q, RATE_Q, TRIG_Q
from fsw.trig import cos_q30, sin_q30
from tools.spin.design import document_gains
from tools.spin.sim import fixed_law

PHI_BAM32 = 559419174
#: (ay, az) Q11.20 G, (q, r) Q11.20 rad/s, (ayc, azc) Q11.20 G: the case the search found
AY, AZ, Q, R, AYC, AZC = 15493524, 3941838, -269223, 4209368, 8012507, 6940921
DELTA_LSB = 0.05    # the laws' sub-LSB error before the output rounding (docstring above: < 0.02)


def _bound(n_minus_1: float, acc: int, rate: int, g) -> int:
    """The derived bound (LSB of FIN_Q) on one axis: see the module docstring."""
    m = g.K_A * abs(ACC_Q.to_float(acc)) + g.K_q2 * abs(RATE_Q.to_float(rate))
    return math.floor(1.0 + 2.0 * DELTA_LSB + abs(n_minus_1) * m / FIN_Q.lsb)


def _both(phi, args, limit_rad):
    g = document_gains()
    b, r = fixed_law("2B", g, limit_rad), fixed_law("2R", g, limit_rad)
    sn, cs = sin_q30(phi), cos_q30(phi)
    b.step(*args, sn, cs)
    r.step(*args, sn, cs)
    n_minus_1 = (sn * sn + cs * cs) / 4.0 ** TRIG_Q.frac_bits - 1.0
    ay, az, q, rr = args[:4]
    return g, b, r, _bound(n_minus_1, az, q, g), _bound(n_minus_1, ay, rr, g)


def test_2b_and_2r_agree_within_the_derived_bound_with_the_flight_trig_kernel():
    one_rad = FIN_Q.from_float(1.0)
    g, b, r, bound_p, bound_y = _both(PHI_BAM32, (AY, AZ, Q, R, AYC, AZC), 1.0)
    assert abs(b.dp) < one_rad and abs(b.dy) < one_rad      # |fin| <= 1 rad: the old claim's range
    assert (bound_p, bound_y) == (1, 3)
    assert abs(b.dp - r.dp) <= bound_p and abs(b.dy - r.dy) <= bound_y, \
        f"2B ({b.dp}, {b.dy}) vs 2R ({r.dp}, {r.dy}) LSB of FIN_Q, bounds ({bound_p}, {bound_y})"
    assert abs(b.dy - r.dy) == 3    # the bound is reached: 2 LSB does not hold here


acc = st.integers(ACC_Q.from_float(-16.0), ACC_Q.from_float(16.0))       # IMU_ACC: +-16 G
rate = st.integers(RATE_Q.from_float(-32.0), RATE_Q.from_float(32.0))    # IMU_RATE: +-32 rad/s
cmd = st.integers(ACC_Q.from_float(-16.0), ACC_Q.from_float(16.0))


@settings(max_examples=300, deadline=None)
@given(phi=st.integers(0, 2**32 - 1), ay=acc, az=acc, q=rate, r=rate, ayc=cmd, azc=cmd,
       limit_deg=st.floats(1.0, 180.0))
def test_2b_and_2r_agree_within_the_derived_bound_over_the_sensor_range(phi, ay, az, q, r, ayc, azc, limit_deg):
    g, b, rr, bound_p, bound_y = _both(phi, (ay, az, q, r, ayc, azc), math.radians(limit_deg))
    assert max(bound_p, bound_y) <= 7           # the README's worst case over the whole range
    assert abs(b.dp - rr.dp) <= bound_p and abs(b.dy - rr.dy) <= bound_y
