"""``hil monitor``: a non-finite --timeout or --duration is a usage error (one line, exit 2),
not a live view that never ends (README "hil run exit status": 2 = usage error)."""

from __future__ import annotations

import pytest

from tools.cli import main


@pytest.mark.parametrize("argv", [["--duration", "nan"], ["--duration", "inf"], ["--duration", "-1"],
                                  ["--timeout", "nan", "--once"], ["--timeout", "inf", "--once"]])
def test_non_finite_times_are_usage_errors(argv, capsys):
    assert main(["monitor", "--url", "udpin:127.0.0.1:0", *argv]) == 2
    err = capsys.readouterr().err
    assert "must be" in err and len(err.strip().splitlines()) == 1
