"""Usage errors of the signing options (issue 14, review 14b, minor items).

- ``--mavlink-unsigned-reads`` only means something with a key: without one it is a one-line
  usage error (``hil run``: exit 2; the fsw: exit 2 via its telemetry set-up), not silently
  ignored.
- A key file that cannot be used, named by ``$HIL_MAVLINK_KEY_FILE`` rather than the option,
  gets an error naming the variable (the user did not type that path), in ``hil run`` and
  ``hil monitor``; named by the option, the option.
"""

from __future__ import annotations

import argparse

import pytest

from fsw import main as fsw_main
from interfaces.mavlink.signing import KEY_ENV
from tools.cli import main


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and err.startswith("hil: error: "), err
    return err


def test_hil_run_unsigned_reads_without_a_key_is_a_usage_error(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(KEY_ENV, raising=False)
    rc = main(["run", "rv_roll_const_q", "--mavlink-unsigned-reads", "--out", str(tmp_path / "r")])
    assert rc == 2
    assert "--mavlink-unsigned-reads" in _one_line_error(capsys)
    assert not (tmp_path / "r").exists()  # refused before anything ran


def test_fsw_unsigned_reads_without_a_key_is_refused(monkeypatch):
    monkeypatch.delenv(KEY_ENV, raising=False)
    args = argparse.Namespace(mavlink="udpout:127.0.0.1:9", mavlink_fd=None, mode="lockstep",
                              tlog=None, mavlink_key=None, mavlink_unsigned_reads=True)
    module = fsw_main.app_module("rv_roll")
    with pytest.raises(ValueError, match="--mavlink-unsigned-reads: only with a key"):
        fsw_main._telemetry(args, module, module.new_param_table(), lambda: 0)


def _open_key(tmp_path):
    path = tmp_path / "k.key"
    path.write_bytes(bytes(32))
    path.chmod(0o644)  # readable by others: refused
    return path


@pytest.mark.parametrize("argv", [["run", "rv_roll_const_q"], ["monitor", "--once"]],
                         ids=["run", "monitor"])
def test_a_bad_key_from_the_environment_names_the_variable(tmp_path, capsys, monkeypatch, argv):
    monkeypatch.setenv(KEY_ENV, str(_open_key(tmp_path)))
    assert main([*argv, "--out", str(tmp_path / "r")] if argv[0] == "run" else argv) == 2
    err = _one_line_error(capsys)
    assert f"{KEY_ENV}: key file" in err and "mode 0644" in err


def test_a_bad_key_from_the_option_names_the_option(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(KEY_ENV, raising=False)
    assert main(["monitor", "--once", "--key", str(_open_key(tmp_path))]) == 2
    assert "--key: key file" in _one_line_error(capsys)
