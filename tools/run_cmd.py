"""``hil run SCENARIO``: start the plant and the flight software, supervise them, report.

Two processes on any multi-process transport (the default ``localbus``, ``socketcan:vcan0``,
``remote:...``); with ``--can virtual`` both run in this one process over python-can's
in-process bus, by the same code, so the two give the same bytes. The supervisor shows
progress, ends both processes if either fails (no orphans: each also dies with its parent),
and writes into the output directory: ``summary.json``, ``timeseries.csv``, PNG plots,
``can.log`` (python-can canutils format, every frame the plant sent or received),
``telemetry.tlog``, the settings and both processes' counters and stderr.

Run directory: a run starts in an empty (or new) ``--out``; a directory that already holds
files is refused, so no earlier run's logs or plots can mix into this one. ``--force`` first
deletes the files a run writes (the names above, and the files the earlier run listed in its
``summary.json``) and nothing else.

Every lockstep run also has the criterion ``wire_clean``: no lost frame, integrity error,
duplicate or tick gap on either side, or, with injected frame faults, exactly the integrity
errors injected and no more lost frames than were dropped or silenced.

Exit status: 0 when the run completed and its criteria hold, 1 when a criterion failed,
2 for a usage error (one line, before any process starts), 3 when a process failed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

from interfaces.can.bus import ALLOW_REMOTE_HOST_ENV, BusSpecError, open_bus, parse_spec
from interfaces.can.canlog import DEFAULT_NAME as DEFAULT_CAN_LOG, can_log_entry, check_can_log_path, open_can_log
from interfaces.can.pacing import fifo_permitted
from interfaces.lifecycle import PARENT_PID_ENV, Terminated, parent_env, sigterm_when_parent_dies
from tools import scenario as scenarios
from tools.errors import UsageError
from tools import apps, coefficients
from tools.summary import load_timeseries, miss_fraction, scenario_criteria, sum_counters, wire_criterion

EXIT_CRITERIA, EXIT_PROCESS = 1, 3
#: each fsw process's start parameters and in-flight changes, as they happen (fsw/param_journal.py)
PARAM_JOURNAL = "fsw_params.jsonl"
#: the files a run writes into its directory, besides the PNG plots (``--force`` deletes these)
RUN_FILES = ("summary.json", "timeseries.csv", "can.log", "telemetry.tlog", "plant_config.json",
             "fsw_stats.json", "plant_stats.json", "fsw.stderr", "plant.stderr", "can_remote.stderr",
             "coefficients.py", "telemetry-restart1.tlog", PARAM_JOURNAL)
#: SCHED_FIFO priority of --mode realtime without --rt-priority, where permitted ([C] chosen: the middle
#: of 1-99, above all normal-priority work, level with (not above) the kernel's threaded IRQ handlers
#: (FIFO 50); a user with a reason picks another; 0 asks for normal priority)
DEFAULT_RT_PRIORITY = 50
#: shortest --timeout (s): below it a loaded machine's scheduling delay alone ends runs as lost
MIN_TIMEOUT_S = 0.1
#: longest --timeout (s) ([C] chosen: an hour; a peer silent longer is lost, not slow)
MAX_TIMEOUT_S = 3600.0


def register(sub) -> None:
    p = sub.add_parser("run", help="run a scenario closed-loop: plant and fsw over CAN",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", help="scenario name (see `hil scenarios`)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a setting in document units, e.g. vehicle.y0_ft=0.002 (repeatable)")
    p.add_argument("--can", default=None, metavar="SPEC",
                   help="bus: localbus[:NAME] (default), virtual (one process), socketcan:vcan0, "
                        "remote (a python-can-remote server on 127.0.0.1 started for the run) or "
                        "remote:ws://HOST:PORT/; without it CAN_INTERFACE/CAN_CHANNEL/CAN_CONFIG apply")
    p.add_argument("--allow-remote-host", action="store_true",
                   help="let --can remote:ws://HOST:PORT/ (or CAN_CHANNEL) name a host other than "
                        "loopback; frames then cross the network unauthenticated")
    p.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep",
                   help="lockstep: the plant owns time, bit-exact (default); realtime: wall clock")
    p.add_argument("--duration", type=float, default=None, metavar="S", help="simulated seconds (run.duration_s)")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="output directory, new or empty (default runs/SCENARIO-YYYYmmdd-HHMMSS); "
                        "one that holds files is refused unless --force")
    p.add_argument("--force", action="store_true",
                   help="re-use a non-empty --out: first delete the files a run writes there "
                        "(logs, counters, settings, summary, the plots the earlier run listed), "
                        "nothing else")
    p.add_argument("--mavlink", default="udpout:127.0.0.1:14550", metavar="URL",
                   help="MAVLink 2 telemetry: udpout:IP:PORT (send there), udpin:IP:PORT or "
                        "udp:IP:PORT (listen there, answer who writes), or 'none' "
                        "(default udpout:127.0.0.1:14550)")
    p.add_argument("--mavlink-key", default=None, metavar="FILE",
                   help="MAVLink 2 signing key (32 bytes, mode 0600, from `hil keygen FILE`; default "
                        "$HIL_MAVLINK_KEY_FILE): the fsw signs all it sends and handles only correctly "
                        "signed packets; without a key the link is unauthenticated")
    p.add_argument("--mavlink-unsigned-reads", action="store_true",
                   help="with --mavlink-key, still answer unsigned parameter reads (PARAM_REQUEST_*); "
                        "writes and commands always need a signature")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    p.add_argument("--rt-priority", type=int, default=None, metavar="N",
                   help=f"realtime mode: run both processes at SCHED_FIFO priority N (1-99; default "
                        f"{DEFAULT_RT_PRIORITY}) when permitted (a one-line notice when not), each pinned to "
                        f"its own CPU where there are two; 0: normal priority, not pinned")
    p.add_argument("--can-log", type=Path, default=None, metavar="PATH",
                   help="write the CAN log here, format by extension: .log (candump text, the default "
                        "OUT/can.log), .asc, .blf (Vector), .csv, .trc, .mf4 (needs asammdf)")
    p.add_argument("--timeout", type=float, default=5.0, metavar="S",
                   help="liveness watchdog of both processes, > 0 (default 5 s)")
    p.add_argument("--mavlink-fd", type=int, default=None, help=argparse.SUPPRESS)  # netns re-run
    p.set_defaults(func=run)


def run(args) -> int:
    # started by a supervisor that asks for it (hil campaign --bus): SIGTERM, so an orderly stop
    # of the fsw and plant, when that supervisor dies, rather than a run flown on by an orphan
    if os.environ.get(PARENT_PID_ENV) and not sigterm_when_parent_dies():
        raise Terminated(128 + signal.SIGTERM)
    overrides = scenarios.parse_sets(args.set)
    if args.duration is not None:
        if not (args.duration > 0 and math.isfinite(args.duration)):
            raise UsageError(f"--duration {args.duration:g}: must be a positive number of seconds")
        overrides["run.duration_s"] = repr(args.duration)
    if not (MIN_TIMEOUT_S <= args.timeout <= MAX_TIMEOUT_S):
        raise UsageError(f"--timeout {args.timeout:g}: must be {MIN_TIMEOUT_S:g} to {MAX_TIMEOUT_S:g} seconds (a peer "
                         f"silent this long ends the run; less than a scheduler hiccup would end every run)")
    if args.mavlink_fd is None:
        from interfaces.mavlink.telemetry import check_url
        why = check_url(args.mavlink)
        if why:
            raise UsageError(f"--mavlink: {why}")
        _check_udpin_free(args.mavlink)
    args.mavlink_key = _key_file(args.mavlink_key)
    if args.mavlink_unsigned_reads and not args.mavlink_key:
        from interfaces.mavlink.signing import UNSIGNED_READS_WITHOUT_KEY
        raise UsageError(UNSIGNED_READS_WITHOUT_KEY)
    if args.rt_priority is not None:
        if args.mode != "realtime":
            raise UsageError("--rt-priority: only with --mode realtime")
        if not 0 <= args.rt_priority <= 99:
            raise UsageError(f"--rt-priority {args.rt_priority}: must be 1-99 (SCHED_FIFO) or 0 (normal priority)")
    sc = scenarios.load(args.scenario, overrides)
    out_dir = args.out.resolve() if args.out is not None else None  # made later: not checked here
    if args.can_log is not None and (why := check_can_log_path(args.can_log.resolve(),
                                                               args.can_log.resolve().parent != out_dir)):
        raise UsageError(f"--can-log {why}")
    if args.can_log is not None and out_dir is not None and args.can_log.resolve().parent == out_dir \
            and args.can_log.name in set(RUN_FILES) - {DEFAULT_CAN_LOG}:
        raise UsageError(f"--can-log {args.can_log}: the run writes its own {args.can_log.name} there: "
                         f"put the CAN log under another name")
    spec_text = args.can
    managed_remote = spec_text is not None and spec_text.strip().lower() in ("remote", "remote:")
    if spec_text is None and not os.environ.get("CAN_INTERFACE"):
        spec_text = f"localbus:run-{os.getpid()}-{int(time.time() * 1000) % 10**8}"
    try:
        spec = parse_spec(None if managed_remote else spec_text, default_channel=f"run-{os.getpid()}",
                          allow_remote_host=args.allow_remote_host or None) \
            if not managed_remote else None
    except BusSpecError as exc:
        raise UsageError(str(exc)) from None
    if spec is not None and spec.interface in ("socketcan", "localbus"):  # no access, no private bus
        try:
            open_bus(spec).shutdown()
        except BusSpecError as exc:
            raise UsageError(str(exc)) from None
    if args.mode == "realtime" and spec is not None and not spec.multiprocess:
        raise UsageError(f"--mode realtime --can {spec.interface}: the one-process bus is not paced on the wall "
                         f"clock; use a two-process bus (localbus, the default)")
    _check_deadline_criterion(sc)
    if sc.plant.get("fault.fsw_restart_s", -1.0) >= 0 and (args.mode != "lockstep" or
                                                          (spec is not None and not spec.multiprocess)):
        raise UsageError("fault.fsw_restart_s: only in lockstep over two processes (a restart is a new fsw process)")
    out = args.out or _default_out(sc.name)
    created = not out.exists()
    prepare_out(out, args.force)
    try:
        return _run_in(sc, spec, spec_text, managed_remote, args, out)
    except UsageError:
        # found once the run directory was made (a design the run's parameters ask for that
        # cannot be made): leave no directory behind, as for every other usage error
        if created and out.is_dir():
            shutil.rmtree(out)
        raise


def _run_in(sc, spec, spec_text, managed_remote, args, out: Path) -> int:
    """The run itself, in the prepared directory ``out``."""
    if spec is not None and spec.interface == "udp_multicast" and os.environ.get("HIL_NETNS") != "1":
        return _rerun_in_netns(args, spec_text, out)
    before = {p.name for p in out.iterdir()}
    (out / "plant_config.json").write_text(json.dumps(sc.plant, indent=1))
    _say(f"hil run {sc.name}: {sc.description}")
    t0 = time.monotonic()
    server = None
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _sigterm_interrupts) if main_thread else None
    try:
        try:
            if managed_remote:
                server, url = _start_remote_server(out)
                spec_text = f"remote:{url}"
            if spec is not None and not spec.multiprocess:
                transport = f"{spec} (single process)"
                failure = _run_single_process(sc, spec, args, out)
            else:
                transport = f"{spec_text or 'CAN_INTERFACE=' + os.environ.get('CAN_INTERFACE', '')} (two processes)"
                failure = _run_two_processes(sc, spec_text, args, out)
        finally:
            if server is not None:
                _stop(server)
        wall = time.monotonic() - t0
        return _report(sc, out, transport, args.mode, wall, failure, plots=not args.no_plots, before=before,
                       can_log=_can_log_path(args, out))
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


def _key_file(option: str | None) -> str | None:
    """The signing key file of this run (``--mavlink-key`` or $HIL_MAVLINK_KEY_FILE), checked
    now (UsageError, one line), or None."""
    from interfaces.mavlink.signing import KeyFileError, key_path_from, load_key_option
    try:
        load_key_option(option, "--mavlink-key")
    except KeyFileError as exc:
        raise UsageError(str(exc)) from None
    return key_path_from(option)


def _key_args(args) -> list[str]:
    """The fsw's signing options for this run."""
    out = ["--mavlink-key", args.mavlink_key] if args.mavlink_key else []
    return out + (["--mavlink-unsigned-reads"] if args.mavlink_unsigned_reads else [])


