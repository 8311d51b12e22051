"""A signed bench run under attack: ``hil run --mavlink-key`` with pymavlink as the attacker.

During a two-process lockstep run an attacker floods the fsw's MAVLink port with PARAM_SET
CTRL_PD=27 (a threshold that changes the flown output if accepted: tests/tools/
test_params_in_flight.py) unsigned, with a bit-flipped signature, with the wrong key, with a
timestamp 61 s in the past (MAVLink signing spec: a new stream at most one minute old) and
3600 s in the future, and replays a captured, correctly signed packet. Every kind must be
counted in summary.json, and the run must be the run without the attack: the same fsw and plant
digests as the in-process run of the same scenario (tests/tools/test_digest.py: the digests
cover every frame and every tick, so the mode column and control output are identical).
"""

from __future__ import annotations

import socket
import threading

from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink import signing as sig
from tests.interfaces.test_mavlink_signing import OTHER_KEY, packer, _bit_flipped
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, free_udp_port
from tests.tools.test_digest import _in_process
from tests.tools.test_run_bench import hil_subprocess, summary

SCENARIO, DURATION = "rv_roll_const_q", "2"


def _attack_packets(key: bytes, wall) -> list[bytes]:
    def pset(mav) -> bytes:
        return bytes(mav.param_set_encode(1, 1, b"CTRL_PD", 27.0, mavlink2.MAV_PARAM_TYPE_REAL32).pack(mav))
    return [pset(packer(None, wall)),
            _bit_flipped(pset(packer(key, wall, link_id=2))),
            pset(packer(OTHER_KEY, wall, link_id=3)),
            pset(packer(key, wall, link_id=4, offset_s=-61.0)),
            pset(packer(key, wall, link_id=5, offset_s=3600.0))]


def test_attacks_during_a_signed_run_are_refused_counted_and_change_nothing(tmp_path):
    key_file = tmp_path / "key"
    proc = hil_subprocess(["keygen", str(key_file)])
    assert proc.returncode == 0, proc.stderr
    key = key_file.read_bytes()
    port = free_udp_port()
    stop = threading.Event()
    wall = __import__("time").time

    def attacker() -> None:
        # a correctly signed read, captured: accepted once, then every re-send is a replay
        # (stamped 30 s ahead: a new stream older than the fsw's start would be stale, and the
        # fsw starts after this thread)
        replayer = packer(key, wall, link_id=6, offset_s=30.0)
        captured = bytes(replayer.param_request_read_encode(1, 1, b"CTRL_PD", -1).pack(replayer))
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            while not stop.wait(0.02):
                for packet in [captured, *_attack_packets(key, wall)]:
                    try:
                        s.sendto(packet, (LOOPBACK, port))
                    except OSError:
                        pass  # the fsw is not listening yet (ICMP port unreachable)

    thread = threading.Thread(target=attacker, daemon=True)
    thread.start()
    out = tmp_path / "run"
    try:
        proc = hil_subprocess(["run", SCENARIO, "--duration", DURATION, "--out", str(out), "--no-plots",
                               "--mavlink", f"udpin:{LOOPBACK}:{port}", "--mavlink-key", str(key_file)],
                              timeout=180)
    finally:
        stop.set()
        thread.join(2)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = summary(out)
    reference = _in_process(SCENARIO, {"run.duration_s": DURATION})
    assert (s["digest_fsw"], s["digest_plant"]) == reference[:2]
    refused = s["telemetry"]["refused"]
    assert s["telemetry"]["signed"] is True
    for reason in ("unsigned", "bad_signature", "stale_timestamp", "future_timestamp", "replayed"):
        assert refused[reason] >= 1, refused
    assert refused["bad_signature"] >= 2  # bit flip and wrong key
    assert s["telemetry"]["rx_refused"] == sum(refused.values())
    # every drop is also counted by sender: the attacker's one socket
    assert list(s["telemetry"]["refused_by_source"].values()) == [s["telemetry"]["rx_refused"]]
    assert "telemetry rx refused" in proc.stdout

