"""``hil replay RUN_DIR``: the regression check of a flight build against a recorded run.

A lockstep run's CAN log holds every frame both sides sent, in order. This feeds the plant's
recorded frames (sensors and TICK, the exact bytes) to a fresh fsw process, open loop, tick by
tick, and compares every frame it answers with the recording: identical for the same build
(the bench is bit-exact), and for a changed law the first differing tick, frame and signals.
Compared: every byte of every actuator frame; of FSW_ACK its TICK and HEALTH bits 0-2 (its
EXEC_US and HEALTH bit 3, the deadline overrun, are wall-clock facts, not outputs of the law).
The fsw gets the run's parameters as the run flew them (the run's parameter journal
``fsw_params.jsonl``, fsw/param_journal.py: each fsw process's values from its first tick, and
each in-flight change, e.g. a ``hil monitor --set-param``, applied at the tick it took effect,
``python -m fsw.main --param-at``; a run recorded before the journal: ``fsw_stats.json``) and,
where the run had them, its coefficient tables; ``--param ID=VALUE`` replaces one's start value
(to see what a change does; of a design parameter, an input of the app's coefficient tables, with
tables designed for the new value, as ``hil run`` makes them). A planned fsw restart (``fault.fsw_restart_s``: the recording holds
the new fsw's start-up announce) is replayed as the run did it: the replayed fsw is killed and a
new one started before the rejoin tick, each with its own process's parameters and changes (a
change made before the restart is flown by the first and lost with it, as in the run).

``--build DIR`` flies the fsw of another source tree (``PYTHONPATH=DIR python -m fsw.main``, DIR
holding an ``fsw`` package), ``--build REV`` that of a git revision of this repository (``git
archive REV`` into a temporary directory, removed after): ``hil replay RUN --build main`` is the
regression check of main against a run recorded with the working tree, and the other way round.
The frames are read and compared with this tree's DBC.

A recording without its STOP tick (a run ended by SIGTERM or Ctrl-C, or whose fsw died) is
replayed as far as it goes, and the result says where it ends; the journal holds a dead fsw's
changes too. Of a run whose fsw died (the summary's failure: "flight software exited ..." or
"... was killed ...", its first tick, tick 0, too) or hung (the plant's "flight software did not
acknowledge tick N") the tick it died or hung in is replayed as well (after the restart, when a
restarted fsw died in its first tick): the plant's frames of it are in the recording, the fsw's
answer is not; a build that answers it is DIFFERENT there (the recording has no answer), a build
that dies there too (exits, or falls silent for ``--timeout``) is identical. An fsw stopped from
outside is no death of its law: one terminated by a signal (its ``fsw_stats.json`` error
"terminated by SIGTERM") or killed by SIGKILL (which leaves no stats: the OOM killer, an operator,
a supervisor; the recording cannot tell which, and the result says so) is replayed as a recording
cut there, the tick it was stopped in not compared. A run with neither journal nor ``fsw_stats.json`` is flown with the parameters
the summary's settings give (an in-flight change of such a run is not known). Exit status: 0 identical, 1 different (or the fsw failed),
2 usage error.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from interfaces.lifecycle import parent_env
from tools.errors import UsageError
from tools.run_cmd import MAX_TIMEOUT_S, MIN_TIMEOUT_S

ACK_IGNORED_HEALTH = 0x8   #: deadline overrun: wall clock, not law output
READY_TICK = 0xFFFFFFFF
RECV_SLICE_S = 0.05  #: [C] chosen: how often a wait for the fsw's frames checks that it still runs
#: the summary's failure of a run whose fsw died (tools/run_cmd.py ``_died``)
FSW_DIED = re.compile(r"flight software (exited with status|was killed by signal) ")
#: the plant's failure when the fsw stopped answering (plant_sim/node.py, its ACK watchdog)
FSW_HUNG = re.compile(r"flight software did not acknowledge tick (\d+) ")
SIGKILL_DIED = "flight software was killed by signal 9 "   #: tools/run_cmd.py ``_died`` of a SIGKILL
ROOT = Path(__file__).resolve().parents[1]  #: this source tree (the default build, the git repository)


@dataclass
class TickRecord:
    """The plant's frames of one tick (ending with its TICK) and the fsw's answer (ending with ACK)."""

    tick: int
    plant: list = field(default_factory=list)
    fsw: list = field(default_factory=list)
    restart: bool = False   #: a new fsw announced itself before this tick (fault.fsw_restart_s)


@dataclass
class Recording:
    """What replay needs of a recorded run: its app, parameters, tables, ticks and codec."""

    app: str
    #: per fsw process of the run, in order (a planned restart starts the next): (id -> value flown
    #: from its first tick, [(tick, {id: value})]: its in-flight changes, applied after ``tick``)
    processes: list
    coeffs: Path | None
    ticks: list
    codec: object
    note: str = ""          #: what the recording lacks, said with the result
    #: the tick the recorded fsw died or hung in (a run whose fsw died: its plant frames, its
    #: answer's frames sent before the death, no ACK), or None
    died_in: TickRecord | None = None
    died_how: str = "died"  #: "died" or "hung": how the recorded fsw ended in ``died_in``


def register(sub) -> None:
    p = sub.add_parser("replay", help="replay a recorded run's sensor frames to a fresh fsw and compare",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path, help="directory of a finished lockstep `hil run` (its CAN log: can.log, or where --can-log put it)")
    p.add_argument("--param", action="append", default=[], metavar="ID=VALUE",
                   help="fly this fsw parameter from the first tick instead of the recorded one (repeatable)")
    p.add_argument("--build", default=None, metavar="DIR|REV",
                   help="fly the fsw of this source tree (a directory holding the fsw package) or git "
                        "revision of this repository (e.g. main, HEAD~1); default: this tree")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S",
                   help=f"fsw liveness watchdog, {MIN_TIMEOUT_S:g}-{MAX_TIMEOUT_S:g} s (default 5 s)")
    p.set_defaults(func=run)


def _load(run_dir: Path) -> Recording:
    """The :class:`Recording` of the run in ``run_dir`` (UsageError, one line, when it is none)."""
    import can

    from interfaces.can.canlog import run_can_log
    from interfaces.can.codec import E2ECodec, dbc_path
    from tools import scenario

    if not run_dir.is_dir():
        raise UsageError(f"{run_dir}: no such directory")
    if not (run_dir / "summary.json").is_file():
        raise UsageError(f"{run_dir}: no summary.json: not the directory of a finished hil run")
    summary = json.loads((run_dir / "summary.json").read_text())
    try:
        log = run_can_log(run_dir, summary)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if summary.get("mode") != "lockstep":
        raise UsageError(f"{run_dir}: a {summary.get('mode')} run cannot be replayed (lockstep only)")
    app, processes, note = _params(run_dir, summary, scenario)
    coeffs = run_dir / "coefficients.py"
    codec = E2ECodec(dbc_path(app))
    senders = {m.frame_id: m.senders[0] for m in codec.db.messages}
    tick_id, ack_id = codec.frame_id("TICK"), codec.frame_id("FSW_ACK")
    ticks: list[TickRecord] = []
    current = TickRecord(-1)
    for msg in can.LogReader(str(log)):
        side = senders.get(msg.arbitration_id)
        if side == "PLANT":
            current.plant.append(msg)
            if msg.arbitration_id == tick_id:
                current.tick = int.from_bytes(msg.data[2:6], "little")
        elif side == "FSW" and msg.arbitration_id == ack_id and int.from_bytes(msg.data[2:6], "little") == READY_TICK:
            # a start-up announce: before the first TICK, or late (skipped), or after a tick answered
            # with none of the next tick's frames seen yet: a new fsw process (planned restart)
            if ticks and current.tick < 0 and not current.plant:
                current.restart = True
        elif side == "FSW" and current.tick >= 0:
            current.fsw.append(msg)
            if msg.arbitration_id == ack_id:
                ticks.append(current)
                current = TickRecord(-1)
    how, stopped = _fsw_end(run_dir, summary, current.tick)
    if stopped:
        note = "; ".join(n for n in (note, stopped) if n)
    died = current if how else None
    if not ticks and died is None:
        raise UsageError(f"{log} holds no complete tick")
    return Recording(app, processes, coeffs if coeffs.is_file() else None, ticks, codec, note, died, how or "died")


def _fsw_end(run_dir: Path, summary: dict, tick: int) -> tuple[str | None, str]:
    """How the recorded fsw ended in ``tick``, the last one the recording has the plant's frames
    of (-1: none): ("died" or "hung", "") when its law did (that tick is replayed), else (None,
    what the result says of an fsw stopped from outside, or "")."""
    failure = summary.get("failure") or ""
    hung = FSW_HUNG.search(failure)
    if hung and tick >= 0 and int(hung[1]) == tick:
        return "hung", ""
    if not FSW_DIED.match(failure):
        return None, ""
    stats = run_dir / "fsw_stats.json"
    try:
        error = (json.loads(stats.read_text()).get("error") or "") if stats.is_file() else ""
    except (OSError, ValueError, AttributeError):
        error = ""
    if error.startswith("terminated by "):
        return None, (f"the recorded fsw was stopped from outside ({error}), no death of its law: "
                      f"replayed as a recording cut there")
    if failure.startswith(SIGKILL_DIED):
        return None, ("the recorded fsw was killed by SIGKILL (from outside: the OOM killer, an operator "
                      "or a supervisor; no stats, the recording cannot say which), not judged a death of "
                      "its law: replayed as a recording cut there")
    return ("died", "") if tick >= 0 else (None, "")


def _params(run_dir: Path, summary: dict, scenario):
    """(app, [(start values, in-flight changes)] per fsw process, note) of the run: from its
    parameter journal (``fsw_params.jsonl``, written as the changes happened: every process's,
    those killed by a planned restart or dead too), else from ``fsw_stats.json`` (a run recorded
    before the journal: the last process's), else for a run whose fsw died from the summary's
    settings, as ``hil run`` made them."""
    from fsw.param_journal import read as read_journal
    from tools.run_cmd import PARAM_JOURNAL

    try:
        app = scenario.load(summary["scenario"]).app
    except KeyError as exc:
        raise UsageError(f"{run_dir}/summary.json has no {exc}") from None
    journal, stats_path = run_dir / PARAM_JOURNAL, run_dir / "fsw_stats.json"
    if journal.is_file():
        try:
            processes = read_journal(journal)
        except (OSError, ValueError) as exc:
            raise UsageError(f"parameter journal: {exc}") from None
        if not processes:
            raise UsageError(f"{journal} holds no start of a flight")
        failed = (json.loads(stats_path.read_text()).get("param_journal_errors") or 0) if stats_path.is_file() else 0
        note = (f"{failed} parameter journal writes failed in the run (a full disk?): a change may be "
                f"missing, and a DIFFERENT verdict the journal's" if failed else "")
        return app, [(dict(p), [(int(t), dict(v)) for t, v in c]) for p, c in processes], note
    if not stats_path.is_file():
        settings = summary.get("settings")
        if not isinstance(settings, dict):
            raise UsageError(f"{run_dir}: no fsw_stats.json and no settings in summary.json: the run's "
                             f"parameters are not recorded")
        params = scenario.load(summary["scenario"], settings).fsw_params
        return app, [(dict(params), [])], ("no fsw_stats.json nor parameter journal (the fsw died?): parameters "
                                           "from the summary's settings, an in-flight change not known")
    stats = json.loads(stats_path.read_text())
    params = stats.get("params_start") or (stats.get("app") or {}).get("params")
    if not params:
        raise UsageError(f"{stats_path} has no parameters of the run")
    changes = [(int(c["tick"]), dict(c["values"])) for c in stats.get("param_changes") or []]
    return app, [(dict(params), changes)], ""


def _ends_with_stop(codec, rec: TickRecord) -> bool:
    """True when the tick ``rec`` is the run's STOP tick (TICK.FLAGS bit 0, fsw/node.py FLAG_STOP)."""
    from fsw.node import FLAG_STOP

    tick = codec.db.get_message_by_name("TICK")
    frame = next(m for m in reversed(rec.plant) if m.arbitration_id == tick.frame_id)
    return bool(tick.decode(bytes(frame.data), decode_choices=False, scaling=False)["FLAGS"] & FLAG_STOP)


def _differences(codec, want, got) -> list[str]:
    """What differs between two frames of the fsw (empty when they agree)."""
    if want.arbitration_id != got.arbitration_id:
        return [f"frame {codec.name_of(want.arbitration_id)} recorded, {codec.name_of(got.arbitration_id)} replayed"]
    name = codec.name_of(want.arbitration_id)
    msg = codec.db.get_message_by_frame_id(want.arbitration_id)
    a = msg.decode(bytes(want.data), decode_choices=False, scaling=False)
    b = msg.decode(bytes(got.data), decode_choices=False, scaling=False)
    if name == "FSW_ACK":
        a = {"TICK": a["TICK"], "HEALTH": a["HEALTH"] & ~ACK_IGNORED_HEALTH}
        b = {"TICK": b["TICK"], "HEALTH": b["HEALTH"] & ~ACK_IGNORED_HEALTH}
    elif bytes(want.data) == bytes(got.data):
        return []
    return [f"{name}.{k}: recorded {a[k]}, replayed {b.get(k)}" for k in a if a[k] != b.get(k)]


def run(args) -> int:
    if not MIN_TIMEOUT_S <= args.timeout <= MAX_TIMEOUT_S:  # False for nan too
        raise UsageError(f"--timeout {args.timeout:g}: must be {MIN_TIMEOUT_S:g} to {MAX_TIMEOUT_S:g} seconds")
    rec = _load(args.run_dir)
    for params, _ in rec.processes:  # every fsw process of the run flies it from its first tick
        for item in args.param:
            pid, sep, value = item.partition("=")
            if not sep or pid not in params:
                raise UsageError(f"--param {item!r}: expected ID=VALUE with a parameter of {rec.app}")
            params[pid] = value
    if args.param:
        from fsw.main import app_module

        for params, _ in rec.processes:
            reason = app_module(rec.app).new_param_table().update({k: str(v) for k, v in params.items()})
            if reason:
                raise UsageError(f"--param: {reason}")
    with _build(args.build) as build, tempfile.TemporaryDirectory(prefix="hil-replay-tables-") as tmp:
        _design_tables(args, rec, Path(tmp))
        return _replay(args, rec, build)


def _design_tables(args, rec: Recording, tmp: Path) -> None:
    """A ``--param`` of a design parameter (an input of the app's coefficient tables, e.g. mrv's
    CTRL_CG) flies tables designed for its value, as ``hil run`` makes them for a run
    (:func:`tools.coefficients.for_run`, written into ``tmp``; the checked-in ones when they fit)."""
    from tools import coefficients

    design = coefficients.design_module(rec.app)
    given = {item.partition("=")[0] for item in args.param}
    if design is None or not given & set(design.DESIGN_PARAMS):
        return
    try:
        rec.coeffs = coefficients.for_run(rec.app, rec.processes[0][0], tmp)
    except (UsageError, ValueError) as exc:  # a design the tables cannot be made for: one line
        named = " ".join(i for i in args.param if i.partition("=")[0] in design.DESIGN_PARAMS)
        raise UsageError(f"--param {named}: no coefficient tables for it: {exc}") from None


@contextmanager
def _build(spec: str | None):
    """The source tree whose fsw is flown: this one (None), a directory, or a git revision of this
    repository exported to a temporary directory (removed after); UsageError for neither."""
    if spec is None:
        yield None
        return
    path = Path(spec)
    if path.is_dir():
        if not (path / "fsw" / "main.py").is_file():
            raise UsageError(f"--build {spec}: no fsw package there (fsw/main.py): not a hilbench source tree")
        yield path.resolve()
        return
    rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", "--quiet", f"{spec}^{{commit}}"],
                         capture_output=True, text=True)
    if rev.returncode != 0:
        raise UsageError(f"--build {spec}: neither a directory nor a git revision of {ROOT}")
    tmp = Path(tempfile.mkdtemp(prefix="hil-replay-build-"))
    try:
        archive = subprocess.Popen(["git", "-C", str(ROOT), "archive", rev.stdout.strip()], stdout=subprocess.PIPE)
        untar = subprocess.run(["tar", "-x", "-C", str(tmp)], stdin=archive.stdout, capture_output=True)
        archive.stdout.close()
        if archive.wait() != 0 or untar.returncode != 0:
            raise UsageError(f"--build {spec}: git archive of {rev.stdout.strip()[:12]} failed")
        if not (tmp / "fsw" / "main.py").is_file():
            raise UsageError(f"--build {spec}: revision {rev.stdout.strip()[:12]} has no fsw package (fsw/main.py)")
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _replay(args, rec: Recording, build: Path | None) -> int:
    import can

    ticks, codec = rec.ticks, rec.codec
    stopped = bool(ticks) and _ends_with_stop(codec, ticks[-1])
    channel = f"replay-{os.getpid()}-{int(time.time() * 1000) % 10**8}"
    env = {**os.environ, **parent_env()}
    if build is not None:  # python -m puts the working directory first on sys.path: the build's
        env["PYTHONPATH"] = str(build) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")

    def start(n: int):
        """The run's ``n``-th fsw process (0: the first; a planned restart starts the next) with its
        own start values and in-flight changes (a restart past the journal's last process: the
        first's start values and no change, as ``hil run`` starts a restarted fsw)."""
        params, changes = rec.processes[n] if n < len(rec.processes) else (rec.processes[0][0], [])
        cmd = [sys.executable, "-m", "fsw.main", "--app", rec.app, "--can", f"localbus:{channel}",
               "--mavlink", "none", "--tick-timeout", str(args.timeout),
               *[f"--param={k}={v!r}" if isinstance(v, float) else f"--param={k}={v}" for k, v in params.items()],
               *[f"--param-at={tick}:{k}={v!r}" for tick, values in changes for k, v in values.items()]]
        if rec.coeffs is not None:
            cmd += ["--coefficients", str(rec.coeffs.resolve())]
        return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env,
                                cwd=build)

    bus = can.Bus(interface="localbus", channel=channel)
    fsw = start(0)
    first, n_diff, n_frames, restarts, end = None, 0, 0, 0, ""
    died = rec.died_in
    where = " at its start-up"   # what the replay was doing, named when the fsw fails it
    try:
        _wait_ready(bus, codec, args.timeout, fsw)
        for tick in ticks + ([died] if died is not None else []):
            if tick.restart:  # fault.fsw_restart_s: the run killed its fsw and started a new one
                where = f" at the fsw restart before tick {tick.tick} ({tick.tick * 1e-3:.3f} s)"
                fsw.kill()
                fsw.communicate()
                fsw = start(restarts + 1)
                _wait_ready(bus, codec, args.timeout, fsw)
                restarts += 1
            where = f" at tick {tick.tick} ({tick.tick * 1e-3:.3f} s)"
            _feed(bus, tick)
            n_frames += len(tick.fsw)
            if tick is died:
                got, end = _last_answer(bus, codec, died.tick, args.timeout, fsw)
                diffs = _compared(codec, died.fsw, got) + _died_in_differences(codec, rec, got)
            else:
                got = _answer(bus, codec, tick.tick, args.timeout, fsw)
                diffs = _compared(codec, tick.fsw, got)
                if len(got) != len(tick.fsw):
                    diffs.append(f"{len(tick.fsw)} fsw frames recorded, {len(got)} replayed")
            n_diff += bool(diffs)
            first = first or ((tick.tick, diffs) if diffs else None)
        if stopped:  # the fsw ends at STOP; a recording cut short (no STOP) leaves it to be killed
            where = " after the STOP tick"
            fsw.wait(args.timeout)
    except (RuntimeError, subprocess.TimeoutExpired) as exc:
        fsw.kill()
        err = fsw.communicate()[1].strip().splitlines()
        print(f"hil replay {args.run_dir}: FAILED{where}: {exc}" + (f" ({err[-1]})" if err else ""))
        return 1
    finally:
        if fsw.poll() is None:
            fsw.kill()
            fsw.wait()
        bus.shutdown()
    head = f"hil replay {args.run_dir} ({rec.app}, {len(ticks)} ticks, {n_frames} fsw frames"
    head += (f", build {args.build}" if build is not None else "") + ")"
    notes = [rec.note] if rec.note else []
    n_changes = sum(len(v) for _, changes in rec.processes[:restarts + 1] for _, v in changes)
    if n_changes:
        notes.append(f"{n_changes} in-flight parameter changes replayed at their ticks")
    if restarts:
        notes.append(f"{restarts} fsw restart{'s' if restarts > 1 else ''} replayed")
    if died is not None:
        notes.append(f"the recorded fsw {rec.died_how} in tick {died.tick} (no answer recorded): given to the "
                     f"replayed fsw, which {end}")
    elif not stopped and ticks:
        notes.append(f"recording ends without STOP at tick {ticks[-1].tick}: the ticks recorded replayed")
    head += "".join(f" [{n}]" for n in notes)
    if first is None:
        print(f"{head}: identical to the recording")
        return 0
    tick, diffs = first
    print(f"{head}: DIFFERENT in {n_diff} ticks; first at tick {tick} ({tick * 1e-3:.3f} s):")
    for d in diffs[:10]:
        print(f"  {d}")
    return 1


