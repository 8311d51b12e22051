"""Integration: ``hil run`` with the plant and the flight software as two processes over localbus.

DESIGN.md "A run" and "The wire" (lockstep, liveness, realtime, MAVLink 2). The six full-reentry
runs of Figures 22-27 are started once per module, two at a time in background threads, right
after the realtime test (which wants an idle machine); their assertions sit at the end of the file so that the shorter
tests run while the long ones compute.
"""

from __future__ import annotations

import concurrent.futures
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import can
import cantools
import pytest

from tools import cli

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "interfaces" / "can" / "rv_roll.dbc"
FIGS = (22, 23, 24, 25, 26, 27)
IX, RM = 0.225, 0.5  # Table I roll inertia (slug ft^2), nozzle moment arm (ft)

CONTRACT_KEYS = ("scenario", "completed", "criteria_passed", "sim_time_s", "wall_time_s",
                 "total_impulse_lbf_s", "impulse_min_lbf_s", "roll_rate_min_rad_s", "roll_rate_max_rad_s",
                 "valve_switches", "spun_up", "roll_reversal", "ticks", "frames_lost", "integrity_errors",
                 "deadline_misses", "transport")


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    for k in ("CAN_INTERFACE", "CAN_CHANNEL", "CAN_CONFIG"):
        env.pop(k, None)
    return env


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def hil_subprocess(args: list[str], timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=timeout)


def summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def read_csv(out: Path) -> tuple[list[str], list[list[str]]]:
    lines = (out / "timeseries.csv").read_text().splitlines()
    return lines[0].split(","), [ln.split(",") for ln in lines[1:]]


def _procs_mentioning(text: str) -> list[tuple[int, str]]:
    """(pid, command line) of every process whose command line contains ``text`` (/proc scan)."""
    found = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            cmd = Path(f"/proc/{entry}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if text in cmd:
            found.append((int(entry), cmd))
    return found


# -- the six figure runs, in the background ---------------------------------------------------

@pytest.fixture(scope="module")
def fig_runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("figs")
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=2)
    port = free_udp_port()  # nobody listens there: telemetry goes out, the .tlog records it

    def one(fig):
        out = base / f"fig{fig}"
        mav = f"udpout:127.0.0.1:{port}" if fig == 22 else "none"
        proc = hil_subprocess(["run", f"rv_roll_fig{fig}", "--out", str(out), "--mavlink", mav], timeout=240)
        return proc, out

    futures = {fig: pool.submit(one, fig) for fig in FIGS}
    yield futures
    pool.shutdown(wait=True, cancel_futures=True)


def fig(fig_runs, n) -> tuple[subprocess.CompletedProcess, Path, dict]:
    proc, out = fig_runs[n].result(timeout=300)
    assert (out / "summary.json").exists(), proc.stdout + proc.stderr
    return proc, out, summary(out)


# -- realtime with live MAVLink ----------------------------------------------------------------

def _realtime_run(out: Path, port: int, mavutil, timeout_s: float = 30.0):
    """One realtime run of const_q for 3 s while listening for its telemetry; (seen, summary)."""
    link = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}")
    proc = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--mode", "realtime",
                             "--duration", "3", "--out", str(out), "--no-plots",
                             "--mavlink", f"udpout:127.0.0.1:{port}"], cwd=ROOT, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    seen: dict[str, object] = {}
    try:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not {"HEARTBEAT", "ATTITUDE"} <= seen.keys():
            msg = link.recv_match(type=["HEARTBEAT", "ATTITUDE"], blocking=True, timeout=0.5)
            if msg is not None:
                seen.setdefault(msg.get_type(), msg)
        proc.communicate(timeout=60)
    finally:
        link.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    return seen, summary(out)


def test_realtime_with_live_mavlink(tmp_path):
    # Runs first, before the figure runs start. KNOWN FLAKY under load: with other busy
    # processes on this 2-core machine the realtime pair has ended by its own liveness watchdog
    # ("plant silent for 5 s" in fsw, or "flight software silent for 5 s" in the plant) although
    # nothing had died. The telemetry assertions hold on every attempt; completion gets one retry,
    # only for that watchdog failure, with a warning (see the report of the test session).
    import warnings

    from interfaces.mavlink import telemetry

    mavutil = telemetry.mavutil_v2() if hasattr(telemetry, "mavutil_v2") else __import__(
        "pymavlink.mavutil", fromlist=["mavutil"])
    seen, s = _realtime_run(tmp_path / "rt", free_udp_port(), mavutil)
    assert "HEARTBEAT" in seen and "ATTITUDE" in seen, (seen, s.get("failure"))
    assert seen["HEARTBEAT"].autopilot == mavutil.mavlink.MAV_AUTOPILOT_GENERIC
    # ATTITUDE.rollspeed carries the measured roll rate: near p0 = 18.8 rad/s in the band
    assert 5.0 < seen["ATTITUDE"].rollspeed < 40.0
    if not s["completed"] and "silent for" in (s.get("failure") or ""):
        warnings.warn(f"realtime run ended by its watchdog under load, retrying once: {s['failure']}")
        seen, s = _realtime_run(tmp_path / "rt2", free_udp_port(), mavutil)
        assert "HEARTBEAT" in seen and "ATTITUDE" in seen
    assert s["completed"] and s["mode"] == "realtime", s.get("failure")
    assert "wire_clean" not in s["criteria"]  # a lossy realtime bus is exempt
    j = s["fsw_jitter_us"]
    assert j is not None and "p50" in j and "p99" in j and j["p50"] <= j["p99"]


