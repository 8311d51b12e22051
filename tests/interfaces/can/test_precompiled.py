"""The precompiled codec is bit-exact with cantools + autosar-e2e (interfaces/can/precompiled.py).

Oracle: :class:`interfaces.can.codec.E2ECodec`, which encodes and decodes with cantools and
protects and checks with the ``autosar-e2e`` C implementation of profile 2 (itself checked
against cantools' ``compute_profile2_crc`` in tests/interfaces/test_can_codec.py). For every
frame of every app's DBC: the same payload bytes for every signal value of the bit field (the
DBC's declared range and beyond it, to the field's ends), the same OverflowError outside the
field, and on the receive side the same result, the same signals, the same ``last_error`` and
the same counters for every sequence of good, corrupted, repeated, truncated and out-of-range
frames.
"""

from __future__ import annotations

import can
import pytest
from hypothesis import given, settings, strategies as st

from interfaces.can.codec import E2ECodec, dbc_path
from interfaces.can.precompiled import PrecompiledCodec

APPS = ("rv_roll", "rollout", "spin", "mrv")
REF = {app: E2ECodec(dbc_path(app)) for app in APPS}
#: codecs loaded once (cantools' load is the slow part); :func:`fresh` resets their frame state
PAIRS = {app: (E2ECodec(dbc_path(app)), PrecompiledCodec(dbc_path(app))) for app in APPS}
HALF = {app: tuple(m.name for m in REF[app].db.messages[::2]) for app in APPS}
PAIRS_HALF = {app: (E2ECodec(dbc_path(app), rx_names=HALF[app]), PrecompiledCodec(dbc_path(app), rx_names=HALF[app]))
              for app in APPS}


def fresh(*codecs):
    """The codecs as just made: alive counters, receive state and counters zero (in place: the
    generated functions hold the counter objects)."""
    for codec in codecs:
        codec.unknown_ids = 0
        codec.last_error = None
        for state in codec._by_name.values():
            state.tx_alive, state.rx_alive, state.rx_bad_since_good = 0, -1, 0
            state.rx_skipped, state.rx_counted, state.rx_refused = 0, 0, -1
            for f in ("ok", "crc_errors", "lost", "duplicates", "malformed", "out_of_order"):
                setattr(state.rx, f, 0)
    return codecs
FRAMES = [(app, m.name) for app in APPS for m in REF[app].db.messages]


def field(sig):
    """The raw range of a signal's bit field (the whole range a sender can put there)."""
    if sig.is_signed:
        return -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    return 0, (1 << sig.length) - 1


def data_signals(app, name):
    return [s for s in REF[app].db.get_message_by_name(name).signals if s.name not in ("CRC", "ALIVE")]


def signals_strategy(app, name):
    """Every value of each field, with its ends and 0 drawn often."""
    out = {}
    for s in data_signals(app, name):
        lo, hi = field(s)
        out[s.name] = st.one_of(st.sampled_from(sorted({lo, hi, 0, min(hi, 1), max(lo, -1)})), st.integers(lo, hi))
    return st.fixed_dictionaries(out)


def test_every_frame_of_every_app_is_compiled():
    # all four DBCs are classic 8-byte little-endian integer frames: none may fall back to cantools
    for app in APPS:
        assert set(PrecompiledCodec(dbc_path(app)).compiled_frames()) == {m.name for m in REF[app].db.messages}


@pytest.mark.parametrize("app,name", FRAMES)
@settings(max_examples=12)
@given(data=st.data())
def test_encode_is_bit_exact(app, name, data):
    ref, pre = fresh(*PAIRS[app])
    for k in range(data.draw(st.integers(1, 18))):  # the alive counter wraps at 16
        signals = data.draw(signals_strategy(app, name))
        a = ref.encode(name, dict(signals), 0.001 * k)
        b = pre.encode(name, signals, 0.001 * k)
        assert bytes(b.data) == bytes(a.data), (k, signals)
        assert (b.arbitration_id, b.is_extended_id, b.dlc, b.timestamp) == (a.arbitration_id, False, 8, a.timestamp)


