"""``DIR/results.parquet``: one row per finished run; each finished run first appended to a journal.

Columns: ``run_id`` (unique), ``index`` (the row's place in the run list), ``scenario``,
``sweep``, ``settings_json`` (every ``--set`` value of the run), ``seed``, ``passed``, ``class``,
``wall_s``, ``worker``, ``how`` (inprocess | bus), ``timeseries_sha256``, ``digest_fsw`` and
``digest_plant`` (the run's digests, as ``hil run``'s summary.json has them), ``failure``,
``failed_criteria`` (comma-separated keys), ``not_judged_criteria`` (the keys that hold only
because they are not judged on such a run, e.g. ``max_deadline_miss_fraction`` of a row not
paced on the wall clock: tools/summary.py ``deadline_criterion``), ``build``, ``scenario_sha256`` and ``judged_by``
(what flew the row and what judged it: :mod:`tools.campaign.provenance`), then ``set.<key>`` for each varied setting and one
column per collected summary key (a missing value, e.g. ``fault_detect_ms`` of a fault nothing
detected, is null).

A finished run is appended at once as one JSON line to ``DIR/results.journal.jsonl`` (flushed
to the OS: a campaign killed at any instant, ``kill -9`` included, keeps it), at a cost that does
not grow with the table. ``results.parquet`` is rewritten from every row (to a temporary name,
then ``os.replace``, so a kill leaves the last complete file) when the table is closed and at
bounded intervals in between (:data:`COMPACT_S`, stretched so that rewriting costs at most
:data:`COMPACT_SHARE` of the time), after which the journal is emptied. Readers
(:func:`read`, ``--resume``) take the parquet file and the journal's rows (a row in both counts
once; a torn last line of a killed writer is skipped, and the next writer ends it with a
newline before it appends, so its own rows are whole lines), so ``--resume`` never repeats a
finished run.
"""

from __future__ import annotations

import fcntl
import json
import os
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from tools.errors import UsageError

FIXED = (("run_id", pa.string()), ("index", pa.int64()), ("scenario", pa.string()), ("sweep", pa.string()),
         ("settings_json", pa.string()), ("seed", pa.int64()), ("passed", pa.bool_()), ("class", pa.string()),
         ("wall_s", pa.float64()), ("worker", pa.string()), ("how", pa.string()),
         ("timeseries_sha256", pa.string()), ("digest_fsw", pa.string()), ("digest_plant", pa.string()),
         ("failure", pa.string()), ("failed_criteria", pa.string()),
         ("not_judged_criteria", pa.string()), ("build", pa.string()),
         ("scenario_sha256", pa.string()), ("judged_by", pa.string()))
#: s between two rewrites of results.parquet at most ([C] chosen: a minute of a campaign lost
#: from the parquet file, never from the journal, against a rewrite that costs ~0.1 s per 1000 rows)
COMPACT_S = 60.0
#: most share of the wall time spent rewriting results.parquet ([C] chosen: the issue's 5 %
#: engine overhead budget): the interval grows to (last rewrite's cost) / COMPACT_SHARE
COMPACT_SHARE = 0.05


def _column_type(values: list) -> pa.DataType:
    """bool when every value is, float64 for numbers, string otherwise (None is null)."""
    have = [v for v in values if v is not None]
    if have and all(isinstance(v, bool) for v in have):
        return pa.bool_()
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in have):
        return pa.float64()
    return pa.string()


def _cast(value, kind: pa.DataType):
    if value is None:
        return None
    if kind == pa.float64():
        return float(value)
    if kind == pa.string() and not isinstance(value, str):
        return json.dumps(value)
    return value


def journal_path(path: Path) -> Path:
    """The journal beside a table ``DIR/results.parquet``: ``DIR/results.journal.jsonl``."""
    path = Path(path)
    return path.with_name(path.stem + ".journal.jsonl")


def _journal_rows(journal: Path) -> list[dict]:
    """The rows of a journal (a line that does not parse, a killed writer's last, is skipped)."""
    try:
        text = journal.read_text()
    except FileNotFoundError:
        return []
    out = []
    for line in text.splitlines():
        try:
            rec = json.loads(line)
        except ValueError:
            continue
        if isinstance(rec, dict) and "run_id" in rec:
            out.append({**dict.fromkeys(n for n, _ in FIXED), **rec})  # every fixed column, as in the parquet
    return out


