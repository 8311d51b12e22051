"""The ``hil`` command line: one parser, one sub-command module per verb.

Each sub-command module has ``register(subparsers)`` that adds its parser and sets
``func(args) -> int`` as the default. User mistakes raise :class:`tools.errors.UsageError`
and end as one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from tools.errors import UsageError

# (module, what it registers): imported lazily so `hil --help` stays fast.
COMMAND_MODULES = (
    "tools.run_cmd",
    "tools.scenarios_cmd",
    "tools.monitor_cmd",
    "tools.analyze_cmd",
    "tools.filter_cmd",
    "tools.design_cmd",
    "tools.replay_cmd",
    "tools.export_cmd",
    "tools.campaign_cmd",
    "tools.keygen_cmd",
)


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line and exit status 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        raise UsageError(f"{self.prog}: {message} (see --help)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="hil", description=(
        "Pseudo-HIL bench: run flight software against a plant simulator over CAN, "
        "watch it over MAVLink, analyse and design the control laws of the seed documents."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # that verb is not built yet
                continue
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        argv = sys.argv[1:] if argv is None else list(argv)
        # argparse (3.11) turns --OPT=-- into an empty list, which the command then trips on
        bad = next((a for a in argv if a.startswith("--") and a.partition("=")[2] == "--"), None)
        if bad is not None:
            raise UsageError(f"{bad}: '--' is not accepted as a value")
        args = build_parser().parse_args(argv)
        return int(args.func(args) or 0)
    except UsageError as exc:  # one line, even when it quotes user input holding a newline
        print("hil: error: " + " ".join(str(exc).splitlines()), file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hil: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
