"""The flight image carries generated tables, not a design toolbox (issue 10).

A real ``python -m fsw.main`` process of each app, flown for a short lockstep run by
``hil run``, reports in ``fsw_stats.json`` which of numpy, scipy, matplotlib and control it
has loaded: none. (import-linter checks the same statically: ``tests/test_architecture.py``.)
Its own peak RSS (VmHWM) is reported too and stays well below the plant's, which does load numpy.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("scenario", ["rv_roll_const_q", "rollout_normal"])
def test_running_fsw_loads_no_design_toolbox(scenario, tmp_path):
    out = tmp_path / "run"
    # MAVLink telemetry on (its default, to 127.0.0.1): pymavlink is the largest thing the fsw loads
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "run", scenario, "--duration", "0.3",
                           "--no-plots", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    # a 0.3 s roll-out does not stop (criterion failed: exit 1); both processes ran to the end
    assert proc.returncode in (0, 1), proc.stdout + proc.stderr
    fsw = json.loads((out / "fsw_stats.json").read_text())
    plant = json.loads((out / "plant_stats.json").read_text())
    assert fsw["design_toolbox_loaded"] == []
    # its own resident peak (VmHWM, not the fork parent's ru_maxrss): the 40 MiB aim of issue 10
    assert fsw["peak_rss_kib"] < 40 * 1024
    assert plant["peak_rss_kib"] > fsw["peak_rss_kib"]
