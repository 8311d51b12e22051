"""Regression examples of what the atheris campaign of review 14c's fix found (tests/fuzz/README.md,
"What the fuzzing found", item 12): ``python -m fsw.main --param`` with an id holding a newline
printed a two-line error (found by ``scripts/fuzz_atheris.py fsw_param``; failed before)."""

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
