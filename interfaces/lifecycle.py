"""Process lifecycle shared by the bench's processes: never outlive the supervisor.

:func:`die_with_parent` asks the Linux kernel (``prctl(PR_SET_PDEATHSIG)``) to send SIGTERM to
this process when its parent dies, and turns SIGTERM into :class:`Terminated` (a
``SystemExit`` with status 143) raised wherever the process is, so ``finally`` blocks close the
logs and write the counters. Elsewhere it only installs the SIGTERM handler; the processes' liveness watchdogs still
end them when their peer falls silent.
"""

from __future__ import annotations

import ctypes
import signal
import sys

PR_SET_PDEATHSIG = 1


class Terminated(SystemExit):
    """SIGTERM arrived: the process is being stopped (exit status 128 + 15)."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated(128 + signum)


def die_with_parent() -> None:
    signal.signal(signal.SIGTERM, _on_sigterm)
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        except (OSError, AttributeError):
            pass


def peak_rss_kib() -> int | None:
    """This process's own peak resident set (KiB): ``VmHWM`` of ``/proc/self/status``.

    Not ``getrusage().ru_maxrss``: on Linux that keeps the maximum across ``execve``, so a
    process started by a large parent (``hil`` with numpy and matplotlib loaded) reports the
    parent's size at the fork. None where /proc is not there.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None
