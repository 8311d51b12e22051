"""The flight image's generated coefficient tables never drift from their design.

For every app with designed controllers (``tools.<app>.design``), a fresh design must give
exactly the checked-in ``fsw/apps/<app>/coefficients.py``; its DIGEST must be the hash of its
tables; and ``hil design`` refuses what it cannot do with one line and exit 2.
"""

from __future__ import annotations

import hashlib
import importlib

import pytest

from tools import apps, coefficients
from tools.cli import main as hil

DESIGNED = [a for a in apps.names() if coefficients.design_module(a) is not None]


def test_some_app_has_designed_tables():
    assert "rollout" in DESIGNED


@pytest.mark.parametrize("app", DESIGNED)
def test_checked_in_tables_equal_a_fresh_design(app):
    fresh = coefficients.design_module(app).generate()
    on_disk = coefficients.checked_in_path(app).read_text()
    assert fresh == on_disk, f"fsw/apps/{app}/coefficients.py differs from its design: run `hil design {app}`"


@pytest.mark.parametrize("app", DESIGNED)
def test_digest_is_the_hash_of_the_tables(app):
    text = coefficients.checked_in_path(app).read_text()
    body = text[text.index("DIGEST = "):].split("\n", 2)[2]
    module = importlib.import_module(f"fsw.apps.{app}.coefficients")
    assert module.DIGEST == hashlib.sha256(body.rstrip("\n").encode()).hexdigest()


def test_check_passes_on_the_checked_in_tables(capsys):
    assert hil(["design", "rollout", "--check"]) == 0
    assert "up to date" in capsys.readouterr().out


def test_design_for_other_parameters_differs_and_loads(tmp_path):
    out = tmp_path / "c20.py"
    assert hil(["design", "rollout", "--set", "control.heading_rolloff_hz=20", "--out", str(out)]) == 0
    from fsw.main import load_coefficients
    module = load_coefficients("rollout", str(out))
    assert module.DESIGN["HDG_ROLLOFF"] == 20.0
    default = load_coefficients("rollout")
    assert module.HEADING_STEERING != default.HEADING_STEERING      # the roll-off is in the tables
    assert module.PRESSURE == default.PRESSURE                      # the pressure loop is not


@pytest.mark.parametrize("argv, says", [
    (["design", "rv_roll"], "no designed tables"),
    (["design", "nosuch"], "unknown app"),
    (["design", "rollout", "--set", "CTRL_SLIP=0.2"], "not a design parameter"),
    (["design", "rollout", "--set", "HDG_ROLLOFF=9999"], "out of range"),
    (["design", "rollout", "--check", "--set", "HDG_ROLLOFF=20"], "takes no --set"),
])
def test_usage_errors_are_one_line_exit_2(argv, says, capsys):
    assert hil(argv) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and "\n" not in err
