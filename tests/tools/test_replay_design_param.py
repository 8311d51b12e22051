"""``hil replay --param`` of a design parameter flies tables designed for its value
(tools/replay_cmd.py ``_design_tables``), checked so that the test fails if they are not flown.

spin's ``CTRL_GAINS`` (tools/spin/design.py ``DESIGN_PARAMS``, ``GAIN_SOURCES``: 0 the document's
gains, 1 the LQR design) is an input of the coefficient tables. With the tables designed for 1
the fsw flies other gains and its fin command departs from the recording (review 15e saw
DIFFERENT from tick 263 of the stored 0.4 s spin reference); with the recorded tables (for 0) the
fsw refuses ``CTRL_GAINS=1`` ("needs coefficient tables designed for it") and replay says FAILED
(checked by disabling ``_design_tables``). mrv's ``CTRL_CG`` (test_review15c_replay_design_param.py)
replays identical for its 0.4 s fixture, so it cannot show this.
"""

from __future__ import annotations

from tests.tools.patched_tree import ROOT, replay

FIXTURE = ROOT / "tests" / "data" / "replay" / "spin"


def test_a_design_parameter_flies_its_own_tables_and_changes_the_fin_command():
    proc = replay(FIXTURE, "--param", "CTRL_GAINS=1")
    said = proc.stdout + proc.stderr
    assert proc.returncode == 1 and "DIFFERENT" in said and "FAILED" not in said, said
    first = proc.stdout.split("first at tick ")[1]
    assert int(first.split()[0]) > 0, said   # tick 0 (the fins at rest) agrees: the gains act later
    assert "FIN_CMD." in first, said         # the law's output the gains feed
