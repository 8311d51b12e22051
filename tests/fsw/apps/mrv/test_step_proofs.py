"""The mrv app's per-tick path is integer-only and allocation-free on steady ticks.

Every call of the tick (``on_input`` for the eleven sensor frames, ``on_corrupt``, the
executive's ``run_tick`` with the fast (200 Hz), slow (100 Hz) and guidance (20 Hz) tasks and
the whole dynamic-inversion chain under them (CORDIC angles, table lookups, the two 3x3
inverses, Newton reciprocals, the manoeuvre sequence, the command recorder), ``tx_frames``,
``health_bits``) runs under the tracer of :mod:`tests.stepcheck`, and the same flight is
measured with ``tracemalloc``. The flight: COAST above 250 kft, INNER below, GUIDE below
125 kft far above the commanded 80 kft (alpha_c at its 10 deg limit), the manoeuvre programme
(rolls, sideslips, then released to the guidance), a rate burst that saturates the elevons,
a total alpha beyond the tables' 22.5 deg (clamped), an INS altitude loss (slow loop held),
an invalid and a corrupt INS frame, an IMU loss and a corrupt IMU frame (FAILSAFE and back),
a split IMU sample whose halves come from different ticks. A tick on which the mode changes
is an event and may build its STATUSTEXT; every other tick builds nothing. Telemetry is off
(``tlm`` None). A second, shorter flight proves the slow roll (kind 4) with the first-order
outer loop and the constant wn.
"""

from __future__ import annotations

from fsw.apps.mrv import app as mrv
from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.modes import COAST, FAILSAFE, GUIDE, INNER
from interfaces.can.codec import E2ECodec, dbc_path
from tests.fsw.apps.mrv.states import DEG, words
from tests.fsw.apps.tick_proof import objects_per_tick, run_tick_of, static_problems, trace_ticks

N = 700          #: ticks of the main proof flight (1 ms)
_CODEC = []


def make_app(**changes):
    if not _CODEC:
        _CODEC.append(E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES))
    table = mrv.new_param_table()
    if changes:
        assert table.update(changes) is None
    return mrv.build(table, None, _CODEC[0], C)


def _words(h_ft, alpha_t_deg=6.0, rates=(0.0, 0.0, 0.0), qbar=3400.0):
    return words(9000.0, alpha_t_deg * DEG, 20.0 * DEG, rates, 5.0 * DEG, 4.0 * DEG, qbar,
                 h_ft, -300.0, 8990.0)


def flight(n: int = N):
    """(tick, frames, corrupt) of the proof flight; the sensor frames as the plant sends them
    (``plant_sim.mrv.io``), the dicts made here, outside the traced calls."""
    for k in range(n):
        h = 260_000.0 if k < 40 else 240_000.0 if k < 80 else 110_000.0
        at = 24.0 if 520 <= k < 560 else 6.0                 # beyond the 22.5 deg grid: clamped
        rates = (2.5, -1.5, 1.0) if 400 <= k < 430 else (0.02, -0.01, 0.01)   # elevons saturate
        w = _words(h, at, rates, qbar=40.0 if 400 <= k < 430 else 3400.0)
        t = k & mrv.SAMPLE_MASK
        frames = []
        if k % 5 == 0:
            if not 300 <= k < 320:                            # IMU silent 20 ms: FAILSAFE
                frames.append(("IMU", {"STATUS": 1, "P": w["p"], "Q": w["q"], "SAMPLE_TICK": t}))
            r_tick = (k - 5) & mrv.SAMPLE_MASK if k == 600 else t   # halves of two ticks
            frames.append(("IMU_R", {"STATUS": 1, "R": w["r"], "SAMPLE_TICK": r_tick}))
            for name, key in (("INS_U", "u"), ("INS_V", "v"), ("INS_W", "w"), ("INS_VH", "vh")):
                frames.append((name, {"STATUS": 1, key.upper(): w[key], "SAMPLE_TICK": t}))
            frames.append(("AIR", {"STATUS": 1, "QBAR": w["qbar"], "SAMPLE_TICK": t}))
        if k % 10 == 0:
            frames.append(("INS_ATT", {"STATUS": 0 if k == 250 else 1, "C31": w["c31"],
                                       "C32": w["c32"], "SAMPLE_TICK": t}))
            frames.append(("INS_C33", {"STATUS": 1, "C33": w["c33"], "PSI": (k * 997) & 0xFFFF, "SAMPLE_TICK": t}))
            if not 460 <= k < 510:                            # altitude lost 50 ms: held
                frames.append(("INS_H", {"STATUS": 1, "H": w["h"], "SAMPLE_TICK": t}))
            frames.append(("INS_HDOT", {"STATUS": 1, "HDOT": w["hdot"], "SAMPLE_TICK": t}))
        # INS_C33 corrupt at 350 (INNER: INS stale in GUIDE) and again at 355, in INNER
        # already: a steady tick that handles a corrupt frame
        corrupt = ("INS_C33",) if k in (350, 355) else ("IMU_R",) if k == 650 else ()
        yield k, frames, corrupt


