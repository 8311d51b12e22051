"""COMMAND_INT and SETUP_SIGNING on the flight software's link (issue 14).

COMMAND_INT is COMMAND_LONG with param5/param6 as int32 ``x``/``y`` (MAVLink common.xml,
COMMAND_INT: "PARAM5 / local: x position..., global: latitude"): a signed COMMAND_INT must be
served exactly as the same command sent as COMMAND_LONG (same answers, same handler call), an
unsigned one refused before any handler. SETUP_SIGNING (key provisioning over the link) is not
acted on: the key comes only from the key file; correctly signed it is answered with a WARNING
STATUSTEXT saying so and the key stays the same, unsigned it is dropped like any other packet.
"""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.telemetry import SETUP_SIGNING_REFUSAL
from tests.interfaces.test_mavlink_signing import (KEY, OTHER_KEY, FakeWall, _exchange, _warnings,
                                                   packer, param_set)
from tests.interfaces.test_mavlink_param_server import FakeTable
from tests.interfaces.test_mavlink_telemetry import drain, pair_link

ARM = mavlink2.MAV_CMD_COMPONENT_ARM_DISARM


@pytest.fixture
def vehicle():
    """(link, peer, parser, calls, wall): a keyed link whose command callback records its calls,
    accepts ARM and refuses anything else it is given."""
    wall = FakeWall()
    calls = []

    def on_command(cmd, args):
        calls.append((cmd, args))
        return mavlink2.MAV_RESULT_ACCEPTED if cmd == ARM else (mavlink2.MAV_RESULT_DENIED, "not now")

    link, peer, parser = pair_link(modes=("INIT", "RUN"), params=FakeTable(), signing_key=KEY,
                                   signing_clock_s=wall, on_command=on_command)
    link.heartbeat("RUN", True, False)
    drain(peer, parser)
    yield link, peer, parser, calls, wall
    link.close()
    peer.close()


def _long(mav, cmd, p1=0.0, p5=0.0, p6=0.0, p7=0.0) -> bytes:
    return bytes(mav.command_long_encode(1, 1, cmd, 0, p1, 2.0, 3.0, 4.0, p5, p6, p7).pack(mav))


def _int(mav, cmd, p1=0.0, x=0, y=0, z=0.0) -> bytes:
    return bytes(mav.command_int_encode(1, 1, mavlink2.MAV_FRAME_GLOBAL, cmd, 0, 0, p1, 2.0, 3.0, 4.0,
                                        x, y, z).pack(mav))


def _answers(msgs) -> list:
    """What the vehicle answered, without the parts that differ between two sends."""
    out = []
    for m in msgs:
        kind = m.get_type()
        if kind == "COMMAND_ACK":
            out.append((kind, m.command, m.result, m.target_system, m.target_component))
        elif kind == "STATUSTEXT":
            out.append((kind, m.severity, m.text))
        elif kind == "HEARTBEAT":
            out.append((kind, m.custom_mode, m.base_mode))
        else:
            out.append((kind,))
    return out


@pytest.mark.parametrize("cmd, p1", [
    (mavlink2.MAV_CMD_REQUEST_MESSAGE, mavlink2.MAVLINK_MSG_ID_HEARTBEAT),
    (mavlink2.MAV_CMD_REQUEST_MESSAGE, mavlink2.MAVLINK_MSG_ID_AUTOPILOT_VERSION),
    (mavlink2.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1),
    (ARM, 1),          # the callback accepts it
    (31000, 1),        # the callback refuses it: DENIED and its reason as a WARNING
])
def test_signed_command_int_is_served_as_command_long(vehicle, cmd, p1):
    link, peer, parser, calls, wall = vehicle
    gcs = packer(KEY, wall)
    by_long = _answers(_exchange(link, peer, parser, _long(gcs, cmd, p1, 50.0, -7.0, 9.5)))
    by_int = _answers(_exchange(link, peer, parser, _int(gcs, cmd, p1, 50, -7, 9.5)))
    assert by_long and by_long[0][:3] == ("COMMAND_ACK", cmd, by_long[0][2])
    assert by_int == by_long
    if cmd in (ARM, 31000):
        # the handler sees the same param1..param7: COMMAND_INT's int32 x, y as param5, param6
        assert calls == [(cmd, (p1, 2.0, 3.0, 4.0, 50.0, -7.0, 9.5))] * 2
    else:
        assert calls == []
    assert link.rx_refused == 0


def test_unsigned_command_int_never_reaches_the_handler(vehicle):
    link, peer, parser, calls, wall = vehicle
    got = _exchange(link, peer, parser, _int(packer(None, wall), ARM, 1))
    assert calls == [] and link.refused_by_reason["unsigned"] == 1
    assert not [m for m in got if m.get_type() == "COMMAND_ACK"]
    assert _warnings(got) == ["dropped 1: unsigned COMMAND_INT 255/190"]


def _setup_signing(mav, new_key: bytes) -> bytes:
    return bytes(mav.setup_signing_encode(1, 1, list(new_key), 0).pack(mav))


def test_signed_setup_signing_is_answered_and_changes_no_key(vehicle):
    link, peer, parser, _, wall = vehicle
    gcs = packer(KEY, wall)
    assert _warnings(_exchange(link, peer, parser, _setup_signing(gcs, OTHER_KEY))) == [
        SETUP_SIGNING_REFUSAL]
    assert link.rx_refused == 0
    # the key is still KEY: a write signed with the "new" key is refused, one with KEY accepted
    wall.t += 2.0
    _exchange(link, peer, parser, param_set(packer(OTHER_KEY, wall, link_id=9), 9.0))
    assert link.refused_by_reason["bad_signature"] == 1
    _exchange(link, peer, parser, param_set(gcs, 2.5))
    assert link.params.table.values["RR_KP"] == 2.5


def test_unsigned_setup_signing_is_dropped_as_any_packet(vehicle):
    link, peer, parser, _, wall = vehicle
    got = _exchange(link, peer, parser, _setup_signing(packer(None, wall), OTHER_KEY))
    assert _warnings(got) == ["dropped 1: unsigned SETUP_SIGNING 255/190"]
    assert link.refused_by_reason["unsigned"] == 1
