"""Process lifecycle shared by the bench's processes: never outlive the supervisor.

:func:`die_with_parent` asks the Linux kernel (``prctl(PR_SET_PDEATHSIG)``) to send SIGTERM to
this process when its parent dies, and turns SIGTERM into :class:`Terminated` (a
``SystemExit`` with status 143) raised wherever the process is, so ``finally`` blocks close the
logs and write the counters. A parent that died before the child armed that request would
go unnoticed (the kernel sends nothing for a death that came first), so a supervisor passes its
pid in the environment as ``HIL_PARENT_PID`` (``hil run`` and ``hil replay`` do) and the child
checks, once armed, that its parent is still that process; without the variable it compares
with the parent it had when this module was imported. Elsewhere it only installs the SIGTERM
handler; the processes' liveness watchdogs still end them when their peer falls silent.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1
#: the environment variable a supervisor sets to its own pid for the processes it starts
PARENT_PID_ENV = "HIL_PARENT_PID"
_PARENT_AT_IMPORT = os.getppid()


class Terminated(SystemExit):
    """SIGTERM or SIGINT arrived: the process is being stopped (exit status 128 + the signal)."""


def _on_sigterm(signum, frame) -> None:
    # once: a second signal (Ctrl-C reaches the supervisor too, which then sends SIGTERM) must
    # not interrupt the ``finally`` blocks that write the counters; SIGKILL still ends the process
    # (a Python no-op, not SIG_IGN: CPython raises OSError for a pending signal set to SIG_IGN)
    signal.signal(signal.SIGTERM, _again)
    signal.signal(signal.SIGINT, _again)
    raise Terminated(128 + signum)


def _again(signum, frame) -> None:
    """A stop signal after the first: already stopping."""


def stopping() -> None:
    """From here on a stop signal changes nothing: call it first in the ``finally`` that
    writes the counters (a run ending just as Ctrl-C is pressed must still write them)."""
    if signal.getsignal(signal.SIGTERM) is _on_sigterm:
        signal.signal(signal.SIGTERM, _again)
    if signal.getsignal(signal.SIGINT) is _on_sigterm:
        signal.signal(signal.SIGINT, _again)


def write_atomically(path, text: str) -> None:
    """``path`` holds ``text`` or what it held before, never a part (written beside, renamed)."""
    tmp = f"{path}.tmp"
    with open(tmp, "w") as fh:
        fh.write(text)
    os.replace(tmp, path)


def parent_env() -> dict[str, str]:
    """The environment entry a supervisor gives the processes it starts (its own pid)."""
    return {PARENT_PID_ENV: str(os.getpid())}


def die_with_parent() -> None:
    """SIGTERM and SIGINT -> :class:`Terminated` (Ctrl-C in a terminal sends SIGINT to the whole
    foreground group: each side then writes its counters as on SIGTERM, no traceback); on Linux
    also SIGTERM when the parent dies, and :class:`Terminated` at once if it already has (see
    the module docstring)."""
    signal.signal(signal.SIGTERM, _on_sigterm)
    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:   # (a background job ignores it)
        signal.signal(signal.SIGINT, _on_sigterm)
    if not sigterm_when_parent_dies():
        raise Terminated(128 + signal.SIGTERM)


def sigterm_when_parent_dies() -> bool:
    """On Linux, ask the kernel for SIGTERM when the parent dies (handled as this process's
    SIGTERM handler says); False when the parent is already gone (module docstring), True
    otherwise (and elsewhere)."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        except (OSError, AttributeError):
            return True
        expected = os.environ.get(PARENT_PID_ENV, "")
        expected_pid = int(expected) if expected.isdigit() else _PARENT_AT_IMPORT
        return os.getppid() == expected_pid
    return True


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
