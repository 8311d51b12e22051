"""``hil keygen FILE``: write a MAVLink 2 signing key (32 bytes, mode 0600) for ``hil run
--mavlink-key FILE`` and ``hil monitor --key FILE``.

The key is ``sha256(passphrase)``, the derivation MAVProxy's ``signing key PASSPHRASE`` and
QGroundControl's signing key field use, so the same passphrase entered there gives the same key
(not MAVProxy's ``signing setup``: it sends the key over the link in SETUP_SIGNING, in clear).
By default a random passphrase (24 random bytes, URL-safe base64: 192 bits) is drawn and printed
once on stdout: it is not stored anywhere, so copy it now into the ground station, or keep it
as you keep the key. ``--passphrase-stdin`` reads the passphrase from the first line of stdin
instead (never from the command line, where other users could read it in the process list);
it must be ASCII, as MAVProxy encodes it.
An existing FILE is never overwritten.
"""

from __future__ import annotations

import argparse
import secrets
import sys

from interfaces.mavlink.signing import passphrase_key, write_key
from tools.errors import UsageError

MIN_PASSPHRASE_LEN = 12
"""[C] chosen: a shorter passphrase read from stdin is refused (the key is only as strong as
the passphrase it is derived from)."""


def register(sub) -> None:
    p = sub.add_parser("keygen", help="write a MAVLink 2 signing key file (mode 0600)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", help="the key file to create (must not exist)")
    p.add_argument("--passphrase-stdin", action="store_true",
                   help=f"derive the key from an ASCII passphrase (at least {MIN_PASSPHRASE_LEN} "
                        "characters) read from the first line of stdin instead of a random one")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.passphrase_stdin:
        passphrase = sys.stdin.readline().rstrip("\r\n")
        if len(passphrase) < MIN_PASSPHRASE_LEN:
            raise UsageError(f"--passphrase-stdin: the passphrase has {len(passphrase)} characters, "
                             f"at least {MIN_PASSPHRASE_LEN} are needed")
        if not passphrase.isascii():
            raise UsageError("--passphrase-stdin: the passphrase must be ASCII (MAVProxy encodes "
                             "it as ASCII, so it could not be given the same key)")
    else:
        passphrase = secrets.token_urlsafe(24)
    try:
        write_key(args.file, passphrase_key(passphrase))
    except FileExistsError:
        raise UsageError(f"{args.file}: exists; a key is never overwritten (remove it first)") from None
    except OSError as exc:
        raise UsageError(f"{args.file}: cannot create it: {exc.strerror or exc}") from None
    print(f"wrote {args.file} (mode 0600)", file=sys.stderr)
    if not args.passphrase_stdin:
        print("passphrase for MAVProxy 'signing key' / QGroundControl (shown once, not stored):",
              file=sys.stderr)
        print(passphrase)
    return 0
