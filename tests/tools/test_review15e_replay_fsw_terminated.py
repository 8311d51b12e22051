"""Review 15e (issue 15, "hil replay": "identical for the same build (bit-exact)"): a run whose fsw
was stopped from OUTSIDE (SIGTERM: an operator's ``kill``, a supervisor, ``systemd``; likewise
SIGKILL: the OOM killer) replays DIFFERENT against the very build that flew it.

Review 15c's fix replays the tick a recorded fsw "died in" for every run whose summary failure
matches ``flight software (exited with status|was killed by signal)`` (``tools/replay_cmd.py``
``FSW_DIED``), and calls the build DIFFERENT when it answers that tick ("the recorded fsw died in
this tick without an answer"). An fsw terminated by a signal did not die of its law: its
``fsw_stats.json`` says ``"error": "terminated by SIGTERM"``, the plant had sent the next tick's
frames, and no build replayed from the recording is ever sent that signal, so every build
(the one that flew the run included) answers the tick and is "DIFFERENT". Reproduced here:

    hil run rv_roll_const_q --duration 60 --out R &     # after ~2 s:  kill -TERM <fsw pid>
        ->  "RUN FAILED: flight software exited with status 143 near tick 9735: fsw: terminated by SIGTERM"
    hil replay R   (this tree, the build that flew R)
        ->  "... [the recorded fsw died in tick 9736 (no answer recorded): given to the replayed
             fsw, which answered it]: DIFFERENT in 1 ticks; first at tick 9736 ...", exit 1
    (kill -9 instead: "flight software was killed by signal 9 near tick 25000", the same DIFFERENT)

Acceptable: the same build replays identical (exit 0), the ticks the fsw answered compared, the
tick it was stopped in not held against the build (the result may say so).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LOG_BYTES = 60_000   #: [C] chosen: can.log this long (~1,000 ticks of rv_roll) before the fsw is stopped


def _fsw_child(parent: int) -> int | None:
    """The pid of ``parent``'s child running ``python -m fsw.main``, or None (not started yet)."""
    kids = subprocess.run(["pgrep", "-P", str(parent)], capture_output=True, text=True).stdout.split()
    for pid in kids:
        try:
            if b"fsw.main" in Path(f"/proc/{pid}/cmdline").read_bytes():
                return int(pid)
        except OSError:
            continue
    return None


def test_a_run_whose_fsw_was_terminated_replays_identical_with_its_own_build(tmp_path):
    run = tmp_path / "run"
    hil = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--duration", "60",
                            "--mavlink", "none", "--no-plots", "--out", str(run)], cwd=ROOT,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        until = time.monotonic() + 60
        while time.monotonic() < until:
            log = run / "can.log"
            if log.is_file() and log.stat().st_size > LOG_BYTES and (fsw := _fsw_child(hil.pid)):
                break
            time.sleep(0.05)
        else:
            raise AssertionError("setup: the run's fsw never got going")
        subprocess.run(["kill", f"-{signal.SIGTERM.value}", str(fsw)], check=True)
        hil.wait(60)
    finally:
        if hil.poll() is None:
            hil.kill()
            hil.wait()
    summary = json.loads((run / "summary.json").read_text())
    assert "terminated by SIGTERM" in (summary.get("failure") or ""), summary.get("failure")
    assert "SIGTERM" in (json.loads((run / "fsw_stats.json").read_text()).get("error") or "")
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "replay", str(run)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "identical" in proc.stdout, (
        "the build that flew the run is told it differs from it: " + (proc.stdout + proc.stderr).strip())
