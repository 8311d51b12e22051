"""Named flight parameters (``ParamDef.choices``): the value is the index of a name; a table
takes the name or the index and refuses anything else with the names (issue 13, item 2)."""

from __future__ import annotations

import pytest

from fsw.apps.spin import app as spin
from fsw.params import ParamDef, ParamTable

TOPO = ParamDef("CTRL_TOPO", 3, 0, 3, "", "autopilot", integer=True, choices=("2B", "2R", "3B", "3R"))


def test_name_or_index_sets_the_index():
    t = ParamTable([TOPO])
    for i, name in enumerate(("2B", "2R", "3B", "3R")):
        assert t.update({"CTRL_TOPO": name}) is None and t.get("CTRL_TOPO") == i
        assert t.choice("CTRL_TOPO") == name
    assert t.update({"CTRL_TOPO": 1}) is None and t.choice("CTRL_TOPO") == "2R"  # MAVLink sends the index
    assert t.update({"CTRL_TOPO": " 3B "}) is None and t.get("CTRL_TOPO") == 2


@pytest.mark.parametrize("bad", ["4X", "3b", "", 4, -1, "7"])
def test_other_values_are_refused_with_the_names(bad):
    t = ParamTable([TOPO])
    reason = t.update({"CTRL_TOPO": bad})
    assert reason is not None and "choose one of 2B, 2R, 3B, 3R" in reason, reason
    assert t.get("CTRL_TOPO") == 3  # unchanged


def test_a_named_parameter_is_an_integer_over_its_names():
    with pytest.raises(ValueError, match="named parameter"):
        ParamDef("X", 0, 0, 4, "", "x", integer=True, choices=("a", "b"))
    with pytest.raises(ValueError, match="named parameter"):
        ParamDef("X", 0, 0, 1, "", "x", choices=("a", "b"))


def test_spin_topology_and_gains_are_named():
    t = spin.new_param_table()
    assert t.definition("CTRL_TOPO").choices == spin.TOPOLOGIES
    assert t.definition("CTRL_GAINS").choices == spin.GAIN_SETS
    assert "choose one of document, design" in t.update({"CTRL_GAINS": "lqr"})