def _died_in_differences(codec, rec: Recording, got: list) -> list[str]:
    """What differs in the tick the recorded fsw died or hung in, beyond its frames pair by pair:
    an answer (the recording has none), or another number of frames sent before the end."""
    recorded = rec.died_in.fsw
    if any(m.arbitration_id == codec.frame_id("FSW_ACK") for m in got):
        why = ("died in this tick" if rec.died_how == "died"
               else "hung in this tick (the plant's ACK watchdog ended the run)")
        return [f"the recorded fsw {why} without an answer (no FSW_ACK); "
                f"the replayed fsw answered it ({len(got)} frames, FSW_ACK last)"]
    if len(got) != len(recorded):
        return [f"{len(recorded)} fsw frames recorded before its end, {len(got)} replayed"]
    return []


def _feed(bus, rec: TickRecord) -> None:
    """Send the plant's recorded frames of one tick (the exact bytes) to the replayed fsw."""
    import can

    for msg in rec.plant:
        bus.send(can.Message(arbitration_id=msg.arbitration_id, data=bytes(msg.data), is_extended_id=False))


def _compared(codec, recorded: list, replayed: list) -> list[str]:
    """What differs between the recorded fsw frames of a tick and the replayed ones, pair by pair."""
    return [d for w, g in zip(recorded, replayed) for d in _differences(codec, w, g)]


