"""Review 15b (issue 15, "hil replay RUN_DIR [--build ...]"): the build option is missing.

The issue names the command line `hil replay RUN_DIR [--build ...]`: the recorded run fed to a
fresh fsw of a chosen flight build, identical for the same build, a readable diff when a law
changed. `hil replay` has no `--build` (``tools/replay_cmd.py``: `run_dir`, `--param`,
`--timeout`), and the README neither offers it nor lists it under "Not done yet": the only way to
replay another build is to run `hil` from that build's tree. Reproduced:

    hil replay tests/data/replay/rv_roll --build .   ->  "hil: error: unrecognized arguments:
                                                          --build .", exit 2

Checked here with the reading of `--build DIR` as a flight build's source tree (this one: the
same build, so identical, exit 0), and a copy of it with one gain of the spin app changed (a
changed law: exit 1 and the first differing tick). The same edit run from the copy's own tree
(`cd COPY; python -m tools.cli replay tests/data/replay/spin`) gives "DIFFERENT in 355 ticks;
first at tick 18: FIN_CMD.DP: recorded 130, replayed 129".
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "tests" / "data" / "replay"


def _hil(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_replay_offers_build():
    proc = _hil("replay", "--help")
    assert "--build" in proc.stdout, proc.stdout


def test_replay_with_this_tree_as_the_build_is_identical():
    proc = _hil("replay", str(FIXTURES / "rv_roll"), "--build", str(ROOT))
    assert proc.returncode == 0, proc.stdout + proc.stderr[-600:]
    assert "identical" in proc.stdout


def test_replay_with_a_changed_build_shows_the_first_difference(tmp_path):
    build = tmp_path / "build"
    build.mkdir()
    subprocess.run(f"git archive HEAD | tar -x -C {build}", shell=True, cwd=ROOT, check=True)
    coeffs = build / "fsw" / "apps" / "spin" / "coefficients.py"
    text = coeffs.read_text()
    # the three-loop K_q (section VIII's K_q3 = 0.2594 as 557057258 * 2**-31) made 0.5 % larger
    assert "THREE_LOOP_K_Q = (557057258, 31)" in text and "TWO_LOOP_K_Q = (943604315, 32)" in text
    coeffs.write_text(text.replace("THREE_LOOP_K_Q = (557057258, 31)", "THREE_LOOP_K_Q = (560000000, 31)")
                      .replace("TWO_LOOP_K_Q = (943604315, 32)", "TWO_LOOP_K_Q = (950000000, 32)"))
    proc = _hil("replay", str(FIXTURES / "spin"), "--build", str(build))
    assert proc.returncode == 1, proc.stdout + proc.stderr[-600:]
    assert "DIFFERENT" in proc.stdout and "first at tick" in proc.stdout and "FIN_CMD" in proc.stdout