def _check_udpin_free(url: str) -> None:
    """A udpin/udp telemetry address must be free to bind now (else the fsw could not start)."""
    kind, _, rest = url.partition(":")
    if kind not in ("udpin", "udp"):
        return
    host, _, port = rest.rpartition(":")
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.bind((host, int(port)))
        except OSError as exc:
            raise UsageError(f"--mavlink {url}: cannot listen there: {exc.strerror or exc}") from None


def _sigterm_interrupts(signum, frame) -> None:
    """SIGTERM to ``hil run``: end it as Ctrl-C does (children stopped, summary written)."""
    raise KeyboardInterrupt


def _default_out(name: str) -> Path:
    base = Path("runs") / f"{name}-{time.strftime('%Y%m%d-%H%M%S')}"
    out, n = base, 1
    while out.exists():
        n += 1
        out = base.with_name(f"{base.name}-{n}")
    return out


def prepare_out(out: Path, force: bool) -> None:
    """Make ``out`` ready for this run, before anything starts: created if new, refused when it
    holds files (with ``force``, the files an earlier run wrote are deleted, and only those),
    and proven writable by writing a file into it. Every problem is a one-line
    :class:`UsageError`."""
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot create it: {exc.strerror or exc}") from None
    present = {p.name for p in out.iterdir()}
    if present and not force:
        raise UsageError(f"--out {out}: directory is not empty (an earlier run's files would mix "
                         "into this one); choose a new directory, or --force to delete the run files in it")
    try:
        for name in present & run_files(out):
            path = out / name
            if path.is_file() or path.is_symlink():
                path.unlink()
        probe = out / f".hil-write-test-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write there: {exc.strerror or exc}") from None


