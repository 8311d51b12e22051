"""E2E-protected frame codec of the rv_roll DBC (DESIGN.md "The wire": AUTOSAR E2E profile 2).

Byte 0 is the CRC-8 (poly 0x2F) over bytes 1..7 and the frame's data id; bits 8-11 the alive
counter. On receipt a bad CRC, wrong length or unknown id is counted and dropped; a counter
jump counts lost frames, a repeat a duplicate. decode never raises for anything on the wire.
"""

from __future__ import annotations

import can
import pytest
from cantools.autosar.end_to_end import compute_profile2_crc
from hypothesis import given, strategies as st

from interfaces.can.codec import E2ECodec, dbc_path

DBC = dbc_path("rv_roll")
_DB = E2ECodec(DBC).db
NAMES = [m.name for m in _DB.messages]
DATA_IDS = {"VALVE_CMD": 17, "FSW_ACK": 34, "TICK": 51, "RATE_SENSOR": 68, "THRUST_AIR": 85}


def raw_range(sig):
    """Raw values the signal may carry: its bit field, narrowed to the range its DBC declares (the
    codec drops a frame carrying a value outside it, tests/fuzz/test_fuzz_can_codec.py)."""
    if sig.is_signed:
        lo, hi = -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    else:
        lo, hi = 0, (1 << sig.length) - 1
    if sig.minimum is None or sig.maximum is None:
        return lo, hi
    return max(lo, round((sig.minimum - sig.offset) / sig.scale)), min(hi, round((sig.maximum - sig.offset) / sig.scale))


def payload_strategy(name):
    msg = _DB.get_message_by_name(name)
    fields = {s.name: st.integers(*raw_range(s)) for s in msg.signals if s.name not in ("CRC", "ALIVE")}
    return st.fixed_dictionaries(fields)


