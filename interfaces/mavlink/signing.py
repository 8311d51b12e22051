"""MAVLink 2 message signing (https://mavlink.io/en/guide/message_signing.html) for the link.

A signed packet ends in a 13-byte block: link id (1 byte), timestamp (6 bytes, little endian,
10 us units since 2015-01-01 00:00 UTC) and the first 6 bytes of
``sha256(secret_key + packet_without_the_6_signature_bytes)``.

- **Key file**: exactly 32 bytes, the secret key itself (:func:`load_key`), owned by this user
  and with no permission for group or others (a key others can read is no secret: refused).
  ``hil keygen FILE`` writes one (mode 0600) from a passphrase, as MAVProxy's ``signing``
  module and QGroundControl derive theirs: ``key = sha256(passphrase)`` (:func:`passphrase_key`).
- **Sending**: pymavlink's own signer (``MAVLink.signing``), its timestamp kept at or after the
  wall clock (:meth:`Verifier.sync_clock`).
- **Receiving**: :meth:`Verifier.check` rather than pymavlink's ``check_signature``, because
  pymavlink records a stream's timestamp *before* it checks the signature, so one forged packet
  with a far-future timestamp would lock the real ground station out as "replayed". Here the
  order is: signed at all, signature right, timestamp not beyond ``now + MAX_FUTURE_S``; then
  for a stream (link id, system id, component id) already seen the timestamp must be newer than
  its last one (else *replayed*); every packet's at most ``NEW_STREAM_WINDOW_S`` old (the
  spec's one-minute rule for a new stream, here for known streams too: a withheld packet
  cannot be released minutes later); a new stream's not older than this verifier's creation, i.e. the start of the
  process that checks (else *stale*). The second rule is ours: the spec's window alone lets a
  packet captured in one run be replayed to a new fsw started within a minute, because a new
  process knows no stream. A ground station whose clock runs behind ours is refused until its
  timestamps pass our start (pymavlink ground stations, MAVProxy among them, move their
  timestamp up to the newest one they receive from us). Only a packet that passes every check
  updates the stream's timestamp.
"""

from __future__ import annotations

import errno
import hashlib
import hmac
import os
import stat
import time
from collections.abc import Callable

KEY_LEN = 32
"""MAVLink 2 secret keys are 32 bytes (the spec's ``secret_key[32]``)."""
KEY_ENV = "HIL_MAVLINK_KEY_FILE"
"""Environment variable naming the key file when ``--mavlink-key`` is not given."""
EPOCH_2015_S = 1_420_070_400
"""2015-01-01 00:00:00 UTC in Unix seconds: the signing timestamp's origin (spec)."""
TICKS_PER_S = 100_000
"""Signing timestamps count 10 us units (spec)."""
NEW_STREAM_WINDOW_S = 60
"""A new stream's first timestamp may be at most one minute behind ours (spec). Ours: every
packet's, also on a stream already seen (the spec only asks it newer than the stream's last),
so a correctly signed packet withheld by whoever intercepted it cannot be released later than
a minute after it was signed (a datagram held back 61 s is refused as ``stale_timestamp``)."""
MAX_FUTURE_S = 60
"""[C] chosen: a timestamp more than 60 s ahead of our clock is refused; the spec sets no
bound, but one accepted far-future packet would make every later packet of its stream look
replayed. Ground stations whose clock differs from ours by more than a minute are refused."""
SIGNATURE_BLOCK_LEN = 13
IFLAG_SIGNED = 0x01
V2_MARKER = 0xFD
V2_HEADER_LEN = 10

UNSIGNED_READS_WITHOUT_KEY = ("--mavlink-unsigned-reads: only with a key (--mavlink-key FILE or "
                              "$HIL_MAVLINK_KEY_FILE); without one every packet is taken anyway")
"""The usage error of ``--mavlink-unsigned-reads`` without a key (``hil run`` and the fsw)."""

OK, UNSIGNED, BAD_SIGNATURE, REPLAYED, STALE, FUTURE = range(6)
REASONS = ("ok", "unsigned", "bad_signature", "replayed", "stale_timestamp", "future_timestamp")
"""Names of the :meth:`Verifier.check` outcomes, as counted in the link's counters."""


class KeyFileError(ValueError):
    """A key file that cannot be used; the message is one line for the user."""


def now_ticks(clock_s: Callable[[], float] = time.time) -> int:
    """The signing timestamp of ``clock_s()`` (Unix seconds): 10 us units since 2015."""
    return int((clock_s() - EPOCH_2015_S) * TICKS_PER_S)


def passphrase_key(passphrase: str) -> bytes:
    """The 32-byte key MAVProxy (``signing key PASSPHRASE``) and QGroundControl derive from a
    passphrase: ``sha256(passphrase as UTF-8)`` (the same bytes as MAVProxy's ASCII for the
    ASCII passphrases ``hil keygen`` takes)."""
    return hashlib.sha256(passphrase.encode("utf-8")).digest()


def _is_symlink(path: str) -> bool:
    try:
        return stat.S_ISLNK(os.lstat(path).st_mode)
    except OSError:
        return False


