"""Run a command inside a private network namespace that has only a loopback interface.

``udp_multicast`` puts CAN frames in UDP multicast datagrams; on a real network interface they
could leave the machine. The bench therefore runs such a run inside a new user + network
namespace (``unshare -rn``, no privileges needed where unprivileged user namespaces are
enabled), where the only interface is ``lo``: this module, run as
``unshare -rn python -m tools.netns CMD...``, brings ``lo`` up, routes multicast to it,
checks that no other interface exists, sets ``HIL_NETNS=1`` and execs ``CMD``. Nothing sent in
there can reach any other address. MAVLink telemetry, which must reach a ground station
outside, leaves through a UDP socket opened outside the namespace and inherited
(``--mavlink-fd``).
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys

MULTICAST_NET = "224.0.0.0/4"


class NetnsError(RuntimeError):
    """The private namespace cannot be made here; one line for the user."""


def available() -> str | None:
    """None when ``unshare -rn`` works here, else why not (one line)."""
    unshare = shutil.which("unshare")
    if unshare is None:
        return "the 'unshare' command (util-linux) is not installed"
    if shutil.which("ip") is None:
        return "the 'ip' command (iproute2) is not installed"
    probe = subprocess.run([unshare, "-rn", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        return f"unprivileged network namespaces are not allowed here ({probe.stderr.strip() or 'unshare -rn failed'})"
    return None


def command(argv: list[str]) -> list[str]:
    """The command line that runs ``argv`` inside a fresh private namespace."""
    return [shutil.which("unshare") or "unshare", "-rn", sys.executable, "-m", "tools.netns", *argv]


def _setup() -> None:
    for args in (["ip", "link", "set", "lo", "up"], ["ip", "route", "add", MULTICAST_NET, "dev", "lo"]):
        proc = subprocess.run(args, capture_output=True, text=True)
        if proc.returncode != 0:
            raise NetnsError(f"{' '.join(args)}: {proc.stderr.strip()}")
    names = sorted(name for _, name in socket.if_nameindex())
    if names != ["lo"]:
        raise NetnsError(f"not a private namespace: interfaces {', '.join(names)} (only lo expected)")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv:
        print("usage: unshare -rn python -m tools.netns CMD [ARGS...]", file=sys.stderr)
        return 2
    try:
        _setup()
    except NetnsError as exc:
        print(f"netns: {exc}", file=sys.stderr)
        return 3
    os.environ["HIL_NETNS"] = "1"
    os.execvp(argv[0], argv)
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
