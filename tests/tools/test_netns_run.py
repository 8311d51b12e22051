"""Integration: ``hil run --can udp_multicast:GROUP`` inside a private network namespace.

DESIGN.md "Transports": udp_multicast may only run where nothing can leave the machine. The
bench re-runs itself under ``unshare -rn`` (tools.netns: only ``lo`` exists, multicast routed
to it); the MAVLink socket is opened outside and inherited, so telemetry still reaches a
ground station on the host's loopback.
"""

from __future__ import annotations

import socket
import subprocess
import sys

import pytest

from tests.tools.test_run_bench import ROOT, _env, hil_subprocess, summary
from tools import netns

WHY = netns.available()


@pytest.mark.skipif(WHY is not None, reason=f"no private network namespace here: {WHY}")
def test_udp_multicast_run_in_a_namespace_with_telemetry_outside(tmp_path):
    ground = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    ground.bind(("127.0.0.1", 0))
    ground.settimeout(0.2)
    port = ground.getsockname()[1]
    out = tmp_path / "mc"
    proc = hil_subprocess(["run", "rv_roll_const_q", "--can", "udp_multicast:239.74.163.2", "--duration", "2",
                           "--no-plots", "--out", str(out), "--mavlink", f"udpout:127.0.0.1:{port}"])
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = summary(out)
    assert s["transport"] == "udp_multicast:239.74.163.2 (two processes)"
    assert s["completed"] and s["ticks"] == 2000 and s["frames_lost"] == 0 and s["integrity_errors"] == 0
    got = 0
    try:
        while True:
            data = ground.recv(4096)
            got += data[:1] == b"\xfd"  # MAVLink 2 start byte
    except socket.timeout:
        pass
    finally:
        ground.close()
    assert got >= 10  # 2 s of 50 Hz telemetry from inside the namespace reached the host


def test_netns_helper_refuses_outside_a_namespace():
    # without unshare, lo cannot be reconfigured (or other interfaces exist): exit 3, one line
    proc = subprocess.run([sys.executable, "-m", "tools.netns", "true"], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 3 and proc.stderr.startswith("netns: ")


def test_udp_multicast_refused_without_namespace_support(monkeypatch, capsys):
    from tools import cli
    monkeypatch.setattr(netns, "available", lambda: "the 'unshare' command (util-linux) is not installed")
    monkeypatch.delenv("HIL_NETNS", raising=False)
    assert cli.main(["run", "rv_roll_const_q", "--can", "udp_multicast:239.74.163.2", "--duration", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "private network namespace" in err and "unshare" in err