def test_figure_runs_started(fig_runs):
    # starts the six background runs (after the realtime test, which wants an idle machine:
    # see test_realtime_with_live_mavlink); the rest of the module overlaps with them
    assert sorted(fig_runs) == list(FIGS)


# -- bad input: exit 2, one line on stderr ------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["run", "no_such_scenario"],
    ["run", "rv_roll_const_q", "--set", "vehicle.nope=1"],
    ["run", "rv_roll_const_q", "--set", "vehicle.y0_ft=abc"],
    ["run", "rv_roll_const_q", "--set", "vehicle.alpha_t_rad=5"],
    ["run", "rv_roll_const_q", "--set", "control.pd=10"],
    ["run", "rv_roll_const_q", "--set", "novalue"],
    ["run", "rv_roll_const_q", "--can", "bogus:x"],
    ["run", "rv_roll_const_q", "--can", "udp_multicast:1.2.3.4"],
    ["run", "rv_roll_const_q", "--can", "localbus:bad name"],
    ["run", "rv_roll_const_q", "--duration", "-1"],
    ["run", "rv_roll_const_q", "--duration", "0"],
    ["run", "rv_roll_const_q", "--mode", "fast"],
    ["nosuchverb"],
])
def test_bad_input_is_one_line_exit_2(argv, capsys, tmp_path):
    out = tmp_path / "out"
    rc = cli.main([*argv, "--out", str(out), "--mavlink", "none"] if argv[0] == "run" else argv)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2
    assert len(lines) == 1 and lines[0].startswith("hil: error:"), err
    assert "Traceback" not in err


def test_bad_input_messages_say_what_is_wrong(capsys, tmp_path):
    cases = {("--set", "control.pd=10"): "pa < pb < pc < pd",
             ("--set", "vehicle.alpha_t_rad=5"): "out of range",
             ("--set", "vehicle.nope=1"): "unknown key",
             ("--can", "bogus:x"): "unknown CAN interface"}
    for extra, needle in cases.items():
        assert cli.main(["run", "rv_roll_const_q", *extra, "--out", str(tmp_path), "--mavlink", "none"]) == 2
        assert needle in capsys.readouterr().err


# -- lockstep is bit-exact -------------------------------------------------------------------

def test_lockstep_bit_exact_two_runs_and_virtual(tmp_path, capsys):
    # the plant owns time and timing never changes what fsw computes: identical bytes twice over
    # localbus (two processes), and the same bytes from the single-process virtual bus
    outs = []
    for i, can_spec in enumerate([None, None, "virtual"]):
        out = tmp_path / f"r{i}"
        argv = ["run", "rv_roll_const_q", "--duration", "3", "--out", str(out), "--mavlink", "none", "--no-plots"]
        if can_spec:
            argv += ["--can", can_spec]
        assert cli.main(argv) == 0, capsys.readouterr()
        outs.append(out)
    a, b, v = ((o / "timeseries.csv").read_bytes() for o in outs)
    assert len(a.splitlines()) == 3001
    assert a == b
    assert a == v
    # the digests of full-precision state agree too, and every lockstep run has a clean wire
    assert len({(summary(o)["digest_fsw"], summary(o)["digest_plant"]) for o in outs}) == 1
    assert all(summary(o)["criteria"]["wire_clean"]["ok"] for o in outs)
    assert "two processes" in summary(outs[0])["transport"]
    assert "single process" in summary(outs[2])["transport"]
    # the run did switch the valve (an all-zero log would be trivially identical)
    assert summary(outs[0])["valve_switches"] > 0


# -- faults ----------------------------------------------------------------------------------

def _const_q(tmp_path, name, *sets, duration="2"):
    out = tmp_path / name
    argv = ["run", "rv_roll_const_q", "--duration", duration, "--out", str(out), "--mavlink", "none", "--no-plots"]
    for s in sets:
        argv += ["--set", s]
    rc = cli.main(argv)
    return rc, out, summary(out)


