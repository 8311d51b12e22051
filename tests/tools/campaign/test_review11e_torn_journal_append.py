"""Review 11e: a row appended after a torn journal line is glued onto it and lost.

A campaign killed while it writes a row leaves ``results.journal.jsonl`` ending in a cut line
with no newline (``kill -9`` in the middle of a write, a full disk, a power cut: the module
docstring of ``tools/campaign/results.py`` says "a torn last line of a killed writer is
skipped"). The ``--resume`` that follows opens the journal in append mode and writes its first
finished row straight after the cut bytes, on the same line: ``{"run_id": "B", ...{"run_id":
"C", ...}``. That line does not parse, so row C is skipped with the torn one. If the resumed
campaign is killed too before its next compaction (``COMPACT_S`` = 60 s at least), the next
``--resume`` does not see C and flies it again: "``--resume`` never repeats a finished run"
(results.py, README "Campaigns on Dask") does not hold. Reproduced on 2329d34: a third reader
sees only row A.

What must hold: a row appended to a journal whose last line was torn is read back by the next
reader (the torn line itself may be skipped). Fails on 2329d34.
"""

from __future__ import annotations

import json

from tools.campaign import results
from tools.campaign.results import ResultTable


def _record(run_id: str, index: int) -> dict:
    return {"run_id": run_id, "index": index, "scenario": "rv_roll_const_q", "sweep": "", "settings_json": "{}",
            "seed": index, "passed": True, "class": "", "wall_s": 1.0, "worker": "w", "how": "inprocess",
            "timeseries_sha256": None, "digest_fsw": None, "digest_plant": None, "failure": None,
            "failed_criteria": ""}


def test_a_row_appended_after_a_torn_line_is_read_back(tmp_path):
    path = tmp_path / "results.parquet"
    torn = json.dumps(_record("B", 1))
    # the first invocation, killed while writing row B: row A whole, B cut mid-line
    results.journal_path(path).write_text(json.dumps(_record("A", 0)) + "\n" + torn[: len(torn) // 2])
    resumed = ResultTable(path)                 # the --resume
    assert resumed.done == {"A"}                # the torn row is not taken (it flies again: right)
    resumed.append(_record("C", 2))             # its first finished run, journalled ...
    # ... and that invocation is killed too, before it compacts (no close): the next reader
    seen = {r["run_id"] for r in results.read(tmp_path)}
    assert "C" in seen, f"row C, journalled after the torn line, is lost: the next --resume sees {sorted(seen)}"
