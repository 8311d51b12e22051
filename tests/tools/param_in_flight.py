"""Test helper: fly ``hil run`` with a MAVLink link and set one fsw parameter in flight, as
``hil monitor --set-param`` would (the replay tests of in-flight changes)."""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def fly_with_param_set(run_args: list[str], run_dir: Path, param: str, value: float, after_ms: int,
                       before_ms: int | None = None) -> str:
    """``hil run RUN_ARGS --out RUN_DIR`` with MAVLink on loopback; while the fsw's ATTITUDE says
    ``after_ms`` of flight time (lockstep: simulated) or more (and less than ``before_ms``, if
    given), PARAM_SET ``param`` = ``value`` until the fsw's PARAM_VALUE echoes it. Asserts that it
    did and that the run passed; returns its output."""
    from pymavlink import mavutil

    port = _free_udp_port()
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", *run_args,
                            "--mavlink", f"udpout:127.0.0.1:{port}", "--out", str(run_dir), "--no-plots"],
                           cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    link = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    acked = False
    try:
        deadline = time.monotonic() + 60
        while not acked and time.monotonic() < deadline and run.poll() is None:
            msg = link.recv_match(blocking=True, timeout=0.2)
            if msg is None:
                continue
            kind = msg.get_type()
            if kind == "ATTITUDE" and after_ms <= msg.time_boot_ms < (before_ms or 2**32):
                link.mav.param_set_send(1, 1, param.encode(), value, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            elif kind == "PARAM_VALUE" and msg.param_id == param and abs(msg.param_value - value) < 1e-6:
                acked = True
        out = run.communicate(timeout=120)[0]
    finally:
        link.close()
        if run.poll() is None:
            run.kill()
            run.wait()
    assert acked, f"setup: the fsw never took {param} = {value} in flight"
    assert run.returncode == 0, out[-800:]
    return out
