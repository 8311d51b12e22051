"""Typed settings of a plant model: dotted keys in document units, with ranges and defaults.

A scenario file and ``hil run --set key=value`` both go through :func:`resolve`, which refuses
an unknown key, a non-numeric or non-finite value, a value out of range or a choice not
offered, with a one-line :class:`SettingError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


class SettingError(ValueError):
    """A setting that cannot be used; the message is one line for the user."""


@dataclass(frozen=True)
class Setting:
    """One key: default, inclusive range (numbers) or choices (strings), unit, description."""

    key: str
    default: float | int | str
    lo: float = -math.inf
    hi: float = math.inf
    unit: str = ""
    doc: str = ""
    integer: bool = False
    choices: tuple[str, ...] = ()

    def parse(self, raw) -> float | int | str:
        if self.choices:
            value = str(raw).strip()
            if value not in self.choices:
                raise SettingError(f"{self.key}={raw!r}: choose one of {', '.join(self.choices)}")
            return value
        if isinstance(raw, bool):
            raise SettingError(f"{self.key}={raw!r} is not a number")
        try:
            value = float(raw)
        except (TypeError, ValueError):
            raise SettingError(f"{self.key}={raw!r} is not a number") from None
        if not math.isfinite(value):
            raise SettingError(f"{self.key}={raw!r} is not finite")
        if self.integer:
            if value != int(value):
                raise SettingError(f"{self.key}={raw!r} is not an integer")
            value = int(value)
        if not self.lo <= value <= self.hi:
            raise SettingError(f"{self.key}={raw!r} is out of range [{self.lo:g}, {self.hi:g}] {self.unit}".rstrip())
        return value


def resolve(schema: list[Setting], overrides: dict) -> dict:
    """Defaults of ``schema`` with ``overrides`` applied and checked."""
    by_key = {s.key: s for s in schema}
    values = {s.key: s.default for s in schema}
    for key, raw in overrides.items():
        setting = by_key.get(key)
        if setting is None:
            raise SettingError(f"unknown key {key!r}")
        values[key] = setting.parse(raw)
    return values
