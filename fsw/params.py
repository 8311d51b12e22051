"""The typed parameter table of a flight app: names, units, ranges, defaults, applied between ticks.

Each parameter has a stable id (at most 16 characters, usable as a MAVLink param id), a type,
a default, an inclusive range and a unit. A parameter with ``choices`` is named: its value is
the index of one of those names (MAVLink carries the index); :meth:`ParamTable.update` takes
the name or the index, anything else is refused with the names. :meth:`ParamTable.set` range-checks a value and runs
the app's cross-checks (e.g. pa < pb < pc < pd) before anything changes; a refused value leaves
the table untouched and returns the reason. Accepted changes are applied by the app between
ticks (PX4 ``parameters_updated()`` style): laws never read the table themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

#: MAVLink MAV_PARAM_TYPE values (common.xml), so the table can serve the parameter protocol.
MAV_PARAM_TYPE_INT32 = 6
MAV_PARAM_TYPE_REAL32 = 9


#: when a parameter may change (``ParamDef.apply``)
FLIGHT = "flight"   #: any time: the app applies it between ticks, keeping every state
BOOT = "boot"       #: read at start-up only (refused in flight)
DESIGN = "design"   #: an input of the app's generated coefficient tables (refused in flight;
                    #: at start-up the tables must have been made for the value)


@dataclass(frozen=True)
class ParamDef:
    """One parameter: id, default, inclusive range, unit, one-line description, integer or not,
    when it may change (:data:`FLIGHT`, :data:`BOOT` or :data:`DESIGN`), and for a named
    parameter its ``choices`` (value ``i`` is ``choices[i]``: integer, range 0..len-1)."""

    name: str
    default: float
    lo: float
    hi: float
    unit: str
    doc: str
    integer: bool = False
    apply: str = FLIGHT
    choices: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.choices and not (self.integer and self.lo == 0 and self.hi == len(self.choices) - 1):
            raise ValueError(f"{self.name}: a named parameter is an integer 0..{len(self.choices) - 1}")
        if self.apply not in (FLIGHT, BOOT, DESIGN):
            raise ValueError(f"{self.name}: apply must be flight, boot or design")
        if not 1 <= len(self.name) <= 16:
            raise ValueError(f"parameter id {self.name!r} must have 1..16 characters")
        if not self.lo <= self.default <= self.hi:
            raise ValueError(f"default of {self.name} outside its range")


class ParamTable:
    """Values of a list of :class:`ParamDef`, with range checks and app cross-checks.

    ``check(values) -> str | None`` is called with the would-be values on every change and
    returns the reason to refuse, or None.
    """

    def __init__(self, defs: list[ParamDef], check: Callable[[dict[str, float]], str | None] | None = None) -> None:
        self._defs = {d.name: d for d in defs}
        self._values = {d.name: float(d.default) for d in defs}
        self._check = check
        self.generation = 0  # bumped on every accepted change
        self._changed: set[str] = set()
        self.pending = False  # a change waits to be applied (see take_changes)
        self.in_flight = False

    def names(self) -> list[str]:
        return list(self._defs)

    def definition(self, name: str) -> ParamDef:
        return self._defs[name]

    def get(self, name: str) -> float:
        return self._values[name]

    def choice(self, name: str) -> str:
        """The name of a named parameter's value (``CTRL_TOPO`` 3 -> ``"3R"``)."""
        return self._defs[name].choices[int(self._values[name])]

    def param_type(self, name: str) -> int:
        return MAV_PARAM_TYPE_INT32 if self._defs[name].integer else MAV_PARAM_TYPE_REAL32

    def values(self) -> dict[str, float]:
        return dict(self._values)

    def set(self, name: str, value: float) -> str | None:
        """Set one parameter; returns None when accepted, else why it was refused."""
        return self.update({name: value})

    def start_flight(self) -> None:
        """From now on (the run has started) only :data:`FLIGHT` parameters may change."""
        self.in_flight = True
        self._changed.clear()
        self.pending = False

    def update(self, changes: dict[str, float]) -> str | None:
        """Set several parameters at once (all or none); None when accepted, else the reason.

        In flight (after :meth:`start_flight`) every parameter that is not :data:`FLIGHT` is
        refused, with the reason."""
        in_flight = self.in_flight
        new = dict(self._values)
        for name, value in changes.items():
            d = self._defs.get(name)
            if d is None:
                return f"unknown parameter {name}"
            if in_flight and d.apply == DESIGN:
                return (f"{name} cannot change in flight: it is an input of the designed coefficient "
                        f"tables (set it before the run, e.g. hil run --set; hil design regenerates them)")
            if in_flight and d.apply == BOOT:
                return f"{name} cannot change in flight: it is read at start-up only"
            if d.choices and isinstance(value, str) and value.strip() in d.choices:
                value = d.choices.index(value.strip())
            try:
                v = float(value)
            except (TypeError, ValueError):
                if d.choices:
                    return f"{name}={value!r}: choose one of {', '.join(d.choices)}"
                return f"{name}: {value!r} is not a number"
            if not math.isfinite(v):
                return f"{name}: {value!r} is not finite"
            if d.integer and v != int(v):
                return f"{name}: {value!r} is not an integer"
            if d.choices and not d.lo <= v <= d.hi:
                return f"{name}={value!r}: choose one of {', '.join(d.choices)} (or their index 0..{int(d.hi)})"
            if not d.lo <= v <= d.hi:
                return f"{name}={v:g} out of range [{d.lo:g}, {d.hi:g}] {d.unit}".rstrip()
            new[name] = v
        if self._check is not None:
            reason = self._check(new)
            if reason:
                return reason
        self._changed.update(n for n in changes if new[n] != self._values[n])
        self.pending = bool(self._changed)
        self._values = new
        self.generation += 1
        return None

    def take_changes(self) -> frozenset[str]:
        """The ids whose value changed since the last call (the app applies exactly those)."""
        out = frozenset(self._changed)
        self._changed.clear()
        self.pending = False
        return out

    def design_mismatch(self, design: dict[str, float]) -> str | None:
        """Why coefficient tables made for ``design`` (id -> value) do not fit these values, or None."""
        for name, d in self._defs.items():
            if d.apply != DESIGN:
                continue
            if name not in design:
                return f"the coefficient tables do not say which {name} they were made for"
            if design[name] != self._values[name]:
                return (f"{name}={self._values[name]!r} needs coefficient tables designed for it "
                        f"(these are for {design[name]!r}): hil run designs them for the run; "
                        f"for python -m fsw.main use hil design APP --set {name}=... --out FILE "
                        f"and --coefficients FILE")
        return None
