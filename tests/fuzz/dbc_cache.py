"""Fresh codecs and apps per fuzz input without re-parsing the DBC files each time.

:class:`interfaces.can.codec.E2ECodec` parses its DBC with cantools (milliseconds), which would
dominate a fuzz input that takes microseconds. The codec never writes to its database, so the
parsed databases are shared: inside :func:`parsed_dbcs` ``cantools.database.load_file`` returns
the database parsed once at import. Likewise the precompiled codec
(:mod:`interfaces.can.precompiled`) compiles the same generated source and builds the same CRC
tail table for a frame every time it is made (about 2 ms each, ten frames an app): inside
:func:`parsed_dbcs` both are made once per source and per frame. A code object and a bytes
table are immutable, and each codec still ``exec``-s the code into its own namespace, so every
codec gets its own functions bound to its own state, as without the cache.
"""

from __future__ import annotations

import builtins
import contextlib
import functools
from unittest import mock

import cantools

from interfaces.can import precompiled
from interfaces.can.codec import DBC_DIR, E2ECodec

APPS = sorted(p.stem for p in DBC_DIR.glob("*.dbc"))
_PARSED = {str(p): cantools.database.load_file(str(p)) for p in DBC_DIR.glob("*.dbc")}
DBS = {app: _PARSED[str(DBC_DIR / f"{app}.dbc")] for app in APPS}


_compile = functools.lru_cache(maxsize=None)(builtins.compile)
_tail_table = functools.lru_cache(maxsize=None)(precompiled._tail_table)


@contextlib.contextmanager
def parsed_dbcs():
    """Context in which loading a DBC of ``interfaces/can`` returns the shared parsed database,
    and the precompiled codec's code and CRC tail tables are made once (module docstring)."""
    with mock.patch.object(cantools.database, "load_file", _PARSED.__getitem__), \
            mock.patch.object(precompiled, "compile", _compile, create=True), \
            mock.patch.object(precompiled, "_tail_table", _tail_table):
        yield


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


