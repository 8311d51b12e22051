"""Precompiled frame codec: per-frame encode and decode functions generated from the DBC.

:class:`PrecompiledCodec` is a drop-in :class:`~interfaces.can.codec.E2ECodec` (same counters,
checks, errors and ``last_error``) whose per-frame work is plain integer operations instead of
cantools' generic encode/decode and a separate E2E call. At construction, for every frame of
the catalog, it writes the source of two functions from what the DBC says (start bit, length,
signedness of every signal, the raw range it declares) and compiles them:

* ``encode``: the payload as one int (each signal masked and shifted into place, the alive
  counter in bits 8-11), the profile-2 CRC-8 (polynomial 0x2F) of bytes 1..7 and the data id
  looked up in byte-pair tables, OR-ed into byte 0, packed into the frame's own
  :class:`can.Message` (``struct.pack_into``). A value outside its bit field raises
  :class:`OverflowError`, as cantools does (``strict=False``);
* ``decode``: the received bytes as one int, the same CRC recomputed and compared with byte 0,
  the alive counter checked (duplicate, late frame: :data:`~interfaces.can.codec.MAX_DELTA`), then each signal shifted out (sign-extended without a branch), its
  declared range checked (the codec's malformed-frame rule), and only then stored into the
  frame's own dict of signals.

CRC by tables: profile 2's CRC of a fixed-length message is affine over GF(2) in its bytes,
``crc(b1..b7, id) = c0 ^ L1(b1) ^ ... ^ L7(b7) ^ L8(id)``, so three 65,536-entry tables of byte
pairs (``bytes`` objects, 192 KiB shared by all frames) and one 4,096-entry table per frame
(byte 7 with the data id of each alive counter) give the CRC in four lookups. Bit-exactness
against cantools and against ``autosar-e2e`` (encode, decode, CRC and alive-counter results on
corrupted input, every frame of every app, over the whole signal range) is proven by
``tests/interfaces/can/test_precompiled.py``.

What the per-frame path no longer builds: :meth:`encode` returns the frame's own Message
(updated in place: the caller sends or copies it before the next encode of that frame; every
python-can bus serializes or copies on ``send``), :meth:`decode` returns the frame's own
``(name, signals)`` pair whose dict is updated in place (valid until the next decode of that
frame; apps copy the integers they keep). Frames the generator does not handle (not 8 bytes,
big-endian, float or multiplexed signals) keep cantools' path, per frame.
"""

from __future__ import annotations

import struct
from pathlib import Path

import can

from interfaces.can.codec import MAX_DELTA, E2ECodec, _FrameState, late_frame, skipped_after

_U64 = struct.Struct("<Q")
_POLY = 0x2F  # CRC-8H2F, AUTOSAR E2E profile 2


def _crc8h2f(data: bytes) -> int:
    """Reference bitwise CRC-8H2F (init 0xFF, xor-out 0xFF), used only to build the tables."""
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ _POLY) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def _linear_parts() -> tuple[int, list[list[int]]]:
    """``c0`` and ``L[i][x]``: CRC of the 8-byte CRC input (bytes 1..7, data id) is
    ``c0 ^ L[0][b1] ^ ... ^ L[7][id]`` (CRC is affine in its input for a fixed length)."""
    c0 = _crc8h2f(bytes(8))
    parts = []
    for pos in range(8):
        row = [0] * 256
        for bit in range(8):  # the CRC of each single bit; every other byte value is their XOR
            buf = bytearray(8)
            buf[pos] = 1 << bit
            row[1 << bit] = _crc8h2f(bytes(buf)) ^ c0
        for x in range(3, 256):
            if x & (x - 1):
                row[x] = row[x & (x - 1)] ^ row[x & -x]
        parts.append(row)
    return c0, parts


_C0, _L = _linear_parts()
#: CRC contribution of payload bytes (1,2), (3,4), (5,6), indexed by the 16-bit little-endian pair
def _pair_table(lo: list[int], hi: list[int]) -> bytes:
    """``T[l | h << 8] = lo[l] ^ hi[h]``: 256 rows, each the ``lo`` row XOR-ed with one constant
    (as one 2048-bit int: built in milliseconds at import)."""
    row = int.from_bytes(bytes(lo), "big")
    return b"".join((row ^ int.from_bytes(bytes([c]) * 256, "big")).to_bytes(256, "big") for c in hi)


_PAIR = tuple(_pair_table(_L[2 * j], _L[2 * j + 1]) for j in range(3))


