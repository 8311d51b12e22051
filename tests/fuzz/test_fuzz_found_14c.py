"""Regression examples of what the atheris campaign of review 14c's fix found (tests/fuzz/README.md,
"What the fuzzing found", items 12 and 13): ``python -m fsw.main --param`` with an id holding a
newline printed a two-line error, and an option written ``--OPT=--`` raised a traceback out of
``fsw.main`` and ``hil`` (both found by ``scripts/fuzz_atheris.py fsw_param``; failed before)."""

from __future__ import annotations

import contextlib
import io

import pytest

from fsw import main as fsw_main


@pytest.mark.parametrize("item", ["\n.+/\n.+/=1", "RR_\rKP=2", "a\nb="])
def test_fsw_param_with_a_newline_in_its_id_is_refused_in_one_line(monkeypatch, item):
    monkeypatch.setattr(fsw_main, "die_with_parent", lambda: None)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = fsw_main.main(["--app", "rv_roll", "--can", "nosuchbus:x", "--mavlink", "none",
                                f"--param={item}"])
    text = err.getvalue()
    assert status == 2 and text.count("\n") == 1 and "\r" not in text and text.startswith("fsw: "), text


# found by scripts/fuzz_atheris.py fsw_param (then tried on hil): argparse 3.11 turns an option
# written --OPT=-- into an empty list; --param=-- raised AttributeError out of fsw.main, and
# hil run / analyze --set=-- the same out of parse_sets (tracebacks). Failed before.
@pytest.mark.parametrize("argv", [["run", "rv_roll_const_q", "--set=--"], ["analyze", "roll", "--set=--"]])
def test_hil_option_valued_double_dash_is_a_one_line_usage_error(capsys, argv):
    from tools import cli
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hil: error: "), err


def test_fsw_param_valued_double_dash_is_a_one_line_error(monkeypatch):
    monkeypatch.setattr(fsw_main, "die_with_parent", lambda: None)
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = fsw_main.main(["--app", "rv_roll", "--can", "nosuchbus:x", "--mavlink", "none", "--param=--"])
    assert status == 2 and err.getvalue().count("\n") == 1, err.getvalue()
