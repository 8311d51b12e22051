"""The spin app's per-tick path is integer-only and allocation-free on steady ticks.

Every call of the tick (``on_input``, ``on_corrupt``, the executive's ``run_tick`` with the
control task and the selected autopilot, ``tx_frames``, ``health_bits``) runs under the tracer
of :mod:`tests.stepcheck` over a flight of each topology that goes INIT -> ACTIVE, flies the
0.5 G command with the roll angle turning at 2 Hz, loses the IMU (silent: FAILSAFE), gets a
corrupt rate frame, an invalid roll frame, an IMU rate frame older than the newest (out of
order: refused on a steady tick) and two IMU halves from different ticks, and recovers each time; the same flight is measured with ``tracemalloc``. Mode changes are events: those
ticks may build their STATUSTEXT, every other tick builds nothing. Telemetry is off.
"""

from __future__ import annotations

import math

import pytest

from fsw.apps.spin import app as sp
from fsw.apps.spin import coefficients as C
from fsw.apps.spin.laws import LAWS
from fsw.executive import Executive
from fsw.health import InputMonitor
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.tick_proof import objects_per_tick, static_problems, trace_ticks

N = 420           # ticks of the proof flight
BAM_PER_TICK = 2 * (1 << 32) // 1000 // 1   # 2 Hz of roll: 2 turns per 1000 ticks


def make_app(topology: str, fin_lim_deg: float = 90.0):
    table = sp.new_param_table()
    assert table.update({"CTRL_TOPO": topology, "CMD_T0": 0.05, "CTRL_FIN_LIM": fin_lim_deg}) is None
    return sp.build(table, None, E2ECodec(dbc_path(sp.APP), rx_names=sp.RX_NAMES), C)


def flight(n: int):
    """(tick, frames, corrupt): every input from tick 2 (INIT before), the IMU silent at
    150-159 (stale past the 3-tick deadline; a corrupt IMU_RATE at 155, already in FAILSAFE: a
    steady tick), a corrupt IMU_RATE at 250, ROLL invalid at 300,
    IMU_RATE stamped 5 ticks before the newest at 350 (out of order: refused, no mode change),
    IMU_ACC stamped 4 ticks ahead at 380 (a mismatched sample: FAILSAFE; the ACC frames of
    381-384 are then older than it, refused, and ACC goes stale at 384 for one tick: FAILSAFE
    again, back at 385)."""
    for k in range(n):
        t = k & 0xFFFF
        frames = []
        if k >= 2 and not 150 <= k < 160:
            frames.append(("IMU_ACC", {"STATUS": 1, "AY": 40 + k % 7, "AZ": -300 + k % 11,
                                       "SAMPLE_TICK": (k + 4) & 0xFFFF if k == 380 else t}))
            frames.append(("IMU_RATE", {"STATUS": 1, "Q": 20 - k % 5, "R": -25 + k % 3,
                                        "SAMPLE_TICK": (k - 5) & 0xFFFF if k == 350 else t}))
        if k >= 2:
            frames.append(("ROLL", {"STATUS": 0 if k == 300 else 1, "PHI": (k * BAM_PER_TICK) & 0xFFFFFFFF,
                                    "SAMPLE_TICK": t}))
        yield k, frames, ("IMU_RATE",) if k in (155, 250) else ()


def signature(app):
    return app.mode


@pytest.mark.parametrize("topology", ["2B", "2R", "3B", "3R"])
def test_steady_ticks_are_integer_only_and_construct_nothing(topology):
    app = make_app(topology)
    rep = trace_ticks(app, flight(N), signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    # INIT -> ACTIVE, then FAILSAFE and back for the silence, the corrupt frame, the invalid
    # roll, twice for the sample ahead (mismatch, then ACC stale): 1 + 3 x 2 + 4 mode changes;
    # none for the out-of-order rate frame (refused: fsw.health.InputMonitor.accept)
    assert rep.transitions == app.mode_changes == 11
    assert app.mon_rate.out_of_order == 1 and app.mon_acc.out_of_order == 4 and app.sample_mismatches == 1
    assert rep.transition_violations > 0               # the tracer sees the STATUSTEXT being built
    seen = rep.steady_trace.functions
    law = type(app.law)
    assert law is LAWS[topology]
    for f in (sp.SpinApp.on_input, sp.SpinApp.on_corrupt, sp.SpinApp._control, sp.SpinApp.tx_frames,
              sp.SpinApp.health_bits, sp.SpinApp.apply_param_changes, Executive.run_tick, law.step,
              InputMonitor.update, InputMonitor.arrived, InputMonitor.corrupt, InputMonitor.accept):
        assert f.__qualname__ in seen, f.__qualname__
    assert not static_problems(rep.steady_trace)
    assert app.law.dp != 0 or app.law.dy != 0          # the autopilot flew the command


@pytest.mark.parametrize("topology", ["2B", "3R"])
def test_steady_ticks_leave_no_object(topology):
    app = make_app(topology)
    ticks = list(flight(N))
    steady, moving, got = objects_per_tick(app, ticks[1:], signature, warmup=ticks[:1])
    assert len(moving) == 11 and len(steady) == N - 1 - 11
    assert sum(steady) == 0, got.sites


@pytest.mark.parametrize("topology", ["2B", "3R"])
def test_ticks_at_the_fin_limit_are_integer_only_and_construct_nothing(topology):
    # CTRL_FIN_LIM 1 deg: the 0.5 G command needs more fin than that (the two-loop's K_A alone
    # asks ~0.1 rad), so the clamps and the three-loop's anti-windup act on the steady ticks
    app = make_app(topology, 1.0)
    rep = trace_ticks(app, flight(N), signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    assert not static_problems(rep.steady_trace)
    law = app.law
    assert law.fin_max == round(0.017453292519943295 * 2 ** 20)      # 1 deg in Q11.20 rad
    if topology[0] == "2":
        assert max(abs(law.dp), abs(law.dy)) == law.fin_max            # flown at the clamp
    else:
        # the integrator held on the circle |xi| = xi_max (3R's magnitude clamp, laws.py: its
        # radial branch ran on the steady ticks), the fins inside the clamp
        assert law.xi_max * (1 - 2.0 ** -28) <= math.hypot(law.xp, law.xy) <= law.xi_max
        assert max(abs(law.dp), abs(law.dy)) <= law.fin_max
    app = make_app(topology, 1.0)
    ticks = list(flight(N))
    steady, _, got = objects_per_tick(app, ticks[1:], signature, warmup=ticks[:1])
    assert sum(steady) == 0, got.sites