def _recv(bus, timeout: float, fsw):
    """The fsw's next frame; RuntimeError when it exited (seen within :data:`RECV_SLICE_S`) or
    sent nothing for ``timeout`` s."""
    until = time.monotonic() + timeout
    while True:
        msg = bus.recv(min(RECV_SLICE_S, max(0.0, until - time.monotonic())))
        if msg is not None:
            return msg
        if fsw.poll() is not None:
            raise RuntimeError(f"the fsw exited ({fsw.returncode})")
        if time.monotonic() >= until:
            raise RuntimeError(f"the fsw fell silent for {timeout:g} s")


def _last_answer(bus, codec, tick: int, timeout: float, fsw) -> tuple[list, str]:
    """The fsw's frames for ``tick``, the one the recorded fsw died in, up to its ACK, its exit or
    ``timeout`` s of silence, and what it did (said in the result)."""
    out: list = []
    try:
        _answer(bus, codec, tick, timeout, fsw, out)
    except RuntimeError as exc:
        return out, f"did not answer it either ({exc})"
    return out, "answered it"


def _wait_ready(bus, codec, timeout: float, fsw) -> None:
    ack = codec.frame_id("FSW_ACK")
    deadline = time.monotonic() + max(timeout, 10.0)
    while time.monotonic() < deadline:
        msg = _recv(bus, timeout, fsw)
        if msg.arbitration_id == ack and int.from_bytes(msg.data[2:6], "little") == READY_TICK:
            return
    raise RuntimeError("the fsw never announced itself")


def _answer(bus, codec, tick: int, timeout: float, fsw, out: list | None = None) -> list:
    """The fsw's frames for ``tick``, up to and with its ACK (late announces skipped), appended
    to ``out`` (a new list by default: the frames so far are there if it raises)."""
    ack = codec.frame_id("FSW_ACK")
    out = [] if out is None else out
    while True:
        msg = _recv(bus, timeout, fsw)
        if msg.arbitration_id == ack:
            k = int.from_bytes(msg.data[2:6], "little")
            if k == READY_TICK:
                continue
            out.append(msg)
            if k == tick:
                return out
        else:
            out.append(msg)