def run_files(out: Path) -> set[str]:
    """Names of the files a run writes into ``out``: the fixed ones, and those the earlier
    run's ``summary.json`` lists (its plots); without such a list, every PNG."""
    names = set(RUN_FILES)
    listed = _read_json(out / "summary.json").get("files")
    if isinstance(listed, list):
        names.update(n for n in listed if isinstance(n, str) and "/" not in n)
    else:
        names.update(p.name for p in out.glob("*.png"))
    return names


# -- udp_multicast: the same run inside a private network namespace ------------------------

def _rerun_in_netns(args, spec_text: str, out: Path) -> int:
    """Run this very ``hil run`` again inside ``unshare -rn`` (only ``lo`` exists there, see
    :mod:`tools.netns`), with the MAVLink socket opened out here and inherited."""
    from interfaces.mavlink.telemetry import connected_udpout_socket
    from tools import netns

    why = netns.available()
    if why:
        raise UsageError(f"--can {spec_text} runs in a private network namespace, but {why}; "
                         "use the default localbus")
    argv = [sys.executable, "-m", "tools.cli", "run", args.scenario, "--can", spec_text, "--mode", args.mode,
            "--out", str(out), "--timeout", str(args.timeout)]
    for item in args.set:
        argv += ["--set", item]
    if args.duration is not None:
        argv += ["--duration", str(args.duration)]
    if args.no_plots:
        argv.append("--no-plots")
    argv += _key_args(args)
    if args.allow_remote_host:
        argv.append("--allow-remote-host")
    if args.force:
        argv.append("--force")
    sock = None
    if args.mavlink != "none":
        try:
            sock = connected_udpout_socket(args.mavlink)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        argv += ["--mavlink-fd", str(sock.fileno())]
    else:
        argv += ["--mavlink", "none"]
    try:
        proc = subprocess.run(netns.command(argv), env=_child_env(),
                              pass_fds=(sock.fileno(),) if sock is not None else ())
    finally:
        if sock is not None:
            sock.close()
    return proc.returncode