def _tail_table(data_ids: bytes) -> bytes:
    """Per frame: ``T[alive << 8 | b7] = c0 ^ L7(b7) ^ L8(data_ids[alive])``."""
    return bytes(_C0 ^ _L[6][b7] ^ _L[7][data_ids[alive]] for alive in range(16) for b7 in range(256))


def _compilable(message) -> bool:
    if message.length != 8 or message.is_multiplexed():
        return False
    names = {s.name for s in message.signals}
    if not {"CRC", "ALIVE"} <= names:
        return False
    for s in message.signals:
        if s.byte_order != "little_endian" or s.is_float or s.multiplexer_ids:
            return False
    crc = message.get_signal_by_name("CRC")
    alive = message.get_signal_by_name("ALIVE")
    return (crc.start, crc.length, alive.start, alive.length) == (0, 8, 8, 4)


_CRC_EXPR = ("p0[(v >> 8) & 0xFFFF] ^ p1[(v >> 24) & 0xFFFF] ^ p2[(v >> 40) & 0xFFFF]"
             " ^ tail[((v >> 4) & 0xF00) | (v >> 56)]")


def _source(state: _FrameState, listened: bool) -> str:
    """Python source of the frame's ``encode(signals, stamp) -> Message`` and
    ``decode(msg) -> (name, signals) | None`` (the checks and counters of
    :meth:`E2ECodec.decode`, in its order: id, length, CRC, alive counter, declared ranges)."""
    message = state.message
    limits = {name: (lo, hi) for name, lo, hi in state.limits}
    data = [s for s in message.signals if s.name not in ("CRC", "ALIVE")]
    enc = ["def encode(s, stamp):",
           "    a = (st.tx_alive + 1) & 15",
           "    st.tx_alive = a"]
    fields = ["a << 8"]
    for i, s in enumerate(data):
        mask = (1 << s.length) - 1
        # in the field: 0 <= x <= mask, or (signed) -half <= x < half, i.e. (x [+ half]) >> length == 0
        enc.append(f"    x{i} = s[{s.name!r}]")
        enc.append(f"    if (x{i} + {1 << (s.length - 1)}) >> {s.length}:" if s.is_signed else
                   f"    if x{i} >> {s.length}:")
        enc.append(f"        raise OverflowError('{message.name}.{s.name}: raw value ' + repr(x{i})"
                   f" + ' outside its {s.length}-bit field')")
        fields.append(f"(x{i} & {mask:#x}) << {s.start}" if s.is_signed else f"x{i} << {s.start}")  # (in range)
    enc.append("    v = " + " | ".join(fields))
    enc += [f"    v |= {_CRC_EXPR}",
            "    pack_into(m.data, 0, v)",
            "    m.timestamp = stamp",
            "    return m"]
    dec = ["def decode(msg):",
           "    if msg.is_extended_id:",
           "        codec.unknown_ids += 1",
           "        codec.last_error = 'unknown'",
           "        return None"]
    if not listened:
        dec += ["    codec.last_error = 'ignored'",
                "    return None"]
        return "\n".join(enc) + "\n\n" + "\n".join(dec) + "\n"
    dec += ["    data = msg.data",
            "    if msg.is_remote_frame or msg.is_error_frame or len(data) != 8:",
            "        return malformed()",
            "    v = from_bytes(data, 'little')",
            f"    if v & 255 != {_CRC_EXPR}:",
            "        rx.crc_errors += 1",
            "        st.rx_bad_since_good += 1",
            "        codec.last_error = 'crc'",
            "        return None",
            "    alive = (v >> 8) & 15",
            "    step = 1",
            "    if st.rx_alive >= 0:",
            "        step = (alive - st.rx_alive) & 15",
            "        if step == 0:",
            "            rx.duplicates += 1",
            "            codec.last_error = 'duplicate'",
            "            return None",
            f"        if step > {MAX_DELTA} and st.rx_skipped >> alive & 1:",
            "            if late_frame(codec, st, alive):",
            "                return None"]
    direct = []  # unsigned signals with no declared range: written straight into ``out``
    for i, s in enumerate(data):
        mask = (1 << s.length) - 1
        if not s.is_signed and s.name not in limits:
            direct.append(f"    out[{s.name!r}] = (v >> {s.start}) & {mask:#x}")
            continue
        dec.append(f"    x{i} = (v >> {s.start}) & {mask:#x}")
        if s.is_signed:
            dec.append(f"    x{i} -= (x{i} & {1 << (s.length - 1):#x}) << 1")
        if s.name in limits:
            lo, hi = limits[s.name]
            dec.append(f"    if not {lo} <= x{i} <= {hi}:")
            dec.append("        return malformed()")
    dec += ["    out['CRC'] = v & 255",
            "    out['ALIVE'] = alive"]
    dec += [f"    out[{s.name!r}] = x{i}" for i, s in enumerate(data) if s.is_signed or s.name in limits]
    dec += direct
    dec += ["    if step > 1:",
            "        lost = step - 1 - st.rx_bad_since_good",
            "        if lost > 0:",
            "            rx.lost += lost",
            "        st.rx_skipped = skipped_after(st.rx_skipped, st.rx_alive, step, 0)",
            "        st.rx_counted = skipped_after(st.rx_counted, st.rx_alive, step, st.rx_bad_since_good)",
            "    elif st.rx_skipped:  # (rx_counted's bits are a subset of rx_skipped's)",
            "        st.rx_skipped &= ~(1 << alive)",
            "        st.rx_counted &= ~(1 << alive)",
            "    st.rx_refused = -1",
            "    st.rx_alive = alive",
            "    st.rx_bad_since_good = 0",
            "    rx.ok += 1",
            "    codec.last_error = None",
            "    return decoded"]
    return "\n".join(enc) + "\n\n" + "\n".join(dec) + "\n"


