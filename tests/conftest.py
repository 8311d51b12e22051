"""Hypothesis profiles: ``default`` (fast, the normal test run) and ``campaign`` (many more
examples); choose with the environment variable ``HIL_HYPOTHESIS_PROFILE``."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("default", max_examples=25, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("campaign", max_examples=1000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HIL_HYPOTHESIS_PROFILE", "default"))
