"""``DIR/results.parquet``: one row per finished run, rewritten atomically after every run.

Columns: ``run_id`` (unique), ``index`` (the row's place in the run list), ``scenario``,
``sweep``, ``settings_json`` (every ``--set`` value of the run), ``seed``, ``passed``, ``class``,
``wall_s``, ``worker``, ``how`` (inprocess | bus), ``timeseries_sha256``, ``digest_fsw`` and
``digest_plant`` (the run's digests, as ``hil run``'s summary.json has them), ``failure``,
``failed_criteria`` (comma-separated keys), then ``set.<key>`` for each varied setting and one
column per collected summary key. The file is written to a temporary name and renamed over the
old one (``os.replace``), so a campaign killed at any instant leaves the last complete table:
a finished run is never lost, and ``--resume`` never repeats one.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

FIXED = (("run_id", pa.string()), ("index", pa.int64()), ("scenario", pa.string()), ("sweep", pa.string()),
         ("settings_json", pa.string()), ("seed", pa.int64()), ("passed", pa.bool_()), ("class", pa.string()),
         ("wall_s", pa.float64()), ("worker", pa.string()), ("how", pa.string()),
         ("timeseries_sha256", pa.string()), ("digest_fsw", pa.string()), ("digest_plant", pa.string()),
         ("failure", pa.string()), ("failed_criteria", pa.string()))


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


class ResultTable:
    """The rows of ``path`` (read when it exists) and :meth:`append` for a finished run."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.rows: list[dict] = pq.read_table(self.path).to_pylist() if self.path.exists() else []
        self.done = {r["run_id"] for r in self.rows}

    def append(self, record: dict) -> None:
        if record["run_id"] in self.done:
            return
        self.rows.append(record)
        self.done.add(record["run_id"])
        self.write()

    def write(self) -> None:
        names = [n for n, _ in FIXED]
        extra: list[str] = []
        for r in self.rows:
            extra += [k for k in r if k not in names and k not in extra]
        fields = [pa.field(n, t) for n, t in FIXED]
        fields += [pa.field(k, _column_type([r.get(k) for r in self.rows])) for k in extra]
        schema = pa.schema(fields)
        table = pa.Table.from_pylist([{f.name: _cast(r.get(f.name), f.type) for f in fields} for r in self.rows],
                                     schema=schema)
        tmp = self.path.with_name(self.path.name + ".tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)


def read(path: Path) -> list[dict]:
    """The rows of a results table (``DIR/results.parquet`` or ``DIR``)."""
    path = Path(path)
    if path.is_dir():
        path = path / "results.parquet"
    return pq.read_table(path).to_pylist()
