"""README "Tests" and "Seed 000: property-based proofs": the hypothesis profiles of
tests/conftest.py: ``default`` draws 25 examples, derandomized (CI draws the same cases every
run); ``HIL_HYPOTHESIS_PROFILE=campaign`` draws 1000 random ones."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]


# Failed before the fix (the campaign profile inherited derandomize=True from "default").


def test_default_profile_as_stated():
    default = settings.get_profile("default")
    assert default.max_examples == 25 and default.derandomize is True


def test_campaign_profile_as_stated():
    campaign = settings.get_profile("campaign")
    assert campaign.max_examples == 1000 and campaign.derandomize is False


@pytest.mark.parametrize("env, examples, derandomized", [
    (None, 25, True), ("campaign", 1000, False)])
def test_the_environment_variable_chooses_the_profile(env, examples, derandomized):
    environ = {k: v for k, v in os.environ.items() if k != "HIL_HYPOTHESIS_PROFILE"}
    if env:
        environ["HIL_HYPOTHESIS_PROFILE"] = env
    code = "import tests.conftest; from hypothesis import settings as s; print(s.default.max_examples, s.default.derandomize)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=environ, capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == [str(examples), str(derandomized)]