# -- two processes -----------------------------------------------------------------------

def _child_env() -> dict:
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parent.parent)
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _realtime_args(args, which: int) -> list[str]:
    """--rt-priority (default :data:`DEFAULT_RT_PRIORITY`, 0 none; checked here first: a one-line
    notice when SCHED_FIFO is refused) and, with
    it, --cpu: the fsw on the first CPU this process may use, the plant on the second, where there
    are two. Without real-time priority neither is pinned: on a loaded machine a pinned process
    cannot move to a free CPU (measured: a 5 s realtime run pinned at normal priority beside other
    work took 22 s of wall time and lost the plant)."""
    out = []
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    prio = DEFAULT_RT_PRIORITY if args.rt_priority is None else args.rt_priority
    if prio:
        why = fifo_permitted(prio)
        if why is None:
            out += ["--rt-priority", str(prio)]
            out += ["--cpu", str(cpus[which])] if len(cpus) >= 2 else []
        elif which == 0:
            _say(f"hil run: --rt-priority {prio}: SCHED_FIFO not permitted ({why}); normal priority")
    return out


def _can_log_path(args, out: Path) -> Path:
    return args.can_log.resolve() if args.can_log is not None else out / DEFAULT_CAN_LOG


def _run_two_processes(sc, spec_text, args, out: Path) -> str | None:
    can_args = ["--can", spec_text] if spec_text else []
    params = [f"--param={k}={v!r}" for k, v in sc.fsw_params.items()]  # repr: exact round trip
    tables = coefficients.for_run(sc.app, sc.fsw_params, out)
    params += ["--coefficients", str(tables)] if tables is not None else []
    mav = ["--mavlink-fd", str(args.mavlink_fd)] if args.mavlink_fd is not None else ["--mavlink", args.mavlink]
    fsw_cmd = [sys.executable, "-m", "fsw.main", "--app", sc.app, "--mode", args.mode, *can_args,
               *mav, *_key_args(args), "--tlog", str(out / "telemetry.tlog"),
               "--stats", str(out / "fsw_stats.json"), "--param-journal", str(out / PARAM_JOURNAL),
               "--tick-timeout", str(args.timeout), *params]
    plant_cmd = [sys.executable, "-m", "plant_sim.main", "--model", sc.app, "--mode", args.mode,
                 *can_args, "--config", str(out / "plant_config.json"), "--out", str(out),
                 "--stats", str(out / "plant_stats.json"), "--ack-timeout", str(args.timeout), "--progress",
                 "--can-log", str(_can_log_path(args, out))]
    if args.mode == "realtime":
        fsw_cmd += _realtime_args(args, 0)
        plant_cmd += _realtime_args(args, 1)
    env = _child_env()
    env.update(parent_env())   # each side ends at once if this process died before it armed
    if args.allow_remote_host:
        env[ALLOW_REMOTE_HOST_ENV] = "1"
    for stale in ("fsw_stats.json", "plant_stats.json", PARAM_JOURNAL):
        (out / stale).unlink(missing_ok=True)
    restarted = 0
    with open(out / "fsw.stderr", "w") as fsw_err, open(out / "plant.stderr", "w") as plant_err:
        def start_fsw(cmd):
            return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=fsw_err, env=env,
                                    pass_fds=(args.mavlink_fd,) if args.mavlink_fd is not None else ())

        fsw = start_fsw(fsw_cmd)
        plant = subprocess.Popen(plant_cmd, stdout=subprocess.PIPE, stderr=plant_err, env=env, text=True)
        progress = _Progress()
        reader = threading.Thread(target=progress.follow, args=(plant.stdout,), daemon=True)
        reader.start()
        failure = None
        try:
            while True:
                if progress.restarts > restarted:  # fault.fsw_restart_s: the plant asks, before that tick
                    restarted += 1
                    _kill(fsw)
                    fsw = start_fsw(_restarted_cmd(fsw_cmd, out, restarted))
                p_rc, f_rc = plant.poll(), fsw.poll()
                if p_rc is not None:
                    if p_rc != 0:
                        failure = _died("plant", p_rc, out / "plant.stderr", _plant_last_tick(out, progress.tick))
                    else:
                        try:
                            f_rc = fsw.wait(args.timeout + 2)
                        except subprocess.TimeoutExpired:
                            failure = "flight software did not stop after the plant's last tick"
                        else:
                            if f_rc != 0:
                                failure = _died("flight software", f_rc, out / "fsw.stderr", _fsw_last_tick(out, progress.tick))
                    break
                if f_rc is not None and (f_rc != 0 or _waited_out(plant, args.timeout + 2)):
                    failure = _died("flight software", f_rc, out / "fsw.stderr", _fsw_last_tick(out, progress.tick))
                    break
                time.sleep(0.05)
        except KeyboardInterrupt:
            failure = "interrupted"
        finally:
            for proc in (plant, fsw):
                _stop(proc)
            reader.join(1)
            progress.done()
    return failure


