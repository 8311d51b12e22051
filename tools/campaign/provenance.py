"""What a campaign row was flown by and judged by, and the checks of a table's rows against them.

Every row records (``tools/campaign/results.py`` columns):

* ``build``: the source revision of the worker that flew it (``git rev-parse HEAD`` of this
  checkout, ``+dirty`` when tracked files differ from it, ``unknown`` outside a git checkout),
  taken once per worker process (:func:`build`: the code a worker imported is the code it
  flies);
* ``scenario_sha256``: the SHA-256 of the scenario's TOML file as the worker read it;
* ``judged_by``: what its verdict and class were judged by, in the campaign file
  (:func:`basis`: its run criteria with its sweep's, ``scenario_criteria`` and the
  ``[classify]`` rules), as JSON.

A row's run_id names (scenario, settings, seed) only, so a ``--resume`` after an edit of the
file's run criteria, of ``scenario_criteria`` or of ``[classify]`` would find the earlier rows
and keep their verdicts under the new file: :func:`stale_verdicts` names the first difference
and ``--resume`` and ``report`` refuse (one line, exit 2): the stored rows do not hold every
summary key a new criterion may read, so they cannot be judged again. Rows of several builds or
scenario files (a ``--resume`` after a commit) are reported, not refused (:func:`builds_note`:
a stderr line at the ``--resume`` and a note in report.md naming each build and its rows), since a commit that
does not touch the flown code is the common case; the note says the population is mixed.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@lru_cache(maxsize=None)
def build() -> str:
    """This checkout's revision (module docstring): ``<sha>``, ``<sha>+dirty`` or ``unknown``."""
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True,
                              check=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, check=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("+dirty" if dirty else "") if head else "unknown"


def scenario_sha256(name: str) -> str | None:
    """The SHA-256 of scenario ``name``'s file (None when there is none)."""
    from tools import scenario

    path = scenario._paths().get(name)
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest() if path else None
    except OSError:
        return None


def basis(c, sweep: str) -> dict:
    """What a row of sweep ``sweep`` of campaign ``c`` is judged by (module docstring)."""
    sweeps = {s.name: s.run_criteria for s in c.sweeps}
    return {"run_criteria": {**c.run_criteria, **sweeps.get(sweep, {})}, "scenario_criteria": c.scenario_criteria,
            "classify": [[name, text] for name, text, _ in c.classify]}


def text(b: dict) -> str:
    """The ``judged_by`` column's value of basis ``b``."""
    return json.dumps(b, sort_keys=True)


def _difference(old: dict, new: dict) -> str:
    """The first difference of two bases, in words."""
    a, b = old.get("run_criteria", {}), new["run_criteria"]
    for key in sorted(set(a) | set(b)):
        if a.get(key, "absent") != b.get(key, "absent"):
            return f"run criterion {key}: {a.get(key, 'absent')!r} then, {b.get(key, 'absent')!r} now"
    if old.get("scenario_criteria") != new["scenario_criteria"]:
        return f"scenario_criteria: {old.get('scenario_criteria')} then, {new['scenario_criteria']} now"
    return f"[classify]: {old.get('classify')} then, {new['classify']} now"


def stale_verdicts(c, rows: list[dict]) -> str | None:
    """Why ``rows`` (of the file as it is now) cannot be reported under campaign ``c``: rows
    judged by other run criteria, scenario_criteria or classify rules than the file's now (the
    count and the first difference); None when every row that records its basis agrees."""
    stale = []
    for r in rows:
        if r.get("judged_by") is None:
            continue   # a row flown before rows recorded it: see :func:`unrecorded`
        old, new = json.loads(r["judged_by"]), basis(c, r.get("sweep") or "")
        if old != json.loads(text(new)):
            stale.append((r, old, new))
    if not stale:
        return None
    r, old, new = stale[0]
    return (f"{len(stale)} of the {len(rows)} rows were judged by another version of {c.name} "
            f"(e.g. {r['run_id']}: {_difference(old, new)}): their verdicts would count under the file as it "
            "is now; fly the file into a new --out (or put the old one back)")


def unrecorded(rows: list[dict]) -> int:
    """How many rows do not record what they were judged by (flown before the column existed)."""
    return sum(1 for r in rows if r.get("judged_by") is None)


def builds_note(rows: list[dict], current: str | None = None) -> str | None:
    """A sentence naming the builds and scenario files of ``rows`` (and ``current``, the build
    about to fly more rows) when there is more than one; None when they are one."""
    def counted(key):
        seen: dict = {}
        for r in rows:
            seen[r.get(key) or "unrecorded"] = seen.get(r.get(key) or "unrecorded", 0) + 1
        return seen

    builds, files = counted("build"), counted("scenario_sha256")
    parts = []
    if len(builds) > 1 or (current is not None and rows and set(builds) != {current}):
        parts.append("builds " + ", ".join(f"{b[:12] + b[40:]} ({n} rows)" for b, n in sorted(builds.items()))
                     + (f"; this one is {current[:12] + current[40:]}" if current is not None else ""))
    if len(files) > 1:
        parts.append("scenario files " + ", ".join(f"sha256 {f[:12]} ({n} rows)" for f, n in sorted(files.items())))
    if not parts:
        return None
    return ("the rows were flown by " + "; and by ".join(parts)
            + ": one population of several builds (column build, scenario_sha256)")
