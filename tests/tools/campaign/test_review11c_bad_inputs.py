"""Review 11c: bad input to ``hil campaign`` that is not refused in one line with exit 2.

Common standard: "clear one-line errors for bad input (exit 2, no traceback)"; issue 11: bad
campaign files refused with one line and exit 2. Reproduced on 398f724:

* ``--scheduler tcp://127.0.0.1:9`` (no scheduler there): after 20 s a traceback ending
  ``OSError: Timed out trying to connect to tcp://127.0.0.1:9 after 20 s``, exit 1;
  ``--scheduler nonsense::``: a traceback ending ``ValueError: invalid address 'nonsense::'``, exit 1;
* a key both fixed and varied: ``[campaign] set = { "vehicle.y0_ft" = 0.004 }`` beside a
  dispersion of ``vehicle.y0_ft``, or a sweep whose ``set`` and ``grid`` both give
  ``thruster.F0_lbf``: accepted, the fixed value silently dropped (``--dry-run`` lists the drawn
  or swept values only). The spec refuses "varied twice" between a sweep and a dispersion
  (tools/campaign/spec.py) but not these two.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from tools import cli

ROOT = Path(__file__).resolve().parents[3]
GOOD = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.2 }
collect = ["roll_rate_max_rad_s"]
"""


@pytest.mark.slow
@pytest.mark.parametrize("address", ["tcp://127.0.0.1:9", "nonsense::"])
def test_a_scheduler_that_cannot_be_reached_is_one_line_and_exit_2(tmp_path, address):
    path = tmp_path / "c.toml"
    path.write_text(GOOD)
    proc = subprocess.run([sys.executable, "-m", "tools.cli", "campaign", str(path), "--scheduler", address,
                           "--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr[-300:]
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


@pytest.mark.parametrize("text", [
    GOOD.replace('"run.duration_s" = 0.2', '"run.duration_s" = 0.2, "vehicle.y0_ft" = 0.004')
    + '[dispersions]\n"vehicle.y0_ft" = { dist = "uniform", lo = 0.002, hi = 0.008 }\n',
    GOOD + '[[sweep]]\nname = "f"\ngrid = { "thruster.F0_lbf" = [5.0, 10.0] }\nset = { "thruster.F0_lbf" = 20.0 }\n',
], ids=["fixed_and_dispersed", "sweep_set_and_axis"])
def test_a_key_both_fixed_and_varied_is_refused(tmp_path, capsys, text):
    path = tmp_path / "c.toml"
    path.write_text(text)
    rc = cli.main(["campaign", str(path), "--dry-run"])
    err = capsys.readouterr().err
    assert rc == 2, "a fixed value silently replaced by the varied one"
    assert len(err.strip().splitlines()) == 1 and ("vehicle.y0_ft" in err or "thruster.F0_lbf" in err)
