"""Test helper: fly ``hil run`` with one package of this tree replaced by a copy with a bug put in
(a law that raises or hangs at a tick, a plant that raises or stalls), and ``hil replay`` its
recording (the review 15e tests of replay and realtime against broken builds)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: rv_roll's control task, before its first input check (fsw/apps/rv_roll/app.py): a law bug goes here
LAW_ANCHOR = "        self.tick = tick\n        healthy = self.rate_in.update(tick) and self.rate_valid\n"
LAW_FILE = "fsw/apps/rv_roll/app.py"
#: the rv_roll plant model's step, first lines (plant_sim/rv_roll/model.py): a plant bug goes here
PLANT_ANCHOR = "        prm = self.prm\n        if prm.thruster_dead_ticks:\n"
PLANT_FILE = "plant_sim/rv_roll/model.py"


def patched(tmp: Path, file: str, anchor: str, code: str, tail: str = "") -> Path:
    """A build directory under ``tmp``: a copy of the package of ``file`` (its first path part)
    with ``code`` (lines of the anchor's indentation) put before the last line of ``anchor`` in
    ``file`` and ``tail`` appended to it. Fails when the anchor is not there once."""
    build = tmp / "build"
    package = file.split("/")[0]
    shutil.copytree(ROOT / package, build / package, ignore=shutil.ignore_patterns("__pycache__"))
    path = build / file
    text = path.read_text()
    assert text.count(anchor) == 1, f"setup: {file} changed; update the anchor"
    head, last = anchor.rstrip("\n").rsplit("\n", 1) if "\n" in anchor.rstrip("\n") else ("", anchor.rstrip("\n"))
    new = (head + "\n" if head else "") + code + last + "\n"
    path.write_text(text.replace(anchor, new, 1) + tail)
    return build


def law_raises_at(tmp: Path, tick: int, message: str) -> Path:
    """A build whose rv_roll control task raises ``ZeroDivisionError(message)`` at ``tick``."""
    return patched(tmp, LAW_FILE, LAW_ANCHOR, f"        if tick == {tick}:\n"
                                              f"            raise ZeroDivisionError({message!r})\n")


def hil(build: Path, *args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``hil ARGS`` run from ``build``: python -m puts the working directory first on sys.path, so
    the copied package comes from the build and everything else from this tree."""
    env = {**os.environ, "PYTHONPATH": str(ROOT) + (os.pathsep + os.environ["PYTHONPATH"]
                                                    if os.environ.get("PYTHONPATH") else "")}
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=build, env=env,
                          capture_output=True, text=True, timeout=timeout)


def replay(*args) -> subprocess.CompletedProcess:
    """``hil replay ARGS`` with this tree."""
    return subprocess.run([sys.executable, "-m", "tools.cli", "replay", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def verdict(proc: subprocess.CompletedProcess, build: Path) -> tuple[int, str]:
    """(exit status, result line) of a replay, the build's name taken out (to compare two builds')."""
    return proc.returncode, proc.stdout.replace(f", build {build}", "")