def _kill(proc: subprocess.Popen) -> None:
    """The fault of ``fault.fsw_restart_s``: the process dies at once (SIGKILL), as in a crash."""
    proc.kill()
    proc.wait()


def _restarted_cmd(cmd: list[str], out: Path, n: int) -> list[str]:
    """The fsw's command line for its ``n``-th restart: its telemetry in ``telemetry-restartN.tlog``
    (the first process's log is kept)."""
    cmd = list(cmd)
    cmd[cmd.index("--tlog") + 1] = str(out / f"telemetry-restart{n}.tlog")
    return cmd


def _waited_out(proc: subprocess.Popen, timeout: float) -> bool:
    """True when ``proc`` is still running after ``timeout`` s (an fsw that ended cleanly
    after STOP leaves the plant a moment to write its logs)."""
    try:
        proc.wait(timeout)
        return False
    except subprocess.TimeoutExpired:
        return True


def _fsw_last_tick(out: Path, plant_tick: int) -> int:
    """The last tick the dead fsw received (its ``fsw_stats.json``, written as it died), else
    ``plant_tick`` (the plant's last progress line: every 1000 ticks)."""
    return _stats_tick(out / "fsw_stats.json", "last_tick", plant_tick)


def _plant_last_tick(out: Path, plant_tick: int) -> int:
    """The tick the dead plant was in (its ``plant_stats.json``, written as it died: ``ticks``
    done, the number of the next), else ``plant_tick`` (its last progress line)."""
    return _stats_tick(out / "plant_stats.json", "ticks", plant_tick)


