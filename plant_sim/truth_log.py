"""A truth log kept as numbers in memory, for runs that read it back in the same process.

``hil run`` writes ``timeseries.csv`` as text, one printf-formatted row a tick; a campaign row
flown in process used to write the same text into memory and parse it whole back
(:func:`tools.summary.load_timeseries`, ``np.genfromtxt``: 17 us a tick of the roll-out, twice a
row) to compute its metrics. :class:`TruthLog` takes the place of that file:

* a model IO that knows it (:meth:`TruthLog.numeric`) stores each row's numbers with one
  ``array('d').extend`` a tick, no text; :meth:`TruthLog.timeseries` gives the columns as
  ``load_timeseries`` would read them from the text (each ``%.Nf`` column rounded exactly as its
  text is: :func:`fixed_round`), and :meth:`TruthLog.csv_text` the text itself, the same bytes
  as the file (rendered only when asked: a kept artefact, the row's SHA-256);
* any other model IO writes its text as into a file (``write``); the caller parses that as before.

``tests/plant_sim/test_truth_log.py`` proves both against the text path.
"""

from __future__ import annotations

import io
import re
from array import array

import numpy as np

#: one column's conversion in a row format: ``%.Nf`` (N decimals) or ``%s`` (an integer)
_SPEC = re.compile(r"%(?:\.(\d+)f|s)")


def fixed_round(x: np.ndarray, digits: int) -> np.ndarray:
    """``float('%.{digits}f' % v)`` for every ``v`` of ``x`` (float64), bit for bit: the number the
    text of ``v`` at ``digits`` decimals reads back as.

    The text is ``v`` rounded to the nearest ``n * 10**-digits`` (ties to even, on ``v``'s exact
    binary value), and reading it gives the double nearest to ``n / 10**digits``, which is what
    IEEE division of the integer ``n`` by the exact ``10.0**digits`` gives. ``n`` is
    ``rint(v * 10**digits)`` (the product's rounding error is at most half its ulp, and
    ``p - n`` is exact) except where the product lies within its own rounding error of a
    half-integer (ties), beyond 2**52, or NaN: those few are formatted and read back."""
    scale = 10.0 ** digits  # exact for digits <= 22
    with np.errstate(invalid="ignore", over="ignore"):
        p = x * scale
        n = np.rint(p)
        doubt = np.abs(np.abs(p - n) - 0.5) <= np.spacing(np.abs(p))
        doubt |= np.isfinite(x) & ~(np.abs(p) < 2.0 ** 52)  # past 2**52 (or inf) p is no guide
        doubt |= np.isnan(x)  # 'nan' reads back without the payload
    out = n / scale
    for i in np.flatnonzero(doubt):
        out[i] = float("%.*f" % (digits, x[i]))
    return out


class TruthLog:
    """In-memory truth log (see the module docstring): numbers when the model IO stores them,
    else the text it writes."""

    def __init__(self) -> None:
        self.values = array("d")
        self.columns: tuple[str, ...] = ()
        self.row_format = ""
        self._text = io.StringIO()

    def numeric(self, columns, row_format: str):
        """The model IO's truth log is numbers: ``columns`` (names, in order) of ``row_format``
        (its ``%.Nf`` / ``%s`` text row, ``%s`` for integers). Returns the per-tick call: one
        row's values as a tuple, in column order."""
        if len(_SPEC.findall(row_format)) != len(columns):
            raise ValueError("the row format has not one conversion per column")
        self.columns, self.row_format = tuple(columns), row_format
        return self.values.extend

    def write(self, text: str) -> None:
        """A model IO that writes text (as into ``timeseries.csv``)."""
        self._text.write(text)

    def _rows(self):
        n = len(self.columns)
        it = iter(self.values)
        return zip(*[it] * n)

    def csv_text(self) -> str:
        """The log as ``timeseries.csv``'s text, byte for byte."""
        if not self.columns:
            return self._text.getvalue()
        fmt = self.row_format.replace("%s", "%d")  # an integer stored as float64 prints as %s printed it
        return ",".join(self.columns) + "\n" + "".join(map(fmt.__mod__, self._rows()))

    def timeseries(self) -> dict[str, np.ndarray] | None:
        """Column name -> values of a numeric log, as :func:`tools.summary.load_timeseries` reads
        them from :meth:`csv_text` (float64; ``-0.0`` where the text says ``-0.0000``); None for a
        log of text (the caller parses it) or of fewer than two rows (the text has no series)."""
        if not self.columns:
            return None
        table = np.frombuffer(self.values, dtype=np.float64).reshape(-1, len(self.columns))
        if len(table) < 2:
            return None
        out = {}
        for i, (name, digits) in enumerate(zip(self.columns, _SPEC.findall(self.row_format))):
            col = table[:, i].copy()
            out[name] = fixed_round(col, int(digits)) if digits else col
        return out