def load_key(path: str) -> bytes:
    """Read the 32-byte key in ``path``; :class:`KeyFileError` (one line) if it is missing, a
    symbolic link (never followed: it could be re-pointed), not a regular file, not owned by
    this user, open to group or others (any of mode 0o077), or not exactly 32 bytes."""
    try:
        # O_NONBLOCK: opening a FIFO (or a device) must not wait for a writer; it is then
        # refused below as not a regular file
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        if exc.errno == errno.ELOOP and _is_symlink(path):  # O_NOFOLLOW met a link, dangling or not
            raise KeyFileError(f"key file {path}: is a symbolic link (refused: it could be "
                               f"re-pointed); give the key file itself: {os.path.realpath(path)}") from None
        raise KeyFileError(f"key file {path}: {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise KeyFileError(f"key file {path}: not a regular file")
        if st.st_uid != os.getuid():
            raise KeyFileError(f"key file {path}: owned by another user (uid {st.st_uid})")
        if st.st_mode & 0o077:
            raise KeyFileError(f"key file {path}: mode {stat.S_IMODE(st.st_mode):04o} lets group or "
                               f"others at it; run: chmod 600 {path}")
        data = os.read(fd, KEY_LEN + 1)
    finally:
        os.close(fd)
    if len(data) != KEY_LEN:
        raise KeyFileError(f"key file {path}: holds {len(data)}{'+' if len(data) > KEY_LEN else ''} "
                           f"bytes, a MAVLink 2 key is exactly {KEY_LEN} (write one with hil keygen)")
    return data


def write_key(path: str, key: bytes) -> None:
    """Create ``path`` holding ``key`` (32 bytes) with mode 0600; FileExistsError if it exists
    (a key is never overwritten: the vehicle and the ground stations would disagree)."""
    if len(key) != KEY_LEN:
        raise ValueError(f"a MAVLink 2 key is {KEY_LEN} bytes, got {len(key)}")
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
    try:
        os.fchmod(fd, 0o600)  # whatever the umask
        os.write(fd, key)
    finally:
        os.close(fd)


def key_path_from(option: str | None) -> str | None:
    """The key file to use: ``option`` (``--mavlink-key``), else ``$HIL_MAVLINK_KEY_FILE``,
    else None (no signing)."""
    return option or os.environ.get(KEY_ENV) or None


def load_key_option(option: str | None, flag: str) -> bytes | None:
    """The key of ``option`` (the command's ``flag``, e.g. ``--mavlink-key``), else of the file
    named by ``$HIL_MAVLINK_KEY_FILE``, else None; :class:`KeyFileError` starting with what
    named the file (``flag`` or the variable), so a user who did not type the path learns why
    it was read."""
    path = key_path_from(option)
    if not path:
        return None
    try:
        return load_key(path)
    except KeyFileError as exc:
        raise KeyFileError(f"{flag if option else KEY_ENV}: {exc}") from None


class Verifier:
    """Checks the signatures and timestamps of received packets for one key (module docstring).

    ``clock_s`` gives Unix seconds (the wall clock by default; signing timestamps are wall-clock
    time, also in lockstep runs). ``streams`` holds the last accepted timestamp per
    (link id, system id, component id); entries are only made by correctly signed packets.
    ``start_ticks``: the signing timestamp of the verifier's creation less ``start_slack_s``
    seconds; no new stream is accepted with a timestamp before it (module docstring). The fsw
    takes no slack; a ground station reading a vehicle that signed its last packets a moment
    before the station started may take some (``hil monitor``).
    """

    __slots__ = ("key", "clock_s", "streams", "start_ticks")

    def __init__(self, key: bytes, clock_s: Callable[[], float] = time.time,
                 start_slack_s: float = 0.0) -> None:
        if len(key) != KEY_LEN:
            raise ValueError(f"a MAVLink 2 key is {KEY_LEN} bytes, got {len(key)}")
        self.key = bytes(key)
        self.clock_s = clock_s
        self.streams: dict[tuple[int, int, int], int] = {}
        self.start_ticks = now_ticks(clock_s) - int(start_slack_s * TICKS_PER_S)

    def check(self, packet: bytes) -> int:
        """One of OK, UNSIGNED, BAD_SIGNATURE, REPLAYED, STALE, FUTURE for one whole packet
        (as pymavlink's ``get_msgbuf()`` returns it). MAVLink 1 packets are UNSIGNED."""
        n = len(packet)
        if n < V2_HEADER_LEN + 2 + SIGNATURE_BLOCK_LEN or packet[0] != V2_MARKER \
                or not packet[2] & IFLAG_SIGNED:
            return UNSIGNED
        if not self.signature_ok(packet):
            return BAD_SIGNATURE
        stamp = int.from_bytes(packet[-12:-6], "little")
        now = now_ticks(self.clock_s)
        if stamp > now + MAX_FUTURE_S * TICKS_PER_S:
            return FUTURE
        stream = (packet[-13], packet[5], packet[6])
        last = self.streams.get(stream)
        if last is not None and stamp <= last:
            return REPLAYED
        if stamp < now - NEW_STREAM_WINDOW_S * TICKS_PER_S:
            return STALE  # on a known stream too: a packet held back is no use after a minute
        if last is None and stamp < self.start_ticks:
            return STALE
        self.streams[stream] = stamp
        return OK

    def signature_ok(self, packet: bytes) -> bool:
        """True when ``packet`` (a whole MAVLink 2 packet with its signature block) is signed
        with this key; no timestamp rule, no stream recorded."""
        if len(packet) < V2_HEADER_LEN + 2 + SIGNATURE_BLOCK_LEN or packet[0] != V2_MARKER \
                or not packet[2] & IFLAG_SIGNED:
            return False
        digest = hashlib.sha256(self.key + bytes(packet[:-6])).digest()[:6]
        return hmac.compare_digest(digest, bytes(packet[-6:]))

    def sync_clock(self, signing) -> None:
        """Keep a pymavlink ``MAVLinkSigning`` sending timestamps no earlier than the wall
        clock (pymavlink only adds one per packet sent)."""
        now = now_ticks(self.clock_s)
        if signing.timestamp < now:
            signing.timestamp = now
