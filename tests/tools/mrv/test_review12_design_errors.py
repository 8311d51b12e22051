"""Review of issue 12 (``hil design mrv``, controller CG): a CG without trim is a usage error.

``CTRL_CG`` / ``control.cg_frac`` is accepted in [0.60, 0.75] (``fsw/apps/mrv/app.py``), but at
0.70 the analytic model has no trim beyond ~19 deg total alpha (README, seed 003: "the 70 %
model has no trim beyond ~19 deg"), so the tables cannot be built. ``python -m
tools.mrv.tables --cg 0.70`` refuses that with exit 2 (``test_tables.py``); ``hil design mrv
--set control.cg_frac=0.70`` and ``hil run mrv_roll90 --set control.cg_frac=0.70`` instead
end in a Python traceback (RuntimeError from ``plant_sim.mrv.trim.trim``) with exit 1, which
``hil run --help`` defines as "a criterion failed". The common standard: one clear line,
exit 2, no traceback.
"""

from __future__ import annotations

import pytest

from tests.tools.test_run_bench import hil_subprocess


@pytest.mark.parametrize("argv", [
    ["design", "mrv", "--set", "control.cg_frac=0.70", "--out", "{tmp}/c70.py"],
    ["run", "mrv_roll90", "--set", "control.cg_frac=0.70", "--out", "{tmp}/run", "--can", "virtual",
     "--mavlink", "none"],
])
def test_controller_cg_without_trim_is_a_one_line_usage_error(tmp_path, argv):
    proc = hil_subprocess([a.replace("{tmp}", str(tmp_path)) for a in argv], timeout=120)
    # before: exit 1 and "Traceback ... RuntimeError: no trim at alpha_t=0.3436 rad"
    assert "Traceback" not in proc.stderr, proc.stderr[-600:]
    assert proc.returncode == 2, proc.stderr[-600:]
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "0.7" in lines[0], lines
    assert not (tmp_path / "c70.py").exists()


def test_level_start_without_trim_is_a_one_line_usage_error(tmp_path):
    # plant_sim/mrv/io.py check_settings: "entry.level needs entry.h_ft at or below 150,000 ft";
    # at 150,000 ft and the scenario's 9,000 ft/s plant_sim.mrv.level finds no level trim
    # ("no trim at alpha_t=0.78 rad"): before, a traceback (RuntimeError) and exit 1
    proc = hil_subprocess(["run", "mrv_roll90", "--set", "entry.h_ft=150000", "--set",
                           "run.duration_s=0.1", "--out", str(tmp_path / "run"), "--can", "virtual",
                           "--mavlink", "none"], timeout=120)
    assert "Traceback" not in proc.stderr, proc.stderr[-600:]
    assert proc.returncode == 2, proc.stderr[-600:]
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, lines
