"""Review 11e: ``--out`` that cannot be created ends in a traceback (exit 1).

Fix 11d refused ``--out FILE`` (an existing file) in one line; an ``--out`` *below* a file, or
in a directory the user may not write, still reaches ``out.mkdir(parents=True)`` after the run
list and the probe flight and ends ``NotADirectoryError: [Errno 20] Not a directory`` (or
``FileNotFoundError`` / ``PermissionError``), a traceback and exit 1, against the common
standard ("clear one-line errors for bad input (exit 2, no traceback)"). Reproduced on 2329d34:
``hil campaign small.toml --out afile/sub``.

What must hold: one line on stderr, exit 2, nothing flown. Fails on 2329d34.
"""

from __future__ import annotations

from tools import cli

GOOD = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_out_below_a_file_is_one_line_and_exit_2(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(GOOD)
    (tmp_path / "afile").write_text("x")
    try:
        rc = cli.main(["campaign", str(path), "--out", str(tmp_path / "afile" / "sub")])
    except OSError as exc:
        raise AssertionError(f"traceback: {type(exc).__name__}: {exc}") from None
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, (rc, err)
