"""Review of issue 9: Ctrl-C on ``hil run`` (SIGINT to the whole foreground process group).

The README says a run stopped by SIGTERM writes every side's counters, and
``test_run_contract.py::test_sigterm_to_hil_writes_every_counter`` sends SIGTERM to the ``hil``
process alone. A user stops a run with Ctrl-C: the terminal sends SIGINT to ``hil``, the fsw and
the plant at once. Reproduced on 0bbe9dc: ``plant_stats.json`` is never written (the summary's
``frames_lost``, ``integrity_errors``, ``duplicates`` and ``ticks`` are null, ``wire_clean``
fails) and ``fsw.stderr`` ends in a KeyboardInterrupt traceback. FAILS on the current code.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys

from tests.tools.test_run_bench import ROOT, _env, _procs_mentioning, summary
from tests.tools.test_run_contract import _wait_rows


def _default_sigint() -> None:
    # a shell starts background jobs with SIGINT ignored; a terminal's foreground job has it
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_ctrl_c_to_the_process_group_writes_every_counter(tmp_path):
    out = tmp_path / "ctrl-c"
    proc = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_fig22", "--out", str(out),
                             "--mavlink", "none", "--no-plots"], cwd=ROOT, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=_default_sigint)
    try:
        _wait_rows(out, proc, 1500)
        os.killpg(proc.pid, signal.SIGINT)        # what the terminal does on Ctrl-C
        stdout, stderr = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    assert proc.returncode == 3, stdout + stderr
    s = summary(out)
    assert s["completed"] is False and s["failure"] == "interrupted"
    missing = [side for side in ("plant", "fsw") if not (out / f"{side}_stats.json").exists()]
    assert not missing, f"no counters from {missing} after Ctrl-C"
    for side in ("plant", "fsw"):
        stats = json.loads((out / f"{side}_stats.json").read_text())
        assert stats["ticks"] > 1000 and stats["digest"]["sha256"]
    for key in ("frames_lost", "integrity_errors", "duplicates", "tick_gaps", "ticks"):
        assert s[key] is not None, key
    assert "Traceback" not in (out / "fsw.stderr").read_text() + (out / "plant.stderr").read_text()
    assert _procs_mentioning(str(out)) == []
