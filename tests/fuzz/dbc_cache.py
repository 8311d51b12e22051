"""Fresh codecs and apps per fuzz input without re-parsing the DBC files each time.

:class:`interfaces.can.codec.E2ECodec` parses its DBC with cantools (milliseconds), which would
dominate a fuzz input that takes microseconds. The codec never writes to its database, so the
parsed databases are shared: inside :func:`parsed_dbcs` ``cantools.database.load_file`` returns
the database parsed once at import.
"""

from __future__ import annotations

from unittest import mock

import cantools

from interfaces.can.codec import DBC_DIR, E2ECodec

APPS = sorted(p.stem for p in DBC_DIR.glob("*.dbc"))
_PARSED = {str(p): cantools.database.load_file(str(p)) for p in DBC_DIR.glob("*.dbc")}
DBS = {app: _PARSED[str(DBC_DIR / f"{app}.dbc")] for app in APPS}


def parsed_dbcs():
    """Context in which loading a DBC of ``interfaces/can`` returns the shared parsed database."""
    return mock.patch.object(cantools.database, "load_file", _PARSED.__getitem__)


def new_codec(app: str, rx_names: tuple[str, ...] | None = None) -> E2ECodec:
    """A fresh codec (fresh counters and alive states) of ``app``'s DBC."""
    with parsed_dbcs():
        return E2ECodec(DBC_DIR / f"{app}.dbc", rx_names)


def raw_declared_range(sig) -> tuple[int, int]:
    """The raw integers of ``sig`` whose physical values lie within its DBC [min|max] and its bits."""
    lo = -(1 << (sig.length - 1)) if sig.is_signed else 0
    hi = (1 << (sig.length - sig.is_signed)) - 1
    while lo * sig.scale + sig.offset < sig.minimum:
        lo += 1
    while hi * sig.scale + sig.offset > sig.maximum:
        hi -= 1
    return lo, hi


