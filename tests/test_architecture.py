"""Dependency direction (DESIGN.md "Layout", a contract) and the purity of the control laws.

``tools -> {fsw, plant_sim, interfaces}``, ``fsw -> interfaces``, ``plant_sim -> interfaces``;
fsw and plant_sim meet only on the wire; the flight image imports no design toolbox. Checked
twice: import-linter with the contracts of pyproject.toml (required in CI), and an independent
AST walk of the flight law modules; what a running fsw process has loaded is checked in
``tests/tools/test_run_bench.py`` (its ``fsw_stats.json``).
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).parent / "lint-imports"
FORBIDDEN_IN_LAWS = {"interfaces", "tools", "time", "logging", "can", "pymavlink", "plant_sim",
                     "socket", "os", "random", "numpy"}


def test_import_linter_contracts_kept():
    if not LINT.exists():
        if os.environ.get("CI"):
            pytest.fail("import-linter (lint-imports) is missing in CI: the contracts went unchecked")
        pytest.skip("import-linter not installed in this environment")
    proc = subprocess.run([str(LINT)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 broken" in proc.stdout


def _imported_roots(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    roots = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            roots.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and node.module:
                roots.add(node.module.split(".")[0])
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "__import__":
            if node.args and isinstance(node.args[0], ast.Constant):
                roots.add(str(node.args[0].value).split(".")[0])
    return roots


#: every module of every flight app package but the generated tables, and the shared kernels
LAW_FILES = sorted([p for p in (ROOT / "fsw" / "apps").rglob("*.py") if p.name != "coefficients.py"]
                   + [ROOT / "fsw" / n for n in ("filters.py", "fixedpoint.py", "integral_cascade.py",
                                                 "coefficients.py", "trig.py", "trig_table.py", "cordic.py",
                                                 "recip.py", "lookup.py", "mat3.py")])
FORBIDDEN_IN_FLIGHT = {"numpy", "scipy", "matplotlib", "control", "tools"}


def test_law_modules_found():
    names = {str(p.relative_to(ROOT / "fsw")) for p in LAW_FILES}
    assert {"apps/rv_roll/switching.py", "apps/rollout/chain.py", "filters.py"} <= names


@pytest.mark.parametrize("path", sorted((ROOT / "fsw").rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_flight_image_imports_no_design_toolbox(path):
    bad = _imported_roots(path) & FORBIDDEN_IN_FLIGHT
    assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


@pytest.mark.parametrize("path", LAW_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_laws_import_no_io_wire_or_clock(path):
    bad = _imported_roots(path) & FORBIDDEN_IN_LAWS
    assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_fsw_and_plant_never_import_each_other():
    for side, other in (("fsw", "plant_sim"), ("plant_sim", "fsw")):
        for path in (ROOT / side).rglob("*.py"):
            assert other not in _imported_roots(path), f"{path.relative_to(ROOT)} imports {other}"


def test_interfaces_import_neither_side():
    for path in (ROOT / "interfaces").rglob("*.py"):
        bad = _imported_roots(path) & {"fsw", "plant_sim", "tools"}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"
