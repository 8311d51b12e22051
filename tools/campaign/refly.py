"""``hil campaign refly DIR RUN_ID``: fly one row again with ``hil run`` and compare.

The row's scenario and ``settings_json`` become ``hil run SCENARIO --set ...`` (two processes over
localbus, plots on, MAVLink off); the new run's ``digest_fsw`` and ``digest_plant`` (every frame
and tick each side saw, the plant's float64 state: :mod:`interfaces.can.digest`) are compared
with the row's (the rows of a killed campaign's journal too), its ``timeseries.csv`` byte for byte (by its SHA-256), its verdict with the row's
``passed`` (judged as the campaign judges a row: :func:`tools.campaign.execute.judge`, with the
campaign's run criteria from the copy of its file in DIR; the output says by which criteria, and
that ``hil run``'s own printed verdict is by the scenario's criteria when the campaign does not
use them), and every collected key of the row
with the new ``summary.json`` (plus the fault keys the campaign adds,
:func:`tools.campaign.execute.fault_keys`).
A row flown by another build (its ``build`` column, :mod:`tools.campaign.provenance`) is said.
Exit status 0 when both match, 1 otherwise (2 for an unknown directory or run id).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

from tools.campaign import provenance, results, spec
from tools.campaign.execute import fault_keys, judge, set_args, setting_text
from tools.campaign.faults import fsw_events
from tools.campaign.results import FIXED
from tools.errors import UsageError


def _same(a, b) -> bool:
    if isinstance(a, float) or isinstance(b, float):
        if a is None or b is None:
            return a is b
        return float(a) == float(b) or (math.isnan(float(a)) and math.isnan(float(b)))
    return a == b


def _judged_by(c, sweep: str) -> str:
    """What a row of sweep ``sweep`` of campaign ``c`` is judged by, in words."""
    parts = (["the scenario's [criteria]"] if c.scenario_criteria else []) + ["the campaign's [run_criteria]"]
    if sweep:
        parts.append(f"sweep {sweep}'s run_criteria")
    return ", ".join(parts) + ", wire_clean (and fault_injected for a fault row that requires a reaction)"


def refly(out_dir: Path, run_id: str, dest: Path | None) -> int:
    from tools import cli, scenario

    if not results.exists(out_dir):
        raise UsageError(f"{out_dir}: no campaign results there (no results.parquet, no results.journal.jsonl)")
    rows = [r for r in results.read(out_dir) if r["run_id"] == run_id]
    if not rows:
        raise UsageError(f"run {run_id!r} is not in the results of {out_dir}")
    row = rows[0]
    c = spec.load_from_dir(out_dir)
    dest = dest or out_dir / "refly" / run_id
    settings = json.loads(row["settings_json"])
    argv = ["run", row["scenario"], *set_args(settings), "--out", str(dest), "--mavlink", "none"]
    print("hil " + " ".join(argv), flush=True)
    cli.main(argv)
    summary = json.loads((dest / "summary.json").read_text())
    csv = dest / "timeseries.csv"
    digest = hashlib.sha256(csv.read_bytes()).hexdigest() if csv.exists() else None
    sc = scenario.load(row["scenario"], {k: setting_text(v) for k, v in settings.items()})
    summary.update(fault_keys(sc, summary, csv.read_bytes() if csv.exists() else b"", fsw_events(dest)))
    sweeps = {s.name: s.run_criteria for s in c.sweeps}
    _, passed = judge(sc, summary, {**c.run_criteria, **sweeps.get(row["sweep"], {})}, c.scenario_criteria)
    fixed = {name for name, _ in FIXED}
    keys = [k for k in row if k not in fixed and not k.startswith("set.") and k != "class_errors"]
    diffs = [f"{k}: row {row[k]!r}, re-flown {summary.get(k)!r}" for k in keys if not _same(row[k], summary.get(k))]
    if row["passed"] != passed:
        diffs.insert(0, f"passed: row {row['passed']!r}, re-flown {passed!r}")
    if row["timeseries_sha256"] != digest:
        diffs.insert(0, f"timeseries.csv sha256: row {row['timeseries_sha256']}, re-flown {digest}")
    for key in ("digest_plant", "digest_fsw"):
        if row.get(key) != summary.get(key):
            diffs.insert(0, f"{key}: row {row.get(key)}, re-flown {summary.get(key)}")
    print(f"refly {run_id}: judged as the campaign judges its rows: {_judged_by(c, row['sweep'])}"
          + ("" if c.scenario_criteria else "; the verdict `hil run` printed above is by the scenario's own "
             "[criteria], which this campaign does not use (scenario_criteria = false)"))
    here = provenance.build()
    if row.get("build") and row["build"] != here:
        print(f"refly {run_id}: note: the row was flown by build {row['build']}, this is {here} (a difference "
              "may be the build's, not the run's)")
    if diffs:
        print(f"refly {run_id}: DIFFERS from the row ({len(diffs)}):")
        for d in diffs:
            print(f"  {d}")
        return 1
    print(f"refly {run_id}: matches the row (digest_fsw {row['digest_fsw'][:16]}..., digest_plant "
          f"{row['digest_plant'][:16]}..., timeseries.csv sha256 {digest[:16]}..., passed {passed}, "
          f"{len(keys)} collected keys); "
          f"results in {dest}/")
    return 0