def some_signals(name):
    msg = _DB.get_message_by_name(name)
    return {s.name: raw_range(s)[1] // 3 for s in msg.signals if s.name not in ("CRC", "ALIVE")}


def test_catalog_is_classic_can_with_data_ids():
    # DESIGN contract: classic CAN, 11-bit ids, 8 data bytes; an E2E data id per frame
    assert set(NAMES) == set(DATA_IDS)
    for m in _DB.messages:
        assert m.length == 8 and not m.is_extended_frame and m.frame_id < 0x800
        assert int(m.dbc.attributes["E2EDataID"].value) == DATA_IDS[m.name]


@pytest.mark.parametrize("name", NAMES)
@given(data=st.data())
def test_round_trip_every_frame(name, data):
    signals = data.draw(payload_strategy(name))
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    for alive in range(1, 20):  # past the 4-bit wrap
        msg = tx.encode(name, dict(signals))
        assert msg.arbitration_id == _DB.get_message_by_name(name).frame_id
        assert not msg.is_extended_id and len(msg.data) == 8
        assert msg.data[1] & 0xF == alive & 0xF
        got = rx.decode(msg)
        assert got is not None, rx.last_error
        got_name, got_sig = got
        assert got_name == name
        assert {k: v for k, v in got_sig.items() if k not in ("CRC", "ALIVE")} == signals
        assert got_sig["ALIVE"] == alive & 0xF
    c = rx.counters(name)
    assert (c.ok, c.crc_errors, c.lost, c.duplicates, c.malformed) == (19, 0, 0, 0, 0)


@pytest.mark.parametrize("name", NAMES)
def test_crc_equals_cantools_profile2(name):
    tx = E2ECodec(DBC)
    for _ in range(5):
        msg = tx.encode(name, some_signals(name))
        assert msg.data[0] == compute_profile2_crc(bytes(msg.data), DATA_IDS[name])


@pytest.mark.parametrize("name", NAMES)
@given(bit=st.integers(0, 63))
def test_any_flipped_bit_is_a_crc_error(name, bit):
    # CRC-8 detects every single-bit error (CRC byte, alive counter and signals alike)
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    assert rx.decode(tx.encode(name, some_signals(name))) is not None
    msg = tx.encode(name, some_signals(name))
    msg.data[bit // 8] ^= 1 << (bit % 8)
    assert rx.decode(msg) is None
    assert rx.last_error == "crc"
    c = rx.counters(name)
    assert c.crc_errors == 1 and c.ok == 1 and c.integrity_errors == 1
    # the dropped frame is counted once, as an integrity error: the alive gap it leaves at the
    # next good frame is not counted again as a lost frame
    assert rx.decode(tx.encode(name, some_signals(name))) is not None
    assert rx.counters(name).lost == 0
    # a frame that really never arrives after that is still a lost frame
    tx.encode(name, some_signals(name))
    assert rx.decode(tx.encode(name, some_signals(name))) is not None
    assert rx.counters(name).lost == 1 and rx.counters(name).crc_errors == 1


def test_alive_jump_counts_lost_frames():
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    frames = [tx.encode("RATE_SENSOR", some_signals("RATE_SENSOR")) for _ in range(10)]
    for i in (0, 3, 4, 9):  # 2 + 0 + 4 missing
        assert rx.decode(frames[i]) is not None
    c = rx.counters("RATE_SENSOR")
    assert c.lost == 6 and c.ok == 4 and c.duplicates == 0


def test_repeat_counts_duplicate_and_drops_it():
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    m = tx.encode("TICK", some_signals("TICK"))
    assert rx.decode(m) is not None
    assert rx.decode(m) is None and rx.last_error == "duplicate"
    c = rx.counters("TICK")
    assert c.duplicates == 1 and c.ok == 1 and c.lost == 0


def test_wrong_length_is_malformed():
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    m = tx.encode("VALVE_CMD", some_signals("VALVE_CMD"))
    short = can.Message(arbitration_id=m.arbitration_id, data=m.data[:7], is_extended_id=False)
    assert rx.decode(short) is None and rx.last_error == "malformed"
    assert rx.counters("VALVE_CMD").malformed == 1
    assert rx.counters().integrity_errors == 1


def test_remote_frame_is_malformed():
    rx = E2ECodec(DBC)
    m = can.Message(arbitration_id=128, is_remote_frame=True, dlc=8, is_extended_id=False)
    assert rx.decode(m) is None and rx.last_error == "malformed"


def test_unknown_and_extended_ids_counted():
    tx, rx = E2ECodec(DBC), E2ECodec(DBC)
    assert rx.decode(can.Message(arbitration_id=0x7FF, data=bytes(8), is_extended_id=False)) is None
    assert rx.last_error == "unknown"
    good = tx.encode("TICK", some_signals("TICK"))
    ext = can.Message(arbitration_id=good.arbitration_id, data=good.data, is_extended_id=True)
    assert rx.decode(ext) is None and rx.last_error == "unknown"
    assert rx.unknown_ids == 2
    assert rx.counters().malformed == 2  # unknown ids count as malformed in the total


def test_frames_not_listened_to_are_ignored_uncounted():
    # fsw side listens to plant frames only; its own VALVE_CMD echoed back is not an error
    tx = E2ECodec(DBC)
    rx = E2ECodec(DBC, rx_names=("TICK", "RATE_SENSOR", "THRUST_AIR"))
    assert rx.decode(tx.encode("VALVE_CMD", some_signals("VALVE_CMD"))) is None
    assert rx.last_error == "ignored"
    tot = rx.counters()
    assert (tot.ok, tot.malformed, tot.crc_errors) == (0, 0, 0)


def test_unknown_rx_name_refused():
    with pytest.raises(ValueError, match="no such frames"):
        E2ECodec(DBC, rx_names=("NOPE",))


@given(arb=st.integers(0, 0x1FFFFFFF), ext=st.booleans(), data=st.binary(min_size=0, max_size=64),
       rtr=st.booleans(), err=st.booleans())
def test_arbitrary_frames_never_raise(arb, ext, data, rtr, err):
    rx = E2ECodec(DBC)
    msg = can.Message(arbitration_id=arb, is_extended_id=ext, data=b"" if rtr else data,
                      is_remote_frame=rtr, is_error_frame=err, dlc=min(len(data), 8) if rtr else None,
                      check=False)
    out = rx.decode(msg)
    assert out is None or out[0] in NAMES
    if out is None:
        assert rx.last_error in ("unknown", "ignored", "malformed", "crc", "duplicate")


@pytest.mark.parametrize("name", NAMES)
@given(data=st.binary(min_size=8, max_size=8))
def test_arbitrary_payloads_on_known_ids_never_raise(name, data):
    # random payloads on catalog ids: almost all fail the CRC; none may raise
    rx = E2ECodec(DBC)
    fid = _DB.get_message_by_name(name).frame_id
    out = rx.decode(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
    c = rx.counters(name)
    assert (out is not None) == (c.ok == 1)
    assert c.ok + c.crc_errors + c.malformed == 1