def test_corrupt_frames_counted_and_criteria_still_evaluated(tmp_path, capsys):
    rc, out, s = _const_q(tmp_path, "corrupt", "fault.corrupt_every=50")
    assert s["completed"] and rc in (0, 1)
    assert s["faults_injected"]["corrupted"] == 2000 // 50
    # every corrupted RATE_SENSOR frame is caught by fsw's E2E check and counted
    assert s["integrity_errors"] == s["faults_injected"]["corrupted"] > 0
    assert "completed" in s["criteria"] and isinstance(s["criteria_passed"], bool)
    # a corrupt frame puts the app into FAILSAFE for that tick (visible in the log and events)
    assert s["failsafe_ticks"] > 0
    # counted once, as integrity errors, not also as lost frames; the wire criterion checks
    # that the wire showed exactly the injected faults
    assert s["frames_lost"] == 0
    assert s["criteria"]["wire_clean"]["ok"]
    assert s["criteria"]["wire_clean"]["required"]["integrity_errors"] == 40


def test_dropped_frames_counted_as_lost(tmp_path, capsys):
    rc, out, s = _const_q(tmp_path, "drop", "fault.drop_every=37")
    assert s["completed"]
    assert s["faults_injected"]["dropped"] == 2000 // 37
    # the alive counter still advanced at the sender, so each drop is a one-frame gap
    assert s["frames_lost"] == s["faults_injected"]["dropped"] > 0
    assert s["integrity_errors"] == 0
    assert s["criteria"]["wire_clean"]["ok"]


def test_sensor_silence_failsafe_and_recovery(tmp_path, capsys):
    # thrusters busy: the aerodynamic torque N_th y0 |alpha_t| = 36.6 ft lb at q' = 60e3 beats
    # L_u = 2 rm F0 = 10 ft lb, so once p reaches pd the valve stays on (u = -1)
    rc, out, s = _const_q(tmp_path, "silence", "vehicle.alpha_t_rad=-0.05", "vehicle.y0_ft=0.01",
                          "fault.silence_from_s=1.0", "fault.silence_for_s=0.5")
    assert s["completed"]
    head, rows = read_csv(out)
    iu, im = head.index("u_cmd"), head.index("mode")
    u = [int(r[iu]) for r in rows]
    mode = [int(r[im]) for r in rows]
    start, end, deadline = 1000, 1500, 5  # ticks: 1.0 s, 1.5 s, control.rate_deadline_s = 5 ms
    assert u[start - 1] != 0 and mode[start - 1] == 1, "the valve must be firing when the silence starts"
    # within the deadline the last good sample is still used; the newest frame is from tick
    # start - 1, so tick start - 1 + deadline is the last healthy tick
    assert u[start - 1 + deadline] != 0 and mode[start - 1 + deadline] == 1
    # from silence start + deadline + 1 to the end of the window: valve off, FAILSAFE
    for k in range(start + deadline, end):
        assert u[k] == 0 and mode[k] == 2, f"tick {k}: u={u[k]} mode={mode[k]}"
    # control resumes on the first frame after the window
    assert mode[end] == 1 and all(m == 1 for m in mode[end:])
    assert any(x != 0 for x in u[end:])
    assert s["failsafe_ticks"] == end - (start + deadline)
    texts = [e["text"] for e in s["fsw_events"]]
    assert any(t.startswith("FAILSAFE") for t in texts) and texts[-1].startswith("ACTIVE")


# -- killing a process mid-run ---------------------------------------------------------------

@pytest.mark.parametrize("victim", ["plant_sim.main", "fsw.main"])
def test_killed_process_ends_the_run(victim, tmp_path):
    out = tmp_path / "kill"
    proc = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_fig22", "--out", str(out),
                             "--mavlink", "none", "--no-plots"], cwd=ROOT, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        csv = out / "timeseries.csv"
        deadline = time.monotonic() + 60
        lines = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if csv.exists():
                with open(csv, "rb") as fh:
                    lines = fh.read().count(b"\n")
                if lines > 2000:
                    break
            time.sleep(0.05)
        assert lines > 2000 and proc.poll() is None, "run did not get going"
        targets = [pid for pid, cmd in _procs_mentioning(str(out)) if f"-m {victim}" in cmd]
        assert len(targets) == 1, _procs_mentioning(str(out))
        os.kill(targets[0], signal.SIGKILL)
        try:
            stdout, stderr = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            pytest.fail("hil did not exit within 10 s of a child being killed")
        assert proc.returncode not in (0, None)
        who = "plant" if victim == "plant_sim.main" else "flight software"
        text = stdout + stderr
        assert who in text and ("killed" in text or "signal" in text), text
        # no orphans: nothing that mentions the run's directory survives
        end = time.monotonic() + 5
        while _procs_mentioning(str(out)) and time.monotonic() < end:
            time.sleep(0.05)
        assert _procs_mentioning(str(out)) == []
        assert summary(out)["completed"] is False
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)