def _torn(journal: Path) -> bool:
    """Whether ``journal`` ends in a cut line (not empty, no newline at its end)."""
    with open(journal, "rb") as fh:
        fh.seek(0, os.SEEK_END)
        if fh.tell() == 0:
            return False
        fh.seek(-1, os.SEEK_END)
        return fh.read(1) != b"\n"


def _merged(path: Path) -> list[dict]:
    """The rows of ``path`` and then those of its journal that it does not have."""
    rows = pq.read_table(path).to_pylist() if path.exists() else []
    seen = {r["run_id"] for r in rows}
    for rec in _journal_rows(journal_path(path)):
        if rec["run_id"] not in seen:
            rows.append(rec)
            seen.add(rec["run_id"])
    return rows


class ResultTable:
    """The rows of ``path`` and its journal (read when they exist), :meth:`append` for a finished
    run and :meth:`close` at the end (the module docstring)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.journal = journal_path(self.path)
        self.rows: list[dict] = _merged(self.path)
        self.done = {r["run_id"] for r in self.rows}
        self._fh = None
        self._since = time.monotonic()
        self._cost_s = 0.0

    def append(self, record: dict) -> None:
        """Record a finished run: one line appended to the journal (and the parquet file
        rewritten when that is due)."""
        if record["run_id"] in self.done:
            return
        self.rows.append(record)
        self.done.add(record["run_id"])
        if self._fh is None:
            self._fh = open(self.journal, "a", encoding="utf-8")
            if _torn(self.journal):
                self._fh.write("\n")   # end a killed writer's cut line: this row gets a line of its own
        self._fh.write(json.dumps(record, default=str) + "\n")
        self._fh.flush()
        if time.monotonic() - self._since >= max(COMPACT_S, self._cost_s / COMPACT_SHARE):
            self.write()

    def write(self) -> None:
        """Rewrite ``results.parquet`` from every row (this table's and any other writer's in the
        journal), then empty the journal."""
        t0 = time.monotonic()
        for rec in _journal_rows(self.journal):
            if rec["run_id"] not in self.done:
                self.rows.append(rec)
                self.done.add(rec["run_id"])
        names = [n for n, _ in FIXED]
        extra: list[str] = []
        seen = set(names)
        for r in self.rows:
            for k in r:
                if k not in seen:
                    extra.append(k)
                    seen.add(k)
        fields = [pa.field(n, t) for n, t in FIXED]
        fields += [pa.field(k, _column_type([r.get(k) for r in self.rows])) for k in extra]
        schema = pa.schema(fields)
        table = pa.Table.from_pylist([{f.name: _cast(r.get(f.name), f.type) for f in fields} for r in self.rows],
                                     schema=schema)
        tmp = self.path.with_name(self.path.name + ".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)
        if self.journal.exists():
            os.truncate(self.journal, 0)   # its rows are in the parquet file now (a kill before: read once)
        self._since = time.monotonic()
        self._cost_s = self._since - t0

    def close(self) -> None:
        """Write the parquet file if the journal has rows it lacks, and close the journal."""
        if self._fh is not None or (self.journal.exists() and self.journal.stat().st_size):
            self.write()
        if self._fh is not None:
            self._fh.close()
            self._fh = None


def read(path: Path) -> list[dict]:
    """The rows of a results table (``DIR/results.parquet`` or ``DIR``)."""
    path = Path(path)
    if path.is_dir():
        path = path / "results.parquet"
    return _merged(path)


def exists(out: Path) -> bool:
    """Whether ``out`` holds a results table (its parquet file or its journal)."""
    table = Path(out) / "results.parquet"
    return table.exists() or journal_path(table).exists()


LOCK = ".campaign.lock"


def lock(out: Path) -> int:
    """The fd of an exclusive ``flock`` on ``out/.campaign.lock`` (this process's pid written in
    it), held until it is closed or the process ends (a killed campaign releases it); a
    UsageError (one line, naming the holder's pid) when another invocation holds it."""
    fd = os.open(Path(out) / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        pid = os.read(fd, 32).decode(errors="replace").strip()
        os.close(fd)
        raise UsageError(f"{out}: another hil campaign{f' (pid {pid})' if pid else ''} is flying into it; "
                         "wait for it to end, or stop it, then --resume") from None
    os.ftruncate(fd, 0)
    os.write(fd, str(os.getpid()).encode())
    return fd
