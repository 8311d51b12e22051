"""SYS_STATUS.drop_rate_comm of every app: the stale input-ticks over (inputs x ticks).

MAVLink's common dialect defines ``drop_rate_comm`` as the communication drop rate in c%
(0..10000). The apps report the stale ticks of their ``status_monitors`` summed, over the
ticks flown times the number of those inputs: one input of M stale every tick is 1/M of the
link, every input stale every tick 100 %. (The base's first version kept each app's old
divisor: rollout divided 7 inputs' stale ticks by 5, mrv 11 frames' by 1, so one stale mrv
frame read 100 %.)
"""

from __future__ import annotations

import pytest

import fsw.main as fsw_main
from fsw.apps.app_base import BASE_HZ


class _SysStatus:
    """Stands in for the MAVLink link; keeps SYS_STATUS's drop-rate argument (permille)."""

    def __init__(self):
        self.drop_permille = None

    def sys_status(self, healthy, load, errors, drop_permille):
        self.drop_permille = drop_permille

    def __getattr__(self, name):
        return lambda *a, **k: 0


@pytest.mark.parametrize("app_name", ["rv_roll", "rollout", "spin", "mrv"])
@pytest.mark.parametrize("stale_inputs", ["one", "all"])
def test_drop_rate_is_the_stale_fraction_of_the_inputs(app_name, stale_inputs):
    params = fsw_main.app_module(app_name).new_param_table()
    link = _SysStatus()
    app, _ = fsw_main.build(app_name, params, link)
    monitors = app.status_monitors
    tick = BASE_HZ - 1  # the heartbeat after the first second: tick + 1 = 1000 ticks flown
    for i, m in enumerate(monitors):
        m.stale_ticks = BASE_HZ if (stale_inputs == "all" or i == 0) else 0
    app._heartbeat(tick)
    expected = 1000 if stale_inputs == "all" else 1000 // len(monitors)
    assert link.drop_permille == expected, (app_name, len(monitors))
