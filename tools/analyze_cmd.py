"""``hil analyze``: design calculators of the seed documents, one sub-verb per app.

Each app that has one provides ``tools/<app>/analyze.py`` with ``register(sub)`` (the verb's
parser and its run function), found by package name: ``roll`` (seed 000, :mod:`tools.rv_roll.analyze`),
``rollout`` (seed 001), ``spin`` (seed 002), ``mrv`` (seed 003). This module holds only what
they share: number formatting for text and JSON.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import math

import numpy as np


def fmt(value: object) -> str:
    if value is None:
        return "unbounded"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.4e}"
    return str(value)


def clean_num(v: object) -> object:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, float, np.floating, np.integer)):
        v = float(v)
        return v if math.isfinite(v) else None
    return v


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``analyze`` and every app's sub-verb to the ``hil`` parser."""
    from tools import apps

    p = subparsers.add_parser("analyze", help="design calculators of the seed documents",
                              description="Design calculators of the seed documents.")
    sub = p.add_subparsers(dest="analysis", metavar="ANALYSIS")
    sub.required = True
    for app in apps.names():
        name = f"tools.{app}.analyze"
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name).register(sub)
