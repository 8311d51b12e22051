"""Review of issue 9 ("cover every per-tick function ... make the proof real") on the spin app.

The spin app's per-tick path is proven only by the two checks issue 9 showed can be fooled
(``assert_step_source_is_pure`` on ``_control`` alone and ``sys.getallocatedblocks`` net growth,
``tests/fsw/apps/spin/test_app.py::test_control_task_is_pure_and_allocation_free``), and the
README's proof table and "Not done yet" list say nothing of it (they name mrv's glue only).
Under the project's own tracer (``tests.stepcheck.trace_calls``, with the decoded-frame dicts,
names and the frames tuple allowed as for rv_roll and rollout), ``SpinApp.tx_frames`` builds a
dict and a tuple every tick (fsw/apps/spin/app.py:334), the very finding of issue 9 for
rv_roll. FAILS on 0bbe9dc.
"""

from __future__ import annotations

from fsw.apps.spin import app as sp
from fsw.apps.spin import coefficients as C
from interfaces.can.codec import E2ECodec, dbc_path
from tests.stepcheck import trace_calls


def test_spin_per_tick_path_constructs_nothing():
    codec = E2ECodec(dbc_path(sp.APP), rx_names=sp.RX_NAMES)
    app = sp.build(sp.new_param_table(), None, codec, C)
    acc = {"STATUS": 1, "AY": 100, "AZ": -300, "SAMPLE_TICK": 0}
    rate = {"STATUS": 1, "Q": 40, "R": -25, "SAMPLE_TICK": 0}
    roll = {"STATUS": 1, "PHI": 0, "SAMPLE_TICK": 0}
    clock = [0]

    def tick():
        k = clock[0]
        acc["SAMPLE_TICK"] = rate["SAMPLE_TICK"] = roll["SAMPLE_TICK"] = k & 0xFFFF
        roll["PHI"] = (k << 24) & 0xFFFFFFFF
        app.on_input("IMU_ACC", acc)
        app.on_input("IMU_RATE", rate)
        app.on_input("ROLL", roll)
        app.executive.run_tick(k)
        app.tx_frames(k)
        app.health_bits()
        clock[0] = k + 1

    for _ in range(300):          # past INIT: every input seen, ACTIVE, steady ticks
        tick()
    assert app.mode == sp.ACTIVE
    rec = trace_calls(tick, [()] * 20, extra_types=(dict, str, tuple))
    found = sorted({v for v in rec.violations if not v.startswith("test_spin_per_tick_path_constructs_nothing.")
                    and not v.startswith("tick ")})
    assert not found, "spin's per-tick path is not integer-only / construction-free:\n" + "\n".join(found)
