"""What an app checks once at build time before it flies: the wire catalog and the tables.

The laws are built for fixed signal scales and frame periods, and the coefficient tables for
fixed design parameters; a DBC or a table file that says otherwise is refused here, with the
reason, rather than flown with the wrong numbers (each app's ``build``).
"""

from __future__ import annotations

import math


def check_build(codec, scales: dict, periods: dict, params, tables) -> None:
    """Raise ValueError when ``codec``'s DBC scales ((frame, signal) -> LSB) or cycle times
    (frame -> s) differ from what the laws assume, or ``tables`` were designed for other
    parameter values than ``params`` holds."""
    for (frame, sig), lsb in scales.items():
        got = codec.scale(frame, sig)
        if not math.isclose(got, lsb, rel_tol=1e-9):
            raise ValueError(f"DBC scale of {frame}.{sig} is {got:g}, the laws are built for {lsb:g}")
    for frame, period in periods.items():
        got = codec.cycle_time_s(frame)
        if not math.isclose(got, period, rel_tol=1e-9):
            raise ValueError(f"DBC cycle time of {frame} is {got:g} s, the rate groups assume {period:g} s")
    if tables is not None:
        reason = params.design_mismatch(tables.DESIGN)
        if reason:
            raise ValueError(reason)
