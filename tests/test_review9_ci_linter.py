"""Review of issue 9: "The import-linter test skips silently when lint-imports is missing: in CI
it must fail instead."

``tests/test_architecture.py::test_import_linter_contracts_kept`` fails only when the
environment variable ``CI`` is set. The project's CI entry point, ``.ci/run`` (``scripts/
check_lowest_pins.sh`` then ``scripts/test.sh``), sets no ``CI``: run the way ``.ci/run`` runs
it, with ``lint-imports`` missing, the test still skips. FAILS on 0bbe9dc.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_PROBE = """
import pytest, sys
from pathlib import Path
import tests.test_architecture as arch
arch.LINT = Path("/nonexistent/lint-imports")       # the linter is missing
try:
    arch.test_import_linter_contracts_kept()
except pytest.skip.Exception:
    sys.exit(10)                                       # skipped
except pytest.fail.Exception:
    sys.exit(11)                                       # failed, as issue 9 asks for CI
sys.exit(12)
"""


def _ci_environment() -> dict:
    """The environment the CI scripts give pytest: the caller's, plus what ``.ci/run``,
    ``scripts/check_lowest_pins.sh`` and ``scripts/test.sh`` export themselves."""
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    for script in (ROOT / ".ci" / "run", ROOT / "scripts" / "check_lowest_pins.sh", ROOT / "scripts" / "test.sh"):
        if script.exists():
            for name, value in re.findall(r"^\s*export\s+(\w+)=(\S*)", script.read_text(), re.M):
                env[name] = value.strip("\"'")
    return env


def test_missing_linter_fails_when_run_as_ci_runs_it():
    proc = subprocess.run([sys.executable, "-c", _PROBE], cwd=ROOT, env=_ci_environment(),
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode in (10, 11), proc.stderr
    assert proc.returncode == 11, "with lint-imports missing, the CI run of test_architecture skips"