@pytest.mark.parametrize("app,name", FRAMES)
def test_encode_refuses_values_outside_the_field_as_cantools_does(app, name):
    ref, pre = fresh(*PAIRS[app])
    for s in data_signals(app, name):
        lo, hi = field(s)
        for bad in (lo - 1, hi + 1):
            signals = {x.name: 0 for x in data_signals(app, name)}
            signals[s.name] = bad
            with pytest.raises(OverflowError):
                ref.encode(name, dict(signals))
            with pytest.raises(OverflowError):
                pre.encode(name, signals)


def wire_frame(app, name, data):
    """A frame as it may arrive: good, or with bytes flipped, its alive counter repeated or
    jumped (CRC recomputed, so only the counter check can catch it), truncated, extended, remote."""
    enc = REF_TX[app]
    msg = enc.encode(name, data.draw(signals_strategy(app, name)))
    payload = bytearray(msg.data)
    kind = data.draw(st.sampled_from(["good", "good", "good", "flip", "alive", "short", "ext", "rtr", "random"]))
    if kind == "flip":
        payload[data.draw(st.integers(0, 7))] ^= data.draw(st.integers(1, 255))
    elif kind == "alive":  # a valid CRC over another counter value: a repeat or a gap
        enc._by_name[name].tx_alive = (enc._by_name[name].tx_alive + data.draw(st.integers(-2, 5))) & 15
        payload = bytearray(enc.encode(name, data.draw(signals_strategy(app, name))).data)
    elif kind == "short":
        payload = payload[:data.draw(st.integers(0, 7))]
    elif kind == "random":
        payload = bytearray(data.draw(st.binary(min_size=8, max_size=8)))
    return can.Message(arbitration_id=msg.arbitration_id, data=payload, is_extended_id=kind == "ext",
                       is_remote_frame=kind == "rtr", dlc=len(payload))


REF_TX = {app: E2ECodec(dbc_path(app)) for app in APPS}


@pytest.mark.parametrize("app", APPS)
@settings(max_examples=25)
@given(data=st.data())
def test_decode_is_bit_exact_with_crc_and_alive_checks(app, data):
    names = [m.name for m in REF[app].db.messages]
    ref, pre = fresh(*data.draw(st.sampled_from([PAIRS[app], PAIRS_HALF[app]])))  # listening to all / half
    for _ in range(data.draw(st.integers(1, 30))):
        msg = wire_frame(app, data.draw(st.sampled_from(names)), data)
        a, b = ref.decode(msg), pre.decode(msg)
        assert (b is None) == (a is None) and pre.last_error == ref.last_error, (msg, a, b, ref.last_error)
        if a is not None:
            assert b[0] == a[0] and b[1] == a[1]
    for name in names:
        assert pre.counters(name) == ref.counters(name), name
    assert pre.unknown_ids == ref.unknown_ids


@pytest.mark.parametrize("app", APPS)
def test_unknown_ids_fall_through_to_the_reference_rules(app):
    ref, pre = fresh(*PAIRS[app])
    msg = can.Message(arbitration_id=0x7FF, data=bytes(8), is_extended_id=False)
    assert ref.decode(msg) is None and pre.decode(msg) is None
    assert pre.last_error == ref.last_error == "unknown" and pre.unknown_ids == 1


def test_decoded_signals_are_the_frames_own_objects():
    # what makes the per-frame path allocation-free: the pair and dict are reused, updated in place
    tx, rx = PrecompiledCodec(dbc_path("rv_roll")), PrecompiledCodec(dbc_path("rv_roll"))
    first = rx.decode(tx.encode("RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": -5, "SAMPLE_TICK": 7}))
    second = rx.decode(tx.encode("RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": 9, "SAMPLE_TICK": 8}))
    assert second is first and second[1]["ROLL_RATE"] == 9
    assert tx.encode("TICK", {"FLAGS": 0, "TICK": 1, "BASE_US": 1000}) is tx.encode(
        "TICK", {"FLAGS": 0, "TICK": 2, "BASE_US": 1000})
