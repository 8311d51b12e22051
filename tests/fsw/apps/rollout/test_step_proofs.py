"""The rollout app's per-tick path is integer-only and allocation-free on steady ticks.

Every call of the tick (``on_input`` for the five input frames, ``on_corrupt``, the
executive's ``run_tick`` with the 1 kHz control and 100 Hz guidance tasks and the whole law
chain under them, ``tx_frames``, ``health_bits``) runs under the tracer of
:mod:`tests.stepcheck`, and the same flight is measured with ``tracemalloc``. The flight:
touchdown on spinning wheels with a heading error and a lateral offset drifting at 3 m/s
(all three axes act, the spin-up track demand at its clamp), brakes armed after 0.1 s, a wheel-slip episode (antiskid), a heading step that
saturates the steering, an INS loss (DEGRADED), invalid brake pressures (SAFE), a corrupt
frame (INS_NAV while the INS is lost, STEER_POS). A tick on which the mode or its reason changes is an event and may build its
STATUSTEXT; every other tick builds nothing. Telemetry is off (``tlm`` None).
"""

from __future__ import annotations

from fsw.apps.rollout import app as ro
from fsw.apps.rollout import coefficients as C
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.tick_proof import objects_per_tick, run_tick_of, static_problems, trace_ticks

N = 420


def make_app():
    table = ro.new_param_table()
    assert table.update({"CTRL_BRAKE_ON": 0.1}) is None
    return ro.build(table, None, E2ECodec(dbc_path(ro.APP), rx_names=ro.RX_NAMES), C)


def flight(app, n: int = N):
    """(tick, frames, corrupt) for ``app``; the steering position follows the command through
    an integer first-order lag slew-limited to 2 counts per tick (0.2 rad/s, about the
    actuator's STR_RATE), so the steering monitor sees a healthy axis."""
    meas = 0
    for k in range(n):
        meas += max(-2, min(2, (app._steer_cmd["DELTA_S"] - meas) >> 3))
        wheel = 30000 if 150 <= k < 180 else 36000          # left wheel slips 17 % for 30 ms
        psi = -400 if 200 <= k < 260 else -40                # 2.3 deg heading step
        st_press = 0 if 360 <= k < 363 else 1                # invalid pressures: SAFE
        t = k & 0xFFFF
        frames = [("WHEEL_SPEED", {"STATUS": 1, "W_LEFT": wheel, "W_RIGHT": 36050, "SAMPLE_TICK": t}),
                  ("WHEEL_NOSE", {"STATUS": 1, "W_NOSE": 36400, "SAMPLE_TICK": t}),
                  ("BRAKE_PRESS", {"STATUS": st_press, "P_LEFT": 300, "P_RIGHT": 310, "SAMPLE_TICK": t}),
                  ("STEER_POS", {"STATUS": 1, "DELTA_S": meas, "DELTA_R": 0, "SAMPLE_TICK": t})]
        if k % 10 == 0 and not 300 <= k < 340:               # INS lost for 40 ms: DEGRADED
            frames.append(("INS_NAV", {"STATUS": 1, "PSI": psi, "R": -3, "SAMPLE_TICK": t}))
            frames.append(("INS_VEL", {"STATUS": 1, "VX": 5000 - k, "SAMPLE_TICK": t}))
            frames.append(("INS_POS", {"STATUS": 1, "Y": 120 + 3 * k, "X": k * 5, "SAMPLE_TICK": t}))  # 3 m/s
        # corrupt frames: INS_NAV while the INS is lost anyway (steady), STEER_POS (an event)
        yield k, frames, ("INS_NAV",) if k == 325 else ("STEER_POS",) if k == 390 else ()


def signature(app):
    return app.mode, app.why


def test_steady_ticks_are_integer_only_and_construct_nothing():
    app = make_app()
    rep = trace_ticks(app, flight(app), signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    assert rep.transition_violations > 0
    # INIT>ACTIVE; INS loss and back; invalid pressures and back; corrupt STEER_POS and back:
    # each a change of mode or of its reason
    assert rep.transitions == 7 and rep.steady == N - 7
    seen = rep.steady_trace.functions
    for name in ("RolloutApp.on_input", "FlightApp.on_corrupt", "FlightApp.apply_param_changes",  # fsw/apps/app_base.py
                 "RolloutApp._control",
                 "RolloutApp._guidance", "RolloutApp._health", "RolloutApp.tx_frames",
                 "RolloutApp.health_bits", "Executive.run_tick", "RolloutChain.step_control",
                 "RolloutChain.step_guidance", "RolloutChain.reset_guidance",
                 "HeadingEstimator.step", "HeadingEstimator.reset", "HeadingReferenceModel.step",
                 "TrackDemand.step", "TrackDemand.reset",
                 "SpeedReference.step",
                 "TouchdownDetector.step", "SteeringMonitor.step", "InputMonitor.update",
                 "InputMonitor.accept"):
        assert name in seen, name
    assert len(seen) >= 30                                   # the law chain, kernels included
    assert not static_problems(rep.steady_trace)


def test_flight_reaches_the_laws_branches():
    """What the proof flight drives: braking armed, antiskid cutting torque on the slipping
    wheel, steering saturated by the heading step, every mode after INIT."""
    app = make_app()
    modes, sat_steer, t_left = set(), 0, []
    for k, frames, corrupt in flight(app):
        run_tick_of(app, k, frames, corrupt)
        modes.add(app.mode)
        ch = app.chain
        sat_steer += abs(ch.delta_s) >= round(app.params.values()["STR_LIM"] / 1e-4) - 1
        t_left.append(ch.t_left)
    assert not app.steer_mon.failed
    cut = t_left[145] > 0 and max(t_left[155:180]) < t_left[145] // 4   # the slipping wheel's torque
    assert modes == {ro.ACTIVE, ro.DEGRADED, ro.SAFE}          # INIT ends on tick 0
    assert sat_steer > 0 and cut > 0
    assert app.chain.track.limit_count > 0                      # the drift reached the demand's clamp


def test_steady_ticks_leave_no_object():
    app = make_app()
    ticks = flight(app)
    warm = [next(ticks)]
    steady, moving, got = objects_per_tick(app, ticks, signature, warmup=warm)
    assert len(steady) == N - 7 and sum(steady) == 0, got.sites
    assert len(moving) == 6 and min(moving) > 0    # tick 0 (INIT > ACTIVE) was the warm-up
