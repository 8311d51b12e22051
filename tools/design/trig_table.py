"""Generate ``fsw/trig_table.py``: the quarter-wave sine table of :mod:`fsw.trig`.

``python -m tools.design.trig_table`` writes the file; ``--check`` only compares and exits 1
when the checked-in file differs from what this generator produces (a test does the same).

Table: ``SIN_Q30[k] = round(2**30 * sin(k * (pi/2) / 2**INDEX_BITS))`` for
``k = 0 .. 2**INDEX_BITS + 1``: the ``2**INDEX_BITS + 1`` nodes of the first quadrant and one
guard node beyond pi/2 (read by the interpolation at exactly pi/2 with weight 0, so the
kernel needs no special case there). ``SIN_Q30[0] = 0`` and ``SIN_Q30[2**INDEX_BITS] = 2**30``.

Rounding is unambiguous: ``math.sin`` is accurate to about 1e-16, i.e. 1e-7 LSB of Q30, and the
generator refuses to write a value whose scaled sine lies within 1e-6 LSB of a rounding tie,
so the table is the same on every IEEE-754 platform.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

INDEX_BITS = 10          #: 1024 intervals per quarter turn
FRAC_BITS = 30           #: Q2.30 values, 1.0 = 2**30
TARGET = Path(__file__).resolve().parents[2] / "fsw" / "trig_table.py"
_PER_LINE = 8


def table() -> list[int]:
    """The ``2**INDEX_BITS + 2`` table values (nodes of the first quadrant plus one guard)."""
    n = 1 << INDEX_BITS
    out = []
    for k in range(n + 2):
        s = math.sin(k * (math.pi / 2) / n) * (1 << FRAC_BITS)
        if abs(s - math.floor(s) - 0.5) < 1e-6:
            raise ValueError(f"node {k}: {s!r} is too close to a rounding tie")
        out.append(int(math.floor(s + 0.5)))
    return out


def render() -> str:
    """The text of ``fsw/trig_table.py``."""
    vals = table()
    lines = [
        '"""Quarter-wave sine table for :mod:`fsw.trig` (GENERATED, do not edit).',
        "",
        "Written by ``python -m tools.design.trig_table`` (``--check`` verifies it):",
        f"``SIN_Q30[k] = round(2**{FRAC_BITS} * sin(k * (pi/2) / 2**{INDEX_BITS}))``, "
        f"k = 0 .. {len(vals) - 1}",
        f"({(1 << INDEX_BITS) + 1} nodes of the first quadrant and one guard node past pi/2).",
        '"""',
        "",
        f"INDEX_BITS = {INDEX_BITS}",
        f"FRAC_BITS = {FRAC_BITS}",
        "",
        "SIN_Q30 = (",
    ]
    for i in range(0, len(vals), _PER_LINE):
        lines.append("    " + " ".join(f"{v}," for v in vals[i:i + _PER_LINE]))
    lines.append(")")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.design.trig_table", description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the checked-in file, write nothing")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        same = TARGET.exists() and TARGET.read_text() == text
        sys.stdout.write(f"{TARGET}: {'up to date' if same else 'DIFFERS from the generator'}\n")
        return 0 if same else 1
    TARGET.write_text(text)
    sys.stdout.write(f"wrote {TARGET}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
