"""Dependency direction (DESIGN.md "Layout", a contract) and the purity of the control laws.

``tools -> {fsw, plant_sim, interfaces}``, ``fsw -> interfaces``, ``plant_sim -> interfaces``;
fsw and plant_sim meet only on the wire. Checked twice: import-linter with the contracts of
pyproject.toml, and an independent AST walk of fsw/laws.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).parent / "lint-imports"
FORBIDDEN_IN_LAWS = {"interfaces", "tools", "time", "logging", "can", "pymavlink", "plant_sim",
                     "socket", "os", "random", "numpy"}


@pytest.mark.skipif(not LINT.exists(), reason="import-linter not installed in this environment")
def test_import_linter_contracts_kept():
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


LAW_FILES = sorted((ROOT / "fsw" / "laws").glob("*.py"))


def test_law_modules_found():
    names = {p.name for p in LAW_FILES}
    assert {"roll_switching.py", "roll_angle.py"} <= names


@pytest.mark.parametrize("path", LAW_FILES, ids=lambda p: p.name)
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
