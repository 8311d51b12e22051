"""Parameter changes at given ticks: how ``hil replay`` re-flies a run's in-flight PARAM_SETs.

A run records each change the app applied in flight with its tick (``fsw_stats.json``:
``param_changes``; :meth:`fsw.apps.app_base.FlightApp.apply_param_changes`). A change that
arrived during tick ``k`` (a PARAM_SET read by the telemetry group) is applied between ticks,
after the rate groups of ``k`` and before ``k``'s frames are sent. ``python -m fsw.main
--param-at k:ID=VALUE`` puts the same change into the table at the same point, and the app
applies it as it applied the original, so a replayed run flies the recorded values tick by tick.
Only for replay: the hook runs one dict look-up between ticks (no flight run installs it).
"""

from __future__ import annotations


def parse(items: list[str]) -> dict[int, dict[str, str]]:
    """``["245:CTRL_PD=27", ...]`` -> {245: {"CTRL_PD": "27"}}; ValueError (one line) on a bad item."""
    out: dict[int, dict[str, str]] = {}
    for item in items:
        tick, colon, change = item.partition(":")
        name, eq, value = change.partition("=")
        if not (colon and eq and name.strip() and tick.strip().isdigit()):
            raise ValueError(f"--param-at {item!r}: expected TICK:ID=VALUE (TICK a tick number >= 0)")
        out.setdefault(int(tick), {})[name.strip()] = value
    return out


def install(app, schedule: dict[int, dict[str, str]]) -> None:
    """Make ``app`` take ``schedule``'s changes between ticks (before its own parameter service).
    A change the table refuses stops the fsw with the reason (ValueError)."""
    apply = app.apply_param_changes

    executive = app.executive

    def between_ticks() -> None:
        changes = schedule.get(executive.tick)
        if changes is not None:
            reason = app.params.update(changes)
            if reason:
                raise ValueError(f"--param-at {executive.tick}: {reason}")
        apply()

    app.executive.between_ticks = between_ticks