# -- Figures 22-27 -----------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("n", [22, 23, 25, 26])
def test_fig_satisfactory_runs(fig_runs, n):
    proc, out, s = fig(fig_runs, n)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert s["criteria_passed"] and s["completed"]
    assert s["in_band"] and not s["roll_reversal"] and not s["spun_up"]


@pytest.mark.slow
def test_fig24_spins_up(fig_runs):
    # 2 rm F0 = 10 lb ft is below the 16 needed at peak q': the vehicle spins up
    proc, out, s = fig(fig_runs, 24)
    assert s["completed"] and s["spun_up"] and s["criteria_passed"]


@pytest.mark.slow
def test_fig27_undesirable_limit_cycle(fig_runs):
    # F0 = 100 lb: thrust lag carries p through the band; wrong-way firings, impulse >> minimum
    proc, out, s = fig(fig_runs, 27)
    assert s["completed"] and s["wrong_way"] and s["impulse_ratio"] >= 4
    assert s["criteria_passed"]


@pytest.mark.slow
@pytest.mark.parametrize("n,doc", [(22, 48.0), (23, 204.0), (26, 44.0)])
def test_fig_impulse_of_the_documents_size(fig_runs, n, doc):
    # within 35 % of the document's figure: our q' profile integral is 10 % above the
    # document's Gaussian fit, and our runs start at p0 = 18.8 rad/s inside the band rather
    # than at the document's initial rate (see plant_sim/entry_trajectory and the README)
    _, _, s = fig(fig_runs, n)
    assert abs(s["total_impulse_lbf_s"] - doc) <= 0.35 * doc, s["total_impulse_lbf_s"]
    # eq 23: the impulse cannot be below the minimum over this q' history, less what the
    # band absorbs (Ix |p_end - p0| / rm of angular momentum), less 1 lb s for rounding
    p0 = s["settings"]["vehicle.p0_rad_s"]
    slack = IX * abs(s["roll_rate_final_rad_s"] - p0) / RM
    assert s["total_impulse_lbf_s"] >= s["impulse_min_lbf_s"] - slack - 1.0


@pytest.mark.slow
@pytest.mark.parametrize("n", FIGS)
def test_fig_outputs_contract(fig_runs, n):
    _, out, s = fig(fig_runs, n)
    missing = [k for k in CONTRACT_KEYS if k not in s]
    assert not missing
    assert s["scenario"] == f"rv_roll_fig{n}"
    assert s["ticks"] == round(s["sim_time_s"] * 1000)
    assert s["sim_time_s"] == pytest.approx(47.41, abs=0.5)  # reentry to ground impact
    assert s["frames_lost"] == 0 and s["integrity_errors"] == 0
    head, rows = read_csv(out)
    for col in ("t_s", "p_rad_s", "u", "thrust_lbf", "q_psf"):
        assert col in head
    assert len(rows) == s["ticks"]
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert pngs and all((out / p).stat().st_size > 1000 for p in pngs)
    # issue 3: the run's own (p, f) over the eq-38 isoclines and the analytic cycle (at peak q')
    assert {"roll_rate.png", "thrust.png", "phase_plane.png", "phase_plane_full.png", "pitch.png"} <= set(pngs)


@pytest.mark.slow
def test_fig22_can_log_decodes(fig_runs):
    _, out, s = fig(fig_runs, 22)
    db = cantools.database.load_file(str(DBC))
    ids = {m.frame_id for m in db.messages}
    n = 0
    names = set()
    for msg in can.LogReader(str(out / "can.log")):
        assert msg.arbitration_id in ids, hex(msg.arbitration_id)
        db.decode_message(msg.arbitration_id, bytes(msg.data))
        names.add(db.get_message_by_frame_id(msg.arbitration_id).name)
        n += 1
    assert names == {"VALVE_CMD", "FSW_ACK", "TICK", "RATE_SENSOR", "THRUST_AIR"}
    # per tick: RATE_SENSOR, TICK, VALVE_CMD, FSW_ACK, plus THRUST_AIR every 10th tick
    assert n >= 4 * s["ticks"] + s["ticks"] // 10


@pytest.mark.slow
def test_fig22_tlog_opens_with_pymavlink(fig_runs):
    from interfaces.mavlink.tlog import read_tlog

    _, out, s = fig(fig_runs, 22)
    msgs = read_tlog(str(out / "telemetry.tlog"))
    types = {m.get_type() for _, m in msgs}
    assert {"HEARTBEAT", "ATTITUDE", "NAMED_VALUE_FLOAT"} <= types
    beats = sum(1 for _, m in msgs if m.get_type() == "HEARTBEAT")
    assert abs(beats - s["sim_time_s"]) <= 2  # 1 Hz HEARTBEAT over the simulated time
