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
"""

from __future__ import annotations

from fsw.apps.spin.laws import FIN_Q
from fsw.trig import cos_q30, sin_q30
from tools.spin.design import document_gains
from tools.spin.sim import fixed_law

PHI_BAM32 = 559419174
#: (ay, az) Q11.20 G, (q, r) Q11.20 rad/s, (ayc, azc) Q11.20 G: the case the search found
AY, AZ, Q, R, AYC, AZC = 15493524, 3941838, -269223, 4209368, 8012507, 6940921


def test_2b_and_2r_agree_within_2_lsb_with_the_flight_trig_kernel():
    g = document_gains()
    one_rad = FIN_Q.from_float(1.0)
    b, r = fixed_law("2B", g, 1.0), fixed_law("2R", g, 1.0)
    sn, cs = sin_q30(PHI_BAM32), cos_q30(PHI_BAM32)
    args = (AY, AZ, Q, R, AYC, AZC, sn, cs)
    b.step(*args)
    r.step(*args)
    assert abs(b.dp) < one_rad and abs(b.dy) < one_rad      # |fin| <= 1 rad: inside the stated bound
    assert abs(b.dp - r.dp) <= 2 and abs(b.dy - r.dy) <= 2, \
        f"2B ({b.dp}, {b.dy}) vs 2R ({r.dp}, {r.dy}) LSB of FIN_Q"
