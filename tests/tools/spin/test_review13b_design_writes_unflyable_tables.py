"""Review of issue 13 (13b): ``hil design spin --poles`` accepts a pole set whose tables the
flight laws refuse.

Issue 13: gains "designed at design time (``hil design spin``: LQR weights or pole placement)
into the app's generated coefficient file"; common brief: "clear one-line errors for bad input
(exit 2, no traceback)". README seed 002: "a bad loop name, weight or pole set (not conjugate,
right half-plane, wrong count) is a one-line usage error".

Reproduction: ``hil design spin --poles two=-1e5+1j,-1e5-1j`` exits 0 and writes the file
(K_A = 1.3e8 rad/G, K_q = 2.8e3 rad/(rad/s) as (value, frac) words). The flight laws need a
rounding shift of at least one bit per gain (``fsw/apps/spin/laws.py`` ``_shift``; K_q below
512 rad/(rad/s), K_A below 2**17 rad/G), so the fsw refuses the file at start-up:
``hil run spin_2hz --set control.gains=design`` then exits 3, every criterion "FAILED (actual
None)", and the reason is a ValueError traceback in ``fsw.stderr`` ("gain exponent 6 too small
for a rounding shift (28 -> 40)"). Either the design refuses such poles with a usage error, or
what it writes must build the four laws; this test accepts either.
"""

from __future__ import annotations

from fsw.apps.spin.laws import LAWS, three_loop_table, two_loop_table
from fsw.main import load_coefficients
from tools.cli import main as hil
from tools.errors import UsageError


def test_a_pole_set_is_refused_or_its_tables_fly(tmp_path):
    out = tmp_path / "c.py"
    try:
        rc = hil(["design", "spin", "--poles", "two=-1e5+1j,-1e5-1j", "--out", str(out)])
    except (UsageError, SystemExit) as exc:   # refused as a usage error: fine
        rc = getattr(exc, "code", 2)
    if rc == 2:
        return
    assert rc == 0
    tables = load_coefficients("spin", str(out))
    two, three = two_loop_table(tables), three_loop_table(tables)
    for name, cls in LAWS.items():
        try:
            cls(two if name[0] == "2" else three)
        except ValueError as exc:
            raise AssertionError(f"hil design spin exited 0 but the {name} law refuses its tables: {exc}") from None
