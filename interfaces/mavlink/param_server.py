"""MAVLink parameter protocol, served over a duck-typed parameter table.

The server answers PARAM_REQUEST_LIST, PARAM_REQUEST_READ and PARAM_SET
(https://mavlink.io/en/services/parameter.html) for one component. It knows nothing of the
flight software: the app passes any object that satisfies :class:`ParamTable`.

Behaviour:

- **Index order** is the order of ``table.names()`` read once at construction; a table's
  parameter set is fixed for the life of the link (as ArduPilot never reuses an index).
- **Value encoding** is *C-cast*: ``param_value`` carries ``float(value)`` for every type, so
  integers are exact up to 2**24 (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST, which the link
  advertises in AUTOPILOT_VERSION).
- **PARAM_REQUEST_LIST** queues every index; :meth:`ParamServer.service` (called at the end
  of each of the link's ``poll``) sends at most ``burst`` PARAM_VALUE per call, so a list
  request never stalls a rate group.
- **PARAM_SET** converts the value to the parameter's type (integer types refuse non-integral
  values), hands it to ``table.set`` and answers with PARAM_VALUE. On refusal it first sends a
  STATUSTEXT (severity WARNING) ``refused NAME=VALUE: reason`` and then the unchanged
  PARAM_VALUE, in that order, so a ground station holding the PARAM_VALUE has already seen why.
  A PARAM_SET for an unknown id gets only the STATUSTEXT.
- Malformed requests never raise; a table whose ``set`` raises is treated as a refusal.
"""

from __future__ import annotations

import math
from collections import deque
from typing import Any, Protocol, runtime_checkable

from pymavlink.dialects.v20 import common as mavlink2

PARAM_ID_MAX_LEN = 16
"""MAVLink param ids are char[16]: at most 16 ASCII characters."""

INTEGER_PARAM_TYPES = frozenset({
    mavlink2.MAV_PARAM_TYPE_UINT8, mavlink2.MAV_PARAM_TYPE_INT8,
    mavlink2.MAV_PARAM_TYPE_UINT16, mavlink2.MAV_PARAM_TYPE_INT16,
    mavlink2.MAV_PARAM_TYPE_UINT32, mavlink2.MAV_PARAM_TYPE_INT32,
    mavlink2.MAV_PARAM_TYPE_UINT64, mavlink2.MAV_PARAM_TYPE_INT64,
})
FLOAT_PARAM_TYPES = frozenset({mavlink2.MAV_PARAM_TYPE_REAL32, mavlink2.MAV_PARAM_TYPE_REAL64})


@runtime_checkable
class ParamTable(Protocol):
    """What the parameter server needs from the app's parameter table.

    - ``names()``: every parameter id, in a stable order (ids <= 16 ASCII characters).
    - ``get(name)``: the current value, in the parameter's own unit.
    - ``param_type(name)``: a MAV_PARAM_TYPE_* (REAL32 for floats, INT32 etc. for integers).
    - ``set(name, value)``: apply a new value (range-checked by the table); return None when
      accepted, else a short human-readable reason for the refusal.
    """

    def names(self) -> list[str]: ...

    def get(self, name: str) -> float: ...

    def param_type(self, name: str) -> int: ...

    def set(self, name: str, value: float) -> str | None: ...


class ParamLink(Protocol):
    """What the server needs from the link: a pymavlink ``MAVLink`` and a STATUSTEXT sender."""

    mav: Any

    def statustext(self, severity: int, text: str) -> None: ...


