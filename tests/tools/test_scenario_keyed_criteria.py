"""Keyed criteria of the shared scenario format: ``[criteria.SETTING.VALUE]`` merged over the
flat ``[criteria]`` for the runs where the named setting has that value (issue 13, item 1)."""

from __future__ import annotations

import pytest

from tools import scenario
from tools.errors import UsageError

HEAD = 'description = "test"\napp = "spin"\n[vehicle]\nroll_hz = 2.0\n'


@pytest.fixture
def write(tmp_path, monkeypatch):
    """A scenario file ``t`` of the spin app with the given text, visible to scenario.load."""
    path = tmp_path / "spin" / "scenarios" / "t.toml"
    path.parent.mkdir(parents=True)
    monkeypatch.setattr(scenario, "_paths", lambda: {"t": path})

    def put(text):
        path.write_text(HEAD + text)
    return put


def test_the_run_takes_the_table_of_its_value(write):
    write('[criteria]\ncompleted = true\ndiverged = false\nx = [0, 1]\n'
          '[criteria.topology.3B]\nx = [0.7, 0.8]\n[criteria.topology.3R]\ndiverged = true\n'
          '[criteria."vehicle.aero".linear]\ny = true\n')
    assert scenario.load("t").criteria == {"completed": True, "diverged": True, "x": [0, 1]}  # default 3R
    sc = scenario.load("t", {"control.topology": "3B"})
    assert sc.criteria == {"completed": True, "diverged": False, "x": [0.7, 0.8]}
    assert scenario.load("t", {"control.topology": "2B"}).criteria == {"completed": True, "diverged": False,
                                                                     "x": [0, 1]}
    sc = scenario.load("t", {"control.topology": "1", "vehicle.aero": "linear"})  # 2R by its index
    assert sc.criteria == {"completed": True, "diverged": False, "x": [0, 1], "y": True}


@pytest.mark.parametrize("text, message", [
    ('[criteria.topology.4X]\nx = true\n', "control.topology has no value '4X'"),
    ('[criteria.roll_hz."2.0"]\nx = true\n', "must name one setting with named values"),
    ('[criteria.nosuch.a]\nx = true\n', "must name one setting with named values"),
    ('[criteria.topology]\n3B = true\n', "must be a table"),
    ('[criteria.topology.3B.deeper]\nx = true\n', "must be a table of summary key"),
])
def test_an_unknown_key_or_value_is_a_usage_error(write, text, message):
    # whatever the run's settings: a table for another topology is still checked
    write(text)
    with pytest.raises(UsageError, match=message):
        scenario.load("t", {"control.topology": "2B"})


def test_every_scenario_of_every_app_still_loads():
    for name in scenario.available():
        sc = scenario.load(name)
        assert all(not isinstance(v, dict) for v in sc.criteria.values()), name
