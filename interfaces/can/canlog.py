"""The run's CAN log: every frame the plant sent or received, in a format chosen by extension.

python-can writes and reads each format (``can.Logger`` / ``can.LogReader``):

* ``.log`` -- the default (``RUN_DIR/can.log``): can-utils' candump text format, one frame a
  line with the full time stamp; ``canplayer`` replays it onto a Linux CAN bus, ``hil replay`` and
  ``hil export`` read it, and the stored reference runs (``tests/data/replay/``) are in it;
* ``.asc`` -- Vector ASCII (CANalyzer / CANoe), text;
* ``.blf`` -- Vector binary logging format, compressed (the most compact for long runs; complete
  only once the run ends: a killed run leaves its last container unwritten); every frame on
  channel 1 (the bench has one bus; python-can would make a channel number of the digits in a
  bus name such as ``localbus:run-4242-17`` and overflow BLF's 16-bit field);
* ``.csv`` -- python-can's CSV (timestamp, id, flags, dlc, data);
* ``.trc`` -- PEAK PCAN-View trace;
* ``.mf4`` -- ASAM MDF 4 (needs the ``asammdf`` package, not installed by default).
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
    if check_dir and not path.parent.is_dir():
        return f"{path}: directory {path.parent} does not exist"
    return None


class _OneChannelBLF(can.BLFWriter):
    """python-can's BLF writer with every frame on its ``channel`` (1)."""

    def on_message_received(self, msg: can.Message) -> None:
        channel, msg.channel = msg.channel, None
        try:
            super().on_message_received(msg)
        finally:
            msg.channel = channel


def open_can_log(path: Path) -> can.Listener:
    """python-can's writer for ``path`` (format from its extension; see :func:`check_can_log_path`)."""
    why = check_can_log_path(path)
    if why:
        raise ValueError(why)
    if path.suffix.lower() == ".blf":
        return _OneChannelBLF(str(path))
    return can.Logger(str(path))
