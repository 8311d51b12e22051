"""Hypothesis profiles: ``default`` (fast and derandomized: the normal test run and CI draw the
same examples every time, so a gate never fails at random) and ``campaign`` (many more, random
examples: where new counterexamples are found, then pinned with ``@example``); choose with the
environment variable ``HIL_HYPOTHESIS_PROFILE``."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", max_examples=25, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
# derandomize=False said: a profile inherits unset values from the one loaded (default's True)
settings.register_profile("campaign", max_examples=1000, deadline=None, derandomize=False,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HIL_HYPOTHESIS_PROFILE", "default"))