def _stats_tick(path: Path, key: str, fallback: int) -> int:
    """The tick ``key`` of the stats file ``path``, else ``fallback`` (no such file, or no tick)."""
    try:
        tick = json.loads(path.read_text()).get(key)
    except (OSError, ValueError, AttributeError):
        return fallback
    return tick if isinstance(tick, int) and tick >= 0 else fallback


def _died(who: str, rc: int, stderr_path: Path, tick: int) -> str:
    how = f"was killed by signal {-rc}" if rc < 0 else f"exited with status {rc}"
    tail = [line for line in stderr_path.read_text(errors="replace").splitlines() if line.strip()][-1:]
    return f"{who} {how} near tick {tick}" + (f": {tail[0]}" if tail else "")


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(3)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


class _Progress:
    """Follows the plant's ``tick K N`` lines; a bar on a terminal, a line per quarter otherwise."""

    def __init__(self) -> None:
        self.tick = 0
        self.restarts = 0  #: 'restart K' lines: the plant asks for an fsw restart
        self._tty = sys.stderr.isatty()
        self._quarter = 0
        self._t0 = time.monotonic()

    def follow(self, stream) -> None:
        for line in stream:
            parts = line.split()
            if len(parts) == 3 and parts[0] == "tick":
                self.update(int(parts[1]), int(parts[2]))
            elif len(parts) == 2 and parts[0] == "restart":
                self.restarts += 1

    def update(self, k: int, n: int) -> None:
        self.tick = k
        frac = k / max(1, n)
        wall = time.monotonic() - self._t0
        if self._tty:
            bar = "#" * int(30 * frac)
            print(f"\r  [{bar:<30}] {k / 1000:6.1f}/{n / 1000:.1f} s sim, {wall:5.1f} s wall",
                  end="", file=sys.stderr, flush=True)
        elif int(frac * 4) > self._quarter:
            self._quarter = int(frac * 4)
            print(f"  {self._quarter * 25}%: {k / 1000:.1f} s sim, {wall:.1f} s wall", file=sys.stderr, flush=True)

    def done(self) -> None:
        if self._tty:
            print(file=sys.stderr)


