"""Review 15e (issue 15, "Real time that holds"; review 15c's fix, the fsw's cycles locked to the
plant's TICK grid): when no new TICK arrives in the fsw's start-up probe window, the realtime fsw
never runs a cycle: it spins in ``wait_for`` on a NaN deadline for the rest of the run.

``fsw/node.py`` ``run_realtime`` times :data:`PHASE_PROBE_TICKS` TICK arrivals within
``PHASE_PROBE_TICKS * 2`` periods (20 ms at 1 kHz) after start-up; ``tick_grid_s`` starts at
``inf`` and only a NEW TICK seen by ``_handle_rt`` sets it (the first TICK is handled by the
announce loop, untimed). With none in that window ``first_cycle_s(inf, ...)`` is ``inf``, the
loop's ``phase = t0 - tick_grid_s`` is ``inf - inf = nan``, every ``target`` is NaN, and
``interfaces/can/pacing.py`` ``wait_for`` (``left <= 0.0`` is never true for NaN) polls the bus
for ever: the TICKs that come later are handled (``last_tick`` advances) but no cycle runs, no
ACK is sent, and the fsw's own watchdog (checked after each cycle) never fires. At the default
SCHED_FIFO 50 that is a pinned core at 100 %.

Any stall of the plant's first ticks over ~20 ms does it: its first model step (the roll-out's
took 9-88 ms before review 15c's ZOH fix), or the machine (the Benchmarks table's normal-priority
rows have stalls of 137-387 ms at p99.9 / max). Reproduced (a copy of ``plant_sim/`` whose rv_roll
model sleeps 50 ms in its first step; normal priority, so the spin starves nobody):

    cd COPY; PYTHONPATH=ROOT python -m tools.cli run rv_roll_const_q --mode realtime --rt-priority 0 \\
        --duration 0.5 --timeout 1 --mavlink none --no-plots --out R
        ->  "RUN FAILED: flight software did not stop after the plant's last tick"
    R/fsw_stats.json   ->  "ticks": 0, "last_tick": 499, "error": "terminated by SIGTERM", "jitter_us": null
    R/plant_stats.json ->  "ticks": 500, "ticks_before_first_ack": 500

Acceptable: the fsw locks onto the TICKs that do come and runs its cycles (here at least half
of the plant's ticks: the 50 ms stall and a loaded machine's misses cost far fewer).
"""

from __future__ import annotations

import json

from tests.tools.patched_tree import PLANT_ANCHOR, PLANT_FILE, hil, patched

STALL_S = 0.05   #: [C] chosen: the plant's first step, 2.5x the fsw's 20 ms probe window


def test_the_fsw_cycles_after_a_plant_stall_in_its_probe_window(tmp_path):
    build = patched(tmp_path, PLANT_FILE, PLANT_ANCHOR, "        if not getattr(self, '_stalled', False):\n"
                                                        "            self._stalled = True\n"
                                                        "            import time as _time\n"
                                                        f"            _time.sleep({STALL_S})\n")
    run = tmp_path / "run"
    proc = hil(build, "run", "rv_roll_const_q", "--mode", "realtime", "--rt-priority", "0", "--duration", "0.5",
               "--timeout", "1", "--mavlink", "none", "--no-plots", "--out", str(run))
    plant = json.loads((run / "plant_stats.json").read_text())
    fsw = json.loads((run / "fsw_stats.json").read_text())
    assert plant["ticks"] >= 400, (plant["ticks"], proc.stdout[-600:])   # the plant flew its run
    assert fsw["ticks"] >= plant["ticks"] // 2, (
        f"the fsw ran {fsw['ticks']} cycles of the plant's {plant['ticks']} ticks (it saw TICK "
        f"{fsw['last_tick']}): {json.loads((run / 'summary.json').read_text()).get('failure')}")