class _Compiled:
    """The generated functions of one frame and the objects they write (made here, once)."""

    __slots__ = ("encode", "decode", "signals", "source")

    def __init__(self, codec: "PrecompiledCodec", state: _FrameState, listened: bool) -> None:
        message = state.message
        self.signals = {s.name: 0 for s in message.signals}
        msg = can.Message(arbitration_id=message.frame_id, data=bytearray(8), is_extended_id=False)

        def malformed() -> None:
            state.rx.malformed += 1
            state.rx_bad_since_good += 1
            codec.last_error = "malformed"

        namespace = {"st": state, "rx": state.rx, "m": msg, "out": self.signals, "codec": codec,
                     "decoded": (message.name, self.signals), "malformed": malformed,
                     "p0": _PAIR[0], "p1": _PAIR[1], "p2": _PAIR[2], "tail": _tail_table(state.data_ids),
                     "pack_into": _U64.pack_into, "from_bytes": int.from_bytes,
                     "late_frame": late_frame, "skipped_after": skipped_after}
        self.source = _source(state, listened)
        exec(compile(self.source, f"<precompiled {message.name}>", "exec"), namespace)  # noqa: S102
        self.encode = namespace["encode"]
        self.decode = namespace["decode"]


class PrecompiledCodec(E2ECodec):
    """:class:`E2ECodec` with generated per-frame functions (see the module docstring)."""

    def __init__(self, path: Path | str, rx_names: tuple[str, ...] | None = None) -> None:
        super().__init__(path, rx_names)
        self._encoders = {}
        self._decoders = {}
        #: frame name -> the dict :meth:`decode` fills for that frame (the frame's own)
        self.decoded_signals: dict[str, dict[str, int]] = {}
        for name, state in self._by_name.items():
            if _compilable(state.message):
                fid = state.message.frame_id
                c = _Compiled(self, state, fid in self._rx_ids)
                self._encoders[name] = c.encode
                self._decoders[fid] = c.decode
                self.decoded_signals[name] = c.signals

    def compiled_frames(self) -> tuple[str, ...]:
        """Names of the frames that run generated code (the others use cantools)."""
        return tuple(self._encoders)

    def frame_encoder(self, name: str):
        """The generated ``encode`` of frame ``name`` (cantools' path for a frame it does not handle)."""
        enc = self._encoders.get(name)
        return super().frame_encoder(name) if enc is None else enc

    def frame_decoder(self, frame_id: int):
        """The generated ``decode`` of id ``frame_id`` (:meth:`decode` for any other id)."""
        return self._decoders.get(frame_id, self.decode)

    def encode(self, name: str, signals: dict[str, int], timestamp: float = 0.0) -> can.Message:
        """Frame ``name`` with raw ``signals``: the frame's own Message, rewritten in place."""
        enc = self._encoders.get(name)
        if enc is None:
            return super().encode(name, signals, timestamp)
        return enc(signals, timestamp)

    def decode(self, msg: can.Message) -> tuple[str, dict[str, int]] | None:
        """As :meth:`E2ECodec.decode`; the returned pair and its dict are the frame's own,
        rewritten by the next good frame of that id."""
        dec = self._decoders.get(msg.arbitration_id)
        if dec is None:
            return super().decode(msg)
        return dec(msg)