def _start_remote_server(out: Path):
    """A python-can-remote server on 127.0.0.1 over a virtual bus, for this run only."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = open(out / "can_remote.stderr", "w")
    server = subprocess.Popen([sys.executable, "-m", "can_remote", "-i", "virtual", "-c", f"hil{port}",
                               "-H", "127.0.0.1", "-p", str(port)], stdout=log, stderr=log, env=_child_env())
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            return server, f"ws://127.0.0.1:{port}/"
        except OSError:
            if server.poll() is not None:
                break
            time.sleep(0.1)
    _stop(server)
    raise UsageError("could not start the python-can-remote server on 127.0.0.1 (see can_remote.stderr)")


# -- one process ---------------------------------------------------------------------------

def _run_single_process(sc, spec, args, out: Path) -> str | None:
    import can

    from fsw import main as fsw_main
    from fsw.node import FswNode
    from plant_sim import main as plant_main
    from plant_sim.node import PlantNode

    fsw_module = apps.get(sc.app).fsw
    table = fsw_module.new_param_table()
    table.update(sc.fsw_params)
    tlm_args = type("A", (), {"mavlink": args.mavlink, "mavlink_fd": None, "tlog": str(out / "telemetry.tlog"),
                              "mode": "lockstep", "mavlink_key": args.mavlink_key,
                              "mavlink_unsigned_reads": args.mavlink_unsigned_reads})
    holder = {}
    try:
        tlm = fsw_main._telemetry(tlm_args, fsw_module, table, lambda: max(0, holder["app"].tick))
    except (ValueError, OSError) as exc:
        raise UsageError(f"--mavlink {args.mavlink}: {exc}") from None
    app, fsw_codec = fsw_main.build(sc.app, table, tlm, coefficients.module_for(sc.app, sc.fsw_params))
    holder["app"] = app
    fsw_bus, plant_bus = open_bus(spec), open_bus(spec)
    t0 = time.monotonic()
    with open(out / "timeseries.csv", "w") as csv_file:
        model, plant_codec = plant_main.build(sc.app, sc.plant, csv_file)
        can_log = open_can_log(_can_log_path(args, out))
        plant = PlantNode(model, plant_codec, plant_bus, plant_main.BASE_PERIOD_S, can_log,
                          flush=plant_main.logs_flusher(csv_file, can_log))
        fsw = FswNode(app, fsw_codec, fsw_bus, flush=tlm.flush if tlm is not None else None)
        progress = _Progress()
        failure = None
        try:
            fsw.announce()
            _drain(plant_bus, plant.handle)
            loop_t0 = time.perf_counter()
            for k in range(model.n_ticks):
                plant.begin_tick(k)
                _drain(fsw_bus, fsw.handle)
                _drain(plant_bus, plant.handle)
                if plant.acked != k:
                    failure = f"flight software did not acknowledge tick {k}"
                    break
                last = plant.finish_tick(k)
                plant.loop_s = time.perf_counter() - loop_t0
                if k % 1000 == 0:
                    progress.update(k, model.n_ticks)
                if last:
                    break
        except KeyboardInterrupt:
            failure = "interrupted"
        finally:
            progress.done()
            can_log.stop()
            fsw_bus.shutdown()
            plant_bus.shutdown()
            if tlm is not None:
                tlm.close()
            wall = time.monotonic() - t0
            (out / "plant_stats.json").write_text(json.dumps(
                plant_main.stats(plant, model, plant_codec, wall, failure, sc.plant), indent=1))
            (out / "fsw_stats.json").write_text(json.dumps(
                fsw_main.stats(fsw, app, fsw_codec, wall, failure, tlm), indent=1))
    return failure


def _drain(bus, handle) -> None:
    while (msg := bus.recv(0.0)) is not None:
        handle(msg)


# -- results -------------------------------------------------------------------------------

def _check_deadline_criterion(sc) -> None:
    """``max_deadline_miss_fraction`` is a fraction in [0, 1] or, like the other criteria, a
    range ``[lo, hi]`` of them: anything else is a usage error before anything starts."""
    want = sc.criteria.get("max_deadline_miss_fraction")
    if want is None:
        return
    values = want if isinstance(want, list) and len(want) == 2 else [want]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1 for v in values) \
            or values[0] > values[-1]:
        raise UsageError(f"scenario {sc.name}: max_deadline_miss_fraction = {want!r}: a fraction 0-1 "
                         f"or a range [lo, hi] of them")


def _report(sc, out: Path, transport: str, mode: str, wall: float, failure: str | None, plots: bool,
            before: set[str] = frozenset(), can_log: Path | None = None) -> int:
    plant_stats = _read_json(out / "plant_stats.json")
    fsw_stats = _read_json(out / "fsw_stats.json")
    summary = {"scenario": sc.name, "description": sc.description, "transport": transport, "mode": mode,
               "completed": bool(plant_stats.get("completed")) and failure is None,
               "failure": failure, "wall_time_s": round(wall, 3),
               "can_log": can_log_entry(out, can_log or out / DEFAULT_CAN_LOG)}
    settings = sc.all_settings()
    row = apps.get(sc.app)
    ts = None
    csv_path = out / "timeseries.csv"
    if csv_path.exists() and csv_path.stat().st_size > 0:
        try:
            ts = load_timeseries(csv_path)
        except ValueError:
            ts = None
    if ts is not None and len(ts["t_s"]) > 1:
        summary.update(row.metrics(ts, settings, fsw_stats))
    p, f = plant_stats.get, fsw_stats.get
    # a counter a side did not report (its stats file is missing) is null, never a clean 0
    summary.update({
        "ticks": p("ticks"),
        "frames_lost": sum_counters(p("frames_lost"), f("frames_lost")),
        "integrity_errors": sum_counters(p("crc_errors"), p("malformed"), f("crc_errors"), f("malformed")),
        "duplicates": sum_counters(p("duplicates"), f("duplicates")),
        "out_of_order": sum_counters(p("out_of_order"), f("out_of_order")),
        "tick_gaps": f("tick_gaps"),
        # the two kinds apart, and their sum (a late cycle whose group overran counts in both)
        "rate_group_overruns": f("deadline_misses"), "cycle_overruns": f("realtime_overruns"),
        "deadline_misses": sum_counters(f("deadline_misses"), f("realtime_overruns")),
        "ack_misses": p("ack_misses"),
        "ticks_per_s": p("ticks_per_s"),
        "faults_injected": p("faults_injected"),
        "wire": {"plant": {k: p(k) for k in ("frames_lost", "crc_errors", "malformed", "duplicates", "out_of_order",
                                             "stale_acks", "ack_corrupt", "tick_resends", "bus_tx_overruns")},
                 "fsw": {k: f(k) for k in ("frames_lost", "crc_errors", "malformed", "duplicates", "out_of_order",
                                           "tick_gaps",
                                           "tick_corrupt", "tick_repeats", "bus_tx_overruns")}},
        "telemetry": f("telemetry"),
        "digest_fsw": (f("digest") or {}).get("sha256"),
        "digest_plant": (p("digest") or {}).get("sha256"),
        "fsw_mode_changes": (f("app") or {}).get("mode_changes"),
        "fsw_events": (f("app") or {}).get("events", [])[:20],
        "fsw_jitter_us": f("jitter_us"),
        "fsw_rate_groups": f("rate_groups"),
        "peak_rss_kib": {"plant": p("peak_rss_kib"), "fsw": f("peak_rss_kib")},
    })
    if summary.get("sim_time_s") and wall > 0:
        summary["realtime_factor"] = round(summary["sim_time_s"] / wall, 2)
    summary["document"] = sc.document
    summary["settings"] = settings
    summary["deadline_miss_fraction"] = miss_fraction(summary["deadline_misses"], f("ticks"))
    criteria = scenario_criteria(summary, sc.criteria)
    if mode == "lockstep":
        criteria["wire_clean"] = wire_criterion(summary)
    summary["criteria"] = criteria
    summary["criteria_passed"] = summary["completed"] and all(c["ok"] for c in criteria.values())
    summary["plot_problems"] = _plots(row, ts, settings, out, sc.name) if plots else []
    summary["files"] = sorted({q.name for q in out.iterdir() if q.is_file()} - set(before) | {"summary.json"})
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    _print_summary(summary, out, row.headline)
    if failure or not summary["completed"]:
        return EXIT_PROCESS
    return 0 if summary["criteria_passed"] else EXIT_CRITERIA


def _plots(row, ts, settings, out: Path, title: str) -> list[str]:
    """Draw the app's plots; every warning a plot raised and any failure, as one line each
    (a plot that could not be drawn is never silently replaced)."""
    import warnings

    if ts is None or len(ts["t_s"]) < 2:
        return ["no time series to plot"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            row.plots(ts, settings, out, title)
            failed = []
        except Exception as exc:  # a broken plot must not lose the run's summary
            failed = [f"plots failed: {type(exc).__name__}: {exc}"]
    return [f"{w.category.__name__}: {w.message}" for w in caught
            if not issubclass(w.category, DeprecationWarning)] + failed


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def _print_summary(s: dict, out: Path, headline) -> None:
    if s.get("failure"):
        _say(f"  RUN FAILED: {s['failure']}")
    if "sim_time_s" in s:
        _say(f"  {s['sim_time_s']:.2f} s simulated in {s['wall_time_s']:.2f} s wall "
             f"({s.get('realtime_factor', 0):g}x real time) over {s['transport']}")
        for line in headline(s):
            _say(f"  {line}")
    _say(f"  frames lost {_n(s['frames_lost'])}, integrity errors {_n(s['integrity_errors'])}, "
         f"duplicates {_n(s['duplicates'])}, tick gaps {_n(s['tick_gaps'])}, "
         f"deadline misses {_n(s['deadline_misses'])}")
    line = _errors_line(s)
    if line:
        _say(f"  {line}")
    for problem in s.get("plot_problems", []):
        _say(f"  plot: {problem}")
    for key, c in s["criteria"].items():
        verdict = c["note"] if c.get("judged") is False else ("ok" if c["ok"] else "FAILED")
        _say(f"  criterion {key} = {c['required']}: {verdict} (actual {c['actual']})")
    _say(f"  {'PASSED' if s['criteria_passed'] else 'NOT PASSED'}; results in {out}/")


def _n(value) -> str:
    return "unknown (not reported)" if value is None else str(value)


def _errors_line(s: dict) -> str | None:
    """One line with every non-zero telemetry and bus error counter of the run, or None."""
    tlm = s.get("telemetry") or {}
    parts = [f"telemetry {key.replace('_', ' ')} {tlm[key]}"
             for key in ("tx_errors", "rx_bad", "rx_errors", "rx_refused", "rx_own_system_id",
                         "rx_unread_bytes", "handler_errors", "tlog_errors")
             if tlm.get(key)]
    if tlm.get("last_handler_error"):
        parts.append(f"last handler error: {tlm['last_handler_error']}")
    for side in ("plant", "fsw"):
        w = s["wire"][side]
        for key in ("bus_tx_overruns", "tick_corrupt", "ack_corrupt", "tick_resends", "tick_repeats"):
            if w.get(key):
                parts.append(f"{side} {key.replace('_', ' ')} {w[key]}")
    return ("counters: " + ", ".join(parts)) if parts else None


def _say(text: str) -> None:
    print(text, flush=True)
