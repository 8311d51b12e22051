"""Review of issue 14 ("Fuzzing every decoder"): "The default test profile runs a few thousand
inputs per target". The fuzz README says "`default` runs 60..600 examples per test (about
4,700 examples)" in all: that is a few thousand over the six targets together, not per target.
Counted here from the hypothesis settings of each target's tests under the default profile
(max_examples times the test's parametrizations; tests/fuzz/budget.py fuzz_settings): on
4e7521d the bench protocol gets 480, the MAVLink receive path 920 (+150 keyed), and
400 for the scenario loader and 320 for --param; the codec and localbus pass. Fails on
4e7521d for those four targets (2,000: the reading of "a few thousand" used here).
"""

from __future__ import annotations

import importlib
import math

import pytest

from tests.fuzz.budget import CAMPAIGN

A_FEW_THOUSAND = 2000
"""[C] chosen: the smallest count that reads as "a few thousand" (issue 14)."""

TARGETS = {  # target of the issue: the fuzz modules that feed it
    "bench protocol": ["test_fuzz_bench_protocol"],
    "CAN frame codecs": ["test_fuzz_can_codec"],
    "localbus datagram parser": ["test_fuzz_localbus"],
    "MAVLink receive path": ["test_fuzz_mavlink", "test_fuzz_mavlink_signed", "test_fuzz_mavlink_udpin"],
    "scenario loader": [("test_fuzz_cli", "test_scenario_loader_takes_any_toml_and_sets")],
    "campaign loader": ["test_fuzz_campaign", "test_fuzz_campaign_runlist"],
    "--param parser": [("test_fuzz_cli", "test_fsw_main_param_accepts_exactly_the_valid_ones")],
}


def _inputs(fn) -> int:
    settings = getattr(fn, "_hypothesis_internal_use_settings", None)
    if settings is None or not hasattr(fn, "hypothesis"):
        return 0
    cases = math.prod(len(m.args[1]) for m in getattr(fn, "pytestmark", []) if m.name == "parametrize")
    return settings.max_examples * cases


@pytest.mark.skipif(CAMPAIGN, reason="counts the default profile")
@pytest.mark.parametrize("target", sorted(TARGETS))
def test_default_profile_runs_a_few_thousand_inputs_per_target(target):
    total = 0
    for entry in TARGETS[target]:
        module, only = (entry, None) if isinstance(entry, str) else entry
        mod = importlib.import_module(f"tests.fuzz.{module}")
        total += sum(_inputs(getattr(mod, name)) for name in dir(mod)
                     if name.startswith("test_") and (only is None or name == only))
    assert total >= A_FEW_THOUSAND, f"{target}: {total} inputs in the default profile"
