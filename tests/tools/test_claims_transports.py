"""README "Transports (`--can SPEC`)": the rows the bus tests do not reach through ``hil run``:
``remote`` starts a python-can-remote server on 127.0.0.1 for the run, and ``socketcan`` on a
machine without AF_CAN is refused with one line."""

from __future__ import annotations

import json

import pytest

from interfaces.can import bus as busmod
from tools import cli, run_cmd


def test_plain_remote_starts_a_loopback_server_for_the_run(tmp_path, capsys, monkeypatch):
    started = []
    real = run_cmd.subprocess.Popen

    def popen(argv, *a, **kw):
        proc = real(argv, *a, **kw)
        started.append((list(argv), proc))
        return proc

    monkeypatch.setattr(run_cmd.subprocess, "Popen", popen)
    out = tmp_path / "remote"
    rc = cli.main(["run", "rv_roll_const_q", "--duration", "0.2", "--can", "remote", "--out", str(out),
                   "--mavlink", "none", "--no-plots"])
    assert rc == 0, capsys.readouterr()
    servers = [(argv, p) for argv, p in started if "can_remote" in argv]
    assert len(servers) == 1
    argv, server = servers[0]
    host = argv[argv.index("-H") + 1]
    assert host == "127.0.0.1" and "0.0.0.0" not in argv   # README: never 0.0.0.0
    assert server.poll() is not None                        # for the run only: stopped after it
    s = json.loads((out / "summary.json").read_text())
    assert "remote" in s["transport"] and "ws://127.0.0.1:" in s["transport"], s["transport"]
    assert s["ticks"] == 200 and s["criteria"]["wire_clean"]["ok"]


def test_socketcan_without_af_can_is_refused_by_hil_run_with_one_line(tmp_path, capsys):
    if busmod._af_can_available():
        pytest.skip("this machine has working AF_CAN")
    out = tmp_path / "sc"
    rc = cli.main(["run", "rv_roll_const_q", "--duration", "0.2", "--can", "socketcan:vcan0", "--out", str(out),
                   "--mavlink", "none", "--no-plots"])
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert rc == 2 and len(err) == 1 and "AF_CAN" in err[0], err
    assert not out.exists()   # refused before any directory is made