def mavlink_name(name: str, max_len: int, what: str) -> bytes:
    """Return ``name`` as the bytes of a MAVLink char[max_len] name field.

    ValueError (naming ``what``, e.g. "parameter id") for an empty, non-ASCII or too long
    name: names are refused, never truncated, since two truncated names could collide.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"{what} must be a non-empty string, got {name!r}")
    try:
        raw = name.encode("ascii")
    except UnicodeEncodeError:
        raise ValueError(f"{what} {name!r} is not ASCII") from None
    if len(raw) > max_len or b"\x00" in raw:
        raise ValueError(f"{what} {name!r} is longer than {max_len} characters")
    return raw


def check_param_id(name: str) -> bytes:
    """Return ``name`` as the bytes of a MAVLink param id; ValueError if it cannot be one."""
    return mavlink_name(name, PARAM_ID_MAX_LEN, "parameter id")


def _fmt(value: float) -> str:
    return f"{value:.7g}"


class ParamServer:
    """Serves one :class:`ParamTable` on one link (see the module docstring for behaviour).

    ``burst`` is the most PARAM_VALUE messages sent per :meth:`service` call while a list
    request is being answered. Raises ValueError at construction for an id longer than 16
    characters, a duplicate id, or an unknown MAV_PARAM_TYPE.
    """

    def __init__(self, table: ParamTable, link: ParamLink, burst: int = 16) -> None:
        names = list(table.names())
        ids: dict[str, bytes] = {}
        types: dict[str, int] = {}
        for name in names:
            if name in ids:
                raise ValueError(f"duplicate parameter id {name!r}")
            ids[name] = check_param_id(name)
            ptype = int(table.param_type(name))
            if ptype not in INTEGER_PARAM_TYPES and ptype not in FLOAT_PARAM_TYPES:
                raise ValueError(f"parameter {name!r}: unknown MAV_PARAM_TYPE {ptype}")
            types[name] = ptype
        if burst < 1:
            raise ValueError("burst must be >= 1")
        self.table = table
        self.link = link
        self.burst = int(burst)
        self._names = tuple(names)
        self._index = {name: i for i, name in enumerate(names)}
        self._ids = ids
        self._types = types
        self._pending: deque[int] = deque()
        self.sets_accepted = 0
        self.sets_refused = 0

    @property
    def count(self) -> int:
        """Number of parameters served."""
        return len(self._names)

    @property
    def pending(self) -> int:
        """PARAM_VALUE messages still queued from a list request."""
        return len(self._pending)

    def handle(self, msg: Any) -> bool:
        """Answer one PARAM_* message; return True if it was a parameter request."""
        kind = msg.get_type()
        if kind == "PARAM_REQUEST_LIST":
            self._pending.clear()
            self._pending.extend(range(len(self._names)))
            return True
        if kind == "PARAM_REQUEST_READ":
            index = int(msg.param_index)
            if index >= 0:
                if index < len(self._names):
                    self.send_value(self._names[index])
            else:
                name = msg.param_id
                if name in self._index:
                    self.send_value(name)
            return True
        if kind == "PARAM_SET":
            self._handle_set(str(msg.param_id), msg.param_value)
            return True
        return False

    def service(self) -> int:
        """Send up to ``burst`` queued PARAM_VALUE; return how many were sent."""
        sent = 0
        while self._pending and sent < self.burst:
            self.send_value(self._names[self._pending.popleft()])
            sent += 1
        return sent

    def send_value(self, name: str) -> None:
        """Send PARAM_VALUE for ``name`` with its current value, index and the count."""
        try:
            value = float(self.table.get(name))
        except Exception:  # a broken table must not break the link
            value = math.nan
        self.link.mav.param_value_send(self._ids[name], value, self._types[name],
                                       len(self._names), self._index[name])

    def _refuse(self, name: str, value: Any, reason: str) -> None:
        self.sets_refused += 1
        shown = _fmt(value) if isinstance(value, float) else str(value)
        self.link.statustext(mavlink2.MAV_SEVERITY_WARNING, f"refused {name}={shown}: {reason}")
        if name in self._index:
            self.send_value(name)

    def _handle_set(self, name: str, raw: Any) -> None:
        if name not in self._index:
            self.sets_refused += 1
            self.link.statustext(mavlink2.MAV_SEVERITY_WARNING,
                                 f"refused {name}: no such parameter")
            return
        try:
            value = float(raw)
        except (TypeError, ValueError):
            self._refuse(name, str(raw), "not a number")
            return
        if not math.isfinite(value):
            self._refuse(name, value, "not finite")
            return
        new: float | int = value
        if self._types[name] in INTEGER_PARAM_TYPES:
            if value != math.floor(value):
                self._refuse(name, value, "not an integer")
                return
            new = int(value)
        try:
            reason = self.table.set(name, new)
        except Exception as exc:  # the table's own checks failed loudly: still a refusal
            reason = str(exc) or type(exc).__name__
        if reason is not None:
            self._refuse(name, value, str(reason))
            return
        self.sets_accepted += 1
        self.send_value(name)
