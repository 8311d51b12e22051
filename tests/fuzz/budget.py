"""How many inputs each fuzz target gets, and the per-input time bound ("no hang").

The profile comes from ``tests/conftest.py`` (``HIL_HYPOTHESIS_PROFILE``): under ``default``
each fuzz test draws its own few hundred inputs (a few thousand per target in all, derandomized
like the rest of the suite), under ``campaign`` each draws ``HIL_FUZZ_CAMPAIGN_EXAMPLES``
(10**5 unless set). :func:`bounded` runs one input under a SIGALRM watchdog: an input that
takes longer than the bound fails the test with :class:`InputHung` instead of stalling it (a
wall-clock bound, generous because the machine is shared; the decoders take microseconds).
"""

from __future__ import annotations

import contextlib
import os
import signal

from hypothesis import settings

CAMPAIGN = os.environ.get("HIL_HYPOTHESIS_PROFILE", "default") == "campaign"
CAMPAIGN_EXAMPLES = int(os.environ.get("HIL_FUZZ_CAMPAIGN_EXAMPLES", "100000"))
INPUT_BOUND_S = 5.0


def fuzz_settings(default_examples: int, share: int = 1, **extra) -> settings:
    """Hypothesis settings of one fuzz test: ``default_examples`` normally; under the campaign
    profile the campaign count divided by ``share`` (a target split over ``share`` test cases,
    e.g. one per frame, still gets the campaign count in all). No hypothesis deadline: the
    watchdog bounds time instead, so a loaded machine cannot turn slowness into a flaky failure.
    ``extra``: further hypothesis settings (e.g. ``suppress_health_check``)."""
    return settings(max_examples=CAMPAIGN_EXAMPLES // share if CAMPAIGN else default_examples,
                    deadline=None, **extra)


class InputHung(AssertionError):
    """One fuzz input ran longer than its bound."""


@contextlib.contextmanager
def bounded(seconds: float = INPUT_BOUND_S):
    """Fail with :class:`InputHung` if the body runs longer than ``seconds`` (main thread)."""
    def expired(signum, frame):
        raise InputHung(f"one input ran longer than {seconds:g} s")

    old = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
