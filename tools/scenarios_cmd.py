"""``hil scenarios``: the named scenarios, one line each."""

from __future__ import annotations

from tools import scenario


def register(sub) -> None:
    p = sub.add_parser("scenarios", help="list the scenarios with one-line descriptions",
                       description="List the scenarios that `hil run` accepts.")
    p.set_defaults(func=run)


def run(args) -> int:
    items = scenario.available()
    width = max(map(len, items))
    for name, description in items.items():
        print(f"{name:<{width}}  {description}")
    return 0
