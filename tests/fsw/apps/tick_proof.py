"""The per-tick path of an app, under the checks of :mod:`tests.stepcheck`, tick by tick.

One tick is what :class:`fsw.node.FswNode` runs between the plant's TICK and the app's ACK,
less the codec: ``on_input(name, signals)`` for each decoded frame (``on_corrupt(name)`` for
one that failed its check), ``executive.run_tick(k)``, ``tx_frames(k)``, ``health_bits()``.
Every call is traced (:func:`tests.stepcheck.trace_calls`) or measured
(:func:`tests.stepcheck.objects_left_per_call`); a tick is a *transition* when the app's
``signature`` (its mode and the reason for it) differs after the tick: that is an event, which
may build its STATUSTEXT; every other tick is *steady* and must be clean.

``on_input`` may hold the decoded frame (a dict keyed by signal-name strings) and
``tx_frames`` the app's preallocated frame dicts and tuple: ``extra_types`` below; neither may
construct one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from tests.stepcheck import (StepTrace, function_of, objects_left_per_call, step_violations, trace_calls,
                             unreached_callees)

ON_INPUT_TYPES = (str, dict)
TX_TYPES = (str, dict, tuple)
#: tasks that only talk to the ground station (MAVLink floats and strings by design); the
#: proofs run with telemetry off (``tlm`` None), where they return at once
GROUND_ONLY = ("_telemetry", "_heartbeat")
#: run every tick but return at once unless an event is pending (a parameter changed in
#: flight, applied between ticks): the tracer proves the steady tick, the event is not step code
EVENT_GUARDED = ("apply_param_changes",)
#: static relaxations, each with its reason (see tests.stepcheck.step_violations)
STATIC_ALLOW = {"on_input": {"str"},      # frame and signal names as keys of the decoded frame
                "on_corrupt": {"str"},
                "tx_frames": {"str"},     # signal names as keys of the preallocated frames
                "run_tick": {"modulo"}}   # the schedule test tick % divisor, exact in integers


def run_tick_of(app, k: int, frames, corrupt=()) -> None:
    """One tick of the app as the node runs it (no codec)."""
    for name, signals in frames:
        app.on_input(name, signals)
    for name in corrupt:
        app.on_corrupt(name)
    app.executive.run_tick(k)
    app.tx_frames(k)
    app.health_bits()


@dataclass
class TickReport:
    steady: int = 0
    transitions: int = 0
    steady_violations: list[str] = field(default_factory=list)
    transition_violations: int = 0
    steady_trace: StepTrace = field(default_factory=StepTrace)


def trace_ticks(app, ticks, signature) -> TickReport:
    """Trace every call of every tick in ``ticks`` (``(k, frames, corrupt)``)."""
    rep = TickReport()
    for k, frames, corrupt in ticks:
        before = signature(app)
        rec = StepTrace()
        for name, signals in frames:
            trace_calls(app.on_input, [(name, signals)], ON_INPUT_TYPES, rec)
        for name in corrupt:
            trace_calls(app.on_corrupt, [(name,)], ON_INPUT_TYPES, rec)
        trace_calls(app.executive.run_tick, [(k,)], (), rec)
        trace_calls(app.tx_frames, [(k,)], TX_TYPES, rec)
        trace_calls(app.health_bits, [()], (), rec)
        if signature(app) != before:
            rep.transitions += 1
            rep.transition_violations += len(rec.violations)
        else:
            rep.steady += 1
            rep.steady_violations += rec.violations
            for code, lines in rec.lines.items():
                rep.steady_trace.lines.setdefault(code, set()).update(lines)
    return rep


def static_problems(trace: StepTrace) -> list[str]:
    """:func:`step_violations` of every function the steady ticks ran (branches the input did
    not reach included), ground-only tasks and event-guarded functions excepted."""
    problems = []
    seen = [function_of(code) for code in trace.lines
            if code.co_name not in GROUND_ONLY and code.co_name not in EVENT_GUARDED]
    extra, problems = unreached_callees(seen)   # called by name on branches not reached
    for fn in seen + extra:
        problems += step_violations(fn, STATIC_ALLOW.get(fn.__name__, frozenset()))
    return problems


def objects_per_tick(app, ticks, signature, warmup=(), skip=()):
    """(objects left on steady ticks, on transition ticks, the measurement) for ``ticks``;
    ``skip``: read-only tables of the app (:func:`tests.stepcheck.objects_left_per_call`)."""
    sigs = []

    def calls():
        for t in ticks:
            sigs.append(signature(app))
            yield t

    got = objects_left_per_call(lambda k, f, c: run_tick_of(app, k, f, c), calls(), [app],
                                warmup=warmup, skip=skip)
    sigs.append(signature(app))
    steady = [n for n, a, b in zip(got.objects, sigs, sigs[1:]) if a == b]
    moving = [n for n, a, b in zip(got.objects, sigs, sigs[1:]) if a != b]
    return steady, moving, got
