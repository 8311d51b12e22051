"""The rv_roll app's per-tick path is integer-only and allocation-free on steady ticks.

Every call of the tick (``on_input``, ``on_corrupt``, the executive's ``run_tick`` with the
control task, the switching law and the roll-angle integrator, ``tx_frames``,
``health_bits``) runs under the tracer of :mod:`tests.stepcheck` over a flight that crosses
every switching threshold with a dead time, loses the roll rate (stale, invalid, corrupt)
and gets it back; and the same flight is measured with ``tracemalloc``. Mode changes
(INIT -> FAILSAFE -> ACTIVE -> FAILSAFE ...) are events: those ticks may build their
STATUSTEXT, every other tick builds nothing. Telemetry is off (``tlm`` None): the telemetry
and heartbeat groups are ground-station code and return at once.
"""

from __future__ import annotations

from fsw.apps.rv_roll import app as rv
from fsw.apps.rv_roll.roll_angle import RollAngleIntegrator
from fsw.apps.rv_roll.switching import RollSwitchingLaw
from fsw.executive import Executive
from fsw.health import InputMonitor
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.tick_proof import objects_per_tick, static_problems, trace_ticks

Q = 128  # roll-rate counts per rad/s (RATE_Q)
N = 400  # ticks of the proof flight


def make_app():
    table = rv.new_param_table()
    assert table.update({"CTRL_TSD": 0.003}) is None   # a 3-tick switching delay line
    return rv.build(table, None, E2ECodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES))


def flight(n: int):
    """(tick, frames, corrupt) of a flight: no roll rate for 8 ticks (INIT -> FAILSAFE), then
    a rate sweeping 0..33 rad/s and back in 227 ticks (every threshold pa..pd, both ways),
    silent at 100-109 (stale; a corrupt frame at 107), invalid at 200-202, corrupt at 300,
    THRUST_AIR every 10th tick."""
    for k in range(n):
        frames = []
        phase = k * 37 % 8400
        p = (phase if phase < 4200 else 8400 - phase) * 33 * Q // 4200
        if k >= 8 and not 100 <= k < 110:
            frames.append(("RATE_SENSOR", {"ROLL_RATE": p, "STATUS": 0 if 200 <= k < 203 else 1, "SAMPLE_TICK": k}))
        if k % 10 == 0:
            frames.append(("THRUST_AIR", {"THRUST": -1500 + k % 3000, "QBAR": 30000, "STATUS": 1, "SAMPLE_TICK": k & 0xFFFF}))
        yield k, frames, ("RATE_SENSOR",) if k in (107, 300) else ()


def signature(app):
    return app.mode


def test_steady_ticks_are_integer_only_and_construct_nothing():
    app = make_app()
    rep = trace_ticks(app, flight(N), signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    # the flight reached what it should: every law output, every mode, each a few times
    # INIT > FAILSAFE (no rate by the 5-tick deadline) > ACTIVE, then > FAILSAFE > ACTIVE three
    # times (stale, invalid, corrupt)
    assert rep.transitions == app.mode_changes == 8
    assert rep.steady == N - 8
    assert rep.transition_violations > 0               # the tracer sees the STATUSTEXT being built
    seen = rep.steady_trace.functions
    for f in (rv.RvRollApp.on_input, rv.RvRollApp.on_corrupt, rv.RvRollApp._control,
              rv.RvRollApp.tx_frames, rv.RvRollApp.health_bits, rv.RvRollApp.apply_param_changes,
              Executive.run_tick, RollSwitchingLaw.step, RollAngleIntegrator.step,
              InputMonitor.update, InputMonitor.arrived, InputMonitor.corrupt, InputMonitor.accept):
        assert f.__qualname__ in seen
    assert {e[1].split(":")[0] for e in app.events} == {"FAILSAFE", "ACTIVE"}
    assert not static_problems(rep.steady_trace)


def test_steady_ticks_leave_no_object():
    """tracemalloc with the free lists emptied: zero objects per steady tick; the transition
    ticks leave their event (a tuple and its text) in ``app.events``."""
    app = make_app()
    ticks = list(flight(N))
    steady, moving, got = objects_per_tick(app, ticks[1:], signature, warmup=ticks[:1])
    assert len(steady) == N - 1 - 8 and sum(steady) == 0, got.sites
    assert len(moving) == 8 and all(n >= 2 for n in moving)


def test_switching_law_outputs_all_reached():
    """The flight above drives the law through -1, 0 and +1 (so the proof covers each branch)."""
    app = make_app()
    outs = set()
    from tests.fsw.apps.tick_proof import run_tick_of
    for k, frames, corrupt in flight(N):
        run_tick_of(app, k, frames, corrupt)
        outs.add(app.u)
    assert outs == {-1, 0, 1}


def test_the_proof_fails_for_a_string_on_a_branch(monkeypatch):
    """The same proof on a broken app fails: ``health_bits`` formatting a string on a branch
    (valve open) that the flight reaches on steady ticks."""
    app = make_app()
    monkeypatch.setattr(rv.RvRollApp, "health_bits", _string_health_bits)
    rep = trace_ticks(app, flight(N), signature)
    assert any("BINARY_OP" in v or "str value" in v for v in rep.steady_violations)


def _string_health_bits(self):
    if self.u:
        self.last_text = "valve %d" % self.u
    return 0 if self.rate_in.healthy else 1
