"""The parameter journal: each fsw process's start values and in-flight changes, as they happen.

``python -m fsw.main --param-journal PATH`` appends one JSON line to PATH when its flight starts
(``{"start": {id: value}}``, the values flown from its first tick) and one for every change the
app applies in flight (``{"tick": k, "values": {id: value}}``: applied between ticks after tick
``k``, :meth:`fsw.apps.app_base.FlightApp.apply_param_changes`), each line flushed to the kernel as
it is written. So a process that is killed at once (``fault.fsw_restart_s`` is a SIGKILL, as a
crash is) or dies leaves every change it applied before, which its ``fsw_stats.json`` (written
at its end) cannot; a restarted fsw appends its own start line and changes after them. ``hil
replay`` flies each fsw process of a run with its own part (:func:`read`). Written only at a
parameter event (between ticks, never in a tick without a change), outside every rate group.
"""

from __future__ import annotations

import json


class ParamJournal:
    """Appends the start values and the in-flight changes of one fsw process to a file."""

    def __init__(self, path: str) -> None:
        self._file = open(path, "a", encoding="utf-8")

    def start(self, values: dict) -> None:
        """The values flown from this process's first tick."""
        self._write({"start": values})

    def change(self, tick: int, values: dict) -> None:
        """A change applied between ticks after ``tick``: the new values of the ids it changed."""
        self._write({"tick": tick, "values": values})

    def _write(self, entry: dict) -> None:
        self._file.write(json.dumps(entry) + "\n")
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def read(path) -> list[tuple[dict, list[tuple[int, dict]]]]:
    """The journal at ``path`` as one (start values, [(tick, changed values)]) per fsw process, in
    the order they ran. A line cut short by a kill mid-write (the last one) is dropped; any other
    line that is not an entry of this journal is a ValueError naming its line number."""
    processes: list[tuple[dict, list[tuple[int, dict]]]] = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for number, line in enumerate(lines, 1):
        if not line:
            continue
        try:
            entry = json.loads(line)
        except ValueError:
            if number == len(lines):  # no newline after it: the write the kill cut short
                break
            raise ValueError(f"{path}:{number}: not a JSON line") from None
        if isinstance(entry, dict) and isinstance(entry.get("start"), dict):
            processes.append((entry["start"], []))
        elif (isinstance(entry, dict) and isinstance(entry.get("tick"), int) and isinstance(entry.get("values"), dict)
              and processes):
            processes[-1][1].append((entry["tick"], entry["values"]))
        else:
            raise ValueError(f"{path}:{number}: not a parameter journal entry (a change before any start?)")
    return processes
