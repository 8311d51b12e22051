"""What the four plant IO modules (``plant_sim.<app>.io``) share: the start of a model IO (its
settings checked, the run's length in ticks, the frame-fault settings) and a sensor reading as
the DBC's raw integer.
"""

from __future__ import annotations

import math

from plant_sim.faults import frame_fault_values
from plant_sim.truth_log import TruthLog


def raw_count(value: float, lsb: float, lo: int, hi: int) -> int:
    """A sensor reading (SI or the signal's unit) as the DBC's raw integer: rounded to the
    nearest count of ``lsb``, saturated to ``[lo, hi]``."""
    n = math.floor(value / lsb + 0.5)
    return lo if n < lo else hi if n > hi else n


def truth_writer(csv_file, columns, row_format: str):
    """The per-tick call that logs one truth row (a tuple of values in ``columns`` order) to
    ``csv_file``, or None without one: a :class:`plant_sim.truth_log.TruthLog` stores the numbers,
    any other file gets the header now and each row as ``row_format % row``."""
    if csv_file is None:
        return None
    if isinstance(csv_file, TruthLog):
        return csv_file.numeric(columns, row_format)
    csv_file.write(",".join(columns) + "\n")
    write = csv_file.write

    def write_row(row: tuple) -> None:
        write(row_format % row)
    return write_row


class ModelIO:
    """Plant model plus its frame mapping; driven by :class:`plant_sim.node.PlantNode`.

    Sets ``values`` (the resolved settings), ``dt`` (s), ``n_ticks`` (``run.duration_s`` in
    ticks, at least one), ``finished`` and ``frame_faults``; ``check(values)``, when given, is
    the model's cross-setting check: a reason it gives is raised as ValueError."""

    def __init__(self, values: dict, dt_s: float, check=None) -> None:
        why = check(values) if check is not None else None
        if why:
            raise ValueError(why)
        self.values = values
        self.dt = dt_s
        self.n_ticks = max(1, round(values["run.duration_s"] / dt_s))
        self.finished = False
        self.frame_faults = frame_fault_values(values)