def configure_sequence(app, kind, rate_deg_s=0.0):
    """The manoeuvre programme on 50-tick steps from tick 100 (a guidance tick each)."""
    app.seq.configure(kind, 100, 50, rate_deg_s, mrv.BASE_HZ)


def _tables(app):
    """The 50 coefficient tables (54,400 ints, read-only in step): not walked per tick."""
    return tuple(f.table for f in app.ctrl.tables.fields)


def signature(app):
    return app.mode


def test_steady_ticks_are_integer_only_and_construct_nothing():
    app = make_app()
    configure_sequence(app, 3)
    rep = trace_ticks(app, flight(), signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    # COAST > INNER > GUIDE; INS_ATT invalid (tick 250): INNER > GUIDE (rates held at zero
    # while the INS is stale in GUIDE); IMU silent > FAILSAFE > GUIDE; corrupt INS_C33:
    # INNER > GUIDE; altitude lost 50 ms: INNER > GUIDE; corrupt IMU_R: FAILSAFE > GUIDE;
    # the mismatched IMU halves: the fast task holds the last whole sample (no transition)
    want = ["INNER", "GUIDE", "INNER", "GUIDE", "FAILSAFE", "GUIDE", "INNER", "GUIDE", "INNER",
            "GUIDE", "FAILSAFE", "GUIDE"]
    assert [e[1].split(":")[0] for e in app.events] == want
    assert rep.transitions == app.mode_changes == 12
    assert rep.steady == N - 12
    assert rep.transition_violations > 0                # the STATUSTEXT of each mode change
    seen = rep.steady_trace.functions
    for name in ("MrvApp.on_input", "FlightApp.on_corrupt", "FlightApp.apply_param_changes",  # fsw/apps/app_base.py
                 "MrvApp._fast", "MrvApp._slow",
                 "MrvApp._guidance", "MrvApp.tx_frames", "MrvApp.health_bits",
                 "MrvApp._health", "MrvApp._command", "MrvController.mode_step",
                 "MrvController.fast_at_mode",
                 "Executive.run_tick", "MrvController.slow",
                 "MrvController.guidance", "MrvController.locate", "FastLoop.step",
                 "FastLoop.trim_step", "FastLoop.zero", "SlowLoop.step", "SlowLoop.schedule",
                 "Guidance.step", "ManoeuvreSequence.step", "CommandRecorder.record",
                 "ModeLogic.step", "Inverse3.invert", "Vectoring.step", "InputMonitor.update",
                 "InputMonitor.arrived", "InputMonitor.corrupt", "InputMonitor.accept", "sample_tick", "ratio",
                 "recip"):
        assert name in seen, name
    assert not static_problems(rep.steady_trace)


def test_flight_reaches_every_mode_and_limit():
    """What the proof flight drives: every mode, elevon saturation, the guidance's alpha
    limit, the manoeuvre steps, the table clamp, stale and corrupt inputs."""
    app = make_app()
    configure_sequence(app, 3)
    modes, limited, slip, roll = set(), 0, 0, 0
    for k, frames, corrupt in flight():
        run_tick_of(app, k, frames, corrupt)
        modes.add(app.mode)
        limited += app.ctrl.guide.limited
        slip += app.ctrl.beta_cmd != 0
        roll += app.ctrl.phi_cmd != 0
    c = app.ctrl
    assert modes == {COAST, INNER, GUIDE, FAILSAFE}
    assert c.fast_loop.sat_count > 0 and c.tables.clamp_count > 0
    assert limited > 0 and slip > 0 and roll > 0
    ins = app.monitors["INS_H"]
    assert ins.stale_episodes == 1 and app.monitors["INS_C33"].corrupt_frames == 2
    assert app.monitors["IMU"].stale_episodes == 1 and app.monitors["IMU_R"].corrupt_frames == 1
    samples = app.stats()["samples"]
    # IMU_R alone during the 20 ms IMU silence (ticks 300, 305, 310, 315) and the halves of
    # two ticks at 600; INS_HDOT alone while INS_H is lost (ticks 460..500, five 100 Hz frames)
    assert samples["IMU"]["mismatches"] == 5 and samples["INS_VERT"]["mismatches"] == 5


def test_steady_ticks_leave_no_object():
    app = make_app()
    configure_sequence(app, 3)
    ticks = flight()
    warm = [next(ticks)]
    steady, moving, got = objects_per_tick(app, ticks, signature, warmup=warm, skip=_tables(app))
    assert len(steady) == N - 1 - 12 and sum(steady) == 0, got.sites
    assert len(moving) == 12 and min(moving) > 0     # each mode change leaves its event


def test_slow_roll_first_order_constant_wn_is_proven_too():
    """The other branches of the slow loop and the sequence: the slow 360 deg roll (kind 4:
    beta_c from the guidance, the total-angle limit by CORDIC), first-order desired dynamics,
    constant wn."""
    app = make_app(CTRL_ORDER=1, CTRL_WN_MODE=1)
    configure_sequence(app, 4, rate_deg_s=90.0)
    ticks = list(flight(300))
    rep = trace_ticks(app, ticks, signature)
    assert not rep.steady_violations, "\n".join(sorted(set(rep.steady_violations)))
    assert app.ctrl.guide.limited and app.ctrl.phi_cmd != 0
    assert not static_problems(rep.steady_trace)
    app = make_app(CTRL_ORDER=1, CTRL_WN_MODE=1)
    configure_sequence(app, 4, rate_deg_s=90.0)
    steady, moving, got = objects_per_tick(app, ticks[1:], signature, warmup=ticks[:1],
                                           skip=_tables(app))
    assert sum(steady) == 0, got.sites


def test_the_proofs_fail_for_the_old_elevon_frames(monkeypatch):
    """Both checks catch what they found in this app: ``tx_frames`` building its two frame
    dicts and the tuple at every fast-loop tick (the code before the frames were made at
    init)."""
    monkeypatch.setattr(mrv.MrvApp, "tx_frames", _frames_built_per_tick)
    app = make_app()
    rep = trace_ticks(app, flight(60), signature)
    assert any("BUILD_CONST_KEY_MAP" in v for v in rep.steady_violations)
    app = make_app()
    ticks = list(flight(60))
    steady, _, _ = objects_per_tick(app, ticks[1:], signature, warmup=ticks[:1], skip=_tables(app))
    assert sum(steady) >= 3 * len([k for k, _, _ in ticks[1:] if k % mrv.FAST_DIV == 0]) - 3


def _frames_built_per_tick(self, tick):
    if tick % mrv.FAST_DIV:
        return ()
    d = self.ctrl.fast_loop.d
    return (("ELEVON_A", {"MODE": self.mode, "D_R": d[0] >> 13, "D_L": d[1] >> 13}),
            ("ELEVON_B", {"SAT": 0, "D_T": d[2] >> 13, "D_B": d[3] >> 13}))
