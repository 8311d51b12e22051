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
import os


class ParamJournal:
    """Appends the start values and the in-flight changes of one fsw process to a file, one
    ``write`` each (an append of one line, no buffer left behind). A write that fails (a full
    disk) or is cut short is counted in :attr:`errors` (``last_error`` says why), never raised:
    the journal is bookkeeping for replay and must not stop the flight; the next line then
    starts on a line of its own, as it does after a line a killed process left cut."""

    def __init__(self, path: str) -> None:
        self._fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC, 0o644)
        self.errors = 0
        self.last_error = ""
        self._cut = _ends_cut(path)  # the last line of the process before (killed mid-write)

    def start(self, values: dict) -> None:
        """The values flown from this process's first tick."""
        self._write({"start": values})

    def change(self, tick: int, values: dict) -> None:
        """A change applied between ticks after ``tick``: the new values of the ids it changed."""
        self._write({"tick": tick, "values": values})

    def _write(self, entry: dict) -> None:
        line = ("\n" if self._cut else "") + json.dumps(entry) + "\n"
        data = line.encode()
        try:
            written = os.write(self._fd, data)
        except OSError as exc:
            written, self.last_error = -1, exc.strerror or str(exc)
        if written != len(data):
            self.errors += 1
            self.last_error = self.last_error if written < 0 else f"{written} of {len(data)} bytes written"
        self._cut = written != len(data)

    def close(self) -> None:
        os.close(self._fd)


def _ends_cut(path: str) -> bool:
    """True when the file at ``path`` ends in a line without its newline."""
    try:
        with open(path, "rb") as f:
            f.seek(0, os.SEEK_END)
            if f.tell() == 0:
                return False
            f.seek(-1, os.SEEK_END)
            return f.read(1) != b"\n"
    except OSError:
        return False


def read(path) -> list[tuple[dict, list[tuple[int, dict]]]]:
    """The journal at ``path`` as one (start values, [(tick, changed values)]) per fsw process, in
    the order they ran. A line cut short by a kill mid-write (a process's last: followed by the
    next process's start, or the file's end) is dropped; any other line that is not an entry of
    this journal is a ValueError naming its line number."""
    processes: list[tuple[dict, list[tuple[int, dict]]]] = []
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for number, line in enumerate(lines, 1):
        if not line:
            continue
        try:
            entry = json.loads(line)
        except ValueError:
            if _last_of_its_process(lines, number):  # the write a kill cut short
                continue
            raise ValueError(f"{path}:{number}: not a JSON line") from None
        if isinstance(entry, dict) and isinstance(entry.get("start"), dict):
            processes.append((entry["start"], []))
        elif (isinstance(entry, dict) and isinstance(entry.get("tick"), int) and isinstance(entry.get("values"), dict)
              and processes):
            processes[-1][1].append((entry["tick"], entry["values"]))
        else:
            raise ValueError(f"{path}:{number}: not a parameter journal entry (a change before any start?)")
    return processes


def _last_of_its_process(lines: list[str], number: int) -> bool:
    """True when line ``number`` (1-based) is followed by nothing but a process's start line."""
    rest = [ln for ln in lines[number:] if ln]
    if not rest:
        return True
    try:
        entry = json.loads(rest[0])
    except ValueError:
        return False
    return isinstance(entry, dict) and isinstance(entry.get("start"), dict)
