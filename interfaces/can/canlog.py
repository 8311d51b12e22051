"""The run's CAN log: every frame the plant sent or received, in a format chosen by extension.

python-can writes and reads each format (``can.Logger`` / ``can.LogReader``):

* ``.log`` -- the default (``RUN_DIR/can.log``): can-utils' candump text format, one frame a
  line with the full time stamp, every frame on interface ``vcan0``; ``canplayer`` replays it
  onto a Linux CAN bus, ``hil replay`` and ``hil export`` read it, and the stored reference runs
  (``tests/data/replay/``) are in it;
* ``.asc`` -- Vector ASCII (CANalyzer / CANoe), text;
* ``.blf`` -- Vector binary logging format, compressed (the most compact for long runs; complete
  only once the run ends: a killed run leaves its last container unwritten);
* ``.csv`` -- python-can's CSV (timestamp, id, flags, dlc, data);
* ``.trc`` -- PEAK PCAN-View trace;
* ``.mf4`` -- ASAM MDF 4 (needs the optional ``asammdf`` package: ``pip install asammdf``; the
  project's test extra installs it, a plain install does not).

The bench has one bus, so every format gets every frame on its writer's default channel (1 in
``.asc`` / ``.blf`` / ``.mf4``, ``vcan0`` in ``.log``): python-can would otherwise make a channel
number of the digits in a bus name such as ``localbus:run-4242-17``, splitting one bus in two
and overflowing the 8-bit (MF4) or 16-bit (BLF) channel field, or write that name as a candump
interface longer than Linux allows (15 characters). The direction is the plant's: the frames it
sent are ``Tx`` (``is_rx`` False, set by its node), those it received ``Rx``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import can

FORMATS = (".log", ".asc", ".blf", ".csv", ".trc", ".mf4")
DEFAULT_NAME = "can.log"


def check_can_log_path(path: Path, check_dir: bool = True) -> str | None:
    """Why ``path`` cannot take a CAN log (one line), or None; ``check_dir=False`` when its
    directory is made later (the run directory)."""
    ext = path.suffix.lower()
    if ext not in FORMATS:
        return f"{path}: unknown CAN log format {ext or '(no extension)'!r}: use one of {', '.join(FORMATS)}"
    if ext == ".mf4" and importlib.util.find_spec("asammdf") is None:
        return f"{path}: .mf4 needs the asammdf package (pip install asammdf)"
    if path.is_dir():
        return f"{path}: is a directory (a CAN log is a file)"
    if check_dir and not path.parent.is_dir():
        return f"{path}: directory {path.parent} does not exist"
    return None


def can_log_entry(run_dir: Path, path: Path) -> str:
    """Where a run's CAN log went, as its ``summary.json`` records it (``can_log``): the file name
    when it is in the run directory, else its absolute path (``hil run --can-log PATH``)."""
    path = Path(path).resolve()
    return path.name if path.parent == Path(run_dir).resolve() else str(path)


def run_can_log(run_dir: Path, summary: dict) -> Path:
    """The CAN log of the run in ``run_dir`` (its summary's ``can_log``; ``can.log`` for a run
    recorded before the summary said); raises ValueError (one line) when that file is missing."""
    entry = summary.get("can_log") or DEFAULT_NAME
    path = Path(run_dir) / entry
    if not path.is_file():
        where = "" if entry == DEFAULT_NAME else " (hil run --can-log)"
        raise ValueError(f"{run_dir}: the run's CAN log {path}{where} is missing")
    return path


class _OneChannel(can.Listener):
    """A python-can writer that gets every frame on its default channel (the bench's one bus)."""

    def __init__(self, writer: can.Listener) -> None:
        self.writer = writer
        self.file = getattr(writer, "file", None)  #: flushed by the plant (plant_sim.main.logs_flusher)

    def on_message_received(self, msg: can.Message) -> None:
        channel, msg.channel = msg.channel, None
        try:
            self.writer.on_message_received(msg)
        finally:
            msg.channel = channel

    def stop(self) -> None:
        self.writer.stop()


def open_can_log(path: Path) -> can.Listener:
    """python-can's writer for ``path`` (format from its extension; see :func:`check_can_log_path`)."""
    why = check_can_log_path(path)
    if why:
        raise ValueError(why)
    return _OneChannel(can.Logger(str(path)))
