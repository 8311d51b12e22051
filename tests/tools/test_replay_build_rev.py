"""``hil replay RUN --build REV``: the fsw of a git revision of this repository, exported with
``git archive`` to a temporary directory that is removed after; one-line usage errors (exit 2)
for a name that is neither a directory nor a revision, and for a directory with no fsw."""

from __future__ import annotations

import glob
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FIXTURE = ROOT / "tests" / "data" / "replay" / "rv_roll"


def _hil(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_replay_against_a_git_revision_is_identical_and_leaves_no_copy():
    if subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True).returncode != 0:
        pytest.skip("not a git checkout")
    pattern = os.path.join(tempfile.gettempdir(), "hil-replay-build-*")
    before = set(glob.glob(pattern))
    proc = _hil("replay", str(FIXTURE), "--build", "HEAD")
    # the committed flight code flew the stored reference: bit-exact, as the working tree does
    assert proc.returncode == 0 and "identical" in proc.stdout and "build HEAD" in proc.stdout, \
        proc.stdout + proc.stderr[-400:]
    assert set(glob.glob(pattern)) == before  # the exported tree is removed


def test_replay_build_usage_errors(tmp_path):
    for build, why in (("no-such-revision-15b", "neither a directory nor a git revision"),
                       (str(tmp_path), "no fsw package there")):
        proc = _hil("replay", str(FIXTURE), "--build", build, timeout=60)
        assert proc.returncode == 2 and why in proc.stderr and "Traceback" not in proc.stderr, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
