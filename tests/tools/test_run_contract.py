"""``hil run``'s contract with its user: usage errors, the run directory, stopping and killing.

README "hil run exit status": 2 = usage error, one line, no traceback, and (issue 9) before any
process starts. A run starts in an empty directory (or ``--force`` deletes the earlier run's
files). A run stopped by SIGTERM still writes every side's counters; a side that wrote none is
reported as null, never as a clean 0. A SIGKILLed run keeps its logs up to 100 ms of simulated
time before the kill.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tools import cli, scenario
from tools.summary import sum_counters, wire_criterion

from tests.tools.test_run_bench import ROOT, _env, _procs_mentioning, summary


def _hil(args: list[str], **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "tools.cli", *args], cwd=ROOT, env=_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _wait_rows(out: Path, proc: subprocess.Popen, rows: int, limit_s: float = 60) -> None:
    csv = out / "timeseries.csv"
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline and proc.poll() is None:
        if csv.exists() and csv.read_bytes().count(b"\n") > rows:
            return
        time.sleep(0.05)
    pytest.fail(f"run did not get to {rows} rows")


# -- usage errors: one line, exit 2, nothing started -----------------------------------------------

@pytest.mark.parametrize("extra", [
    ["--out", "/dev/null"],                       # exists, not a directory
    ["--out", "/proc/hil-cannot-be-made"],        # cannot be created, even by root
    ["--out", "{tmp}/a-file/sub"],                # a parent is a file
    ["--mavlink", "bogus"],
    ["--mavlink", "udpout:127.0.0.1"],
    ["--mavlink", "udpout:127.0.0.1:99999"],
    ["--mavlink", "udpout:no-such-host.invalid:14550"],  # no name lookups: numeric or localhost
    ["--mavlink", "tcp:127.0.0.1:5760"],          # mavutil knows it, this link does not serve it
    ["--timeout", "0"],
    ["--timeout", "-1"],
    ["--timeout", "nan"],
    ["--timeout", "1e300"],
    ["--timeout", "1e-9"],                        # every run would end as "peer lost"
    ["--set", "control.switch_dead_time_s=0.0004"],  # less than one tick: would fly as 0
    ["--duration", "inf"],
    ["--duration", "0.001"],                      # one tick: too short to judge anything
    ["--set", "run.duration_s=0.0004"],           # the same through the scenario key
])
def test_usage_error_before_anything_starts(extra, tmp_path, capsys):
    (tmp_path / "a-file").write_text("x")
    extra = [e.replace("{tmp}", str(tmp_path)) for e in extra]
    out = tmp_path / "out"
    argv = ["run", "rv_roll_const_q", "--no-plots"]
    argv += [] if any("duration" in e for e in extra) else ["--duration", "0.2"]
    argv += [] if "--mavlink" in extra else ["--mavlink", "none"]
    argv += [] if "--out" in extra else ["--out", str(out)]
    rc = cli.main(argv + extra)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("hil: error:") and "Traceback" not in err, err
    assert not out.exists(), "a usage error must stop the run before its directory is made"


def test_udpin_address_in_use_is_a_usage_error(tmp_path, capsys):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(("127.0.0.1", 0))
        port = busy.getsockname()[1]
        rc = cli.main(["run", "rv_roll_const_q", "--duration", "0.2", "--out", str(tmp_path / "o"),
                       "--mavlink", f"udpin:127.0.0.1:{port}", "--no-plots"])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot listen there" in err and len(err.strip().splitlines()) == 1


# -- the run directory ---------------------------------------------------------------------------

def test_non_empty_out_refused_and_force_deletes_only_run_files(tmp_path, capsys):
    out = tmp_path / "run"
    # first run, with its plots: the files a later run must not mix with its own
    assert cli.main(["run", "rv_roll_const_q", "--duration", "0.3", "--out", str(out), "--mavlink", "none"]) == 0
    first = summary(out)
    pngs = [n for n in first["files"] if n.endswith(".png")]
    assert pngs and all((out / n).exists() for n in pngs)
    (out / "my_notes.txt").write_text("the user's own file")
    capsys.readouterr()
    # a second run into it is refused: one line, nothing touched
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    assert cli.main(["run", "rv_roll_const_q", "--duration", "0.2", "--out", str(out), "--mavlink", "none",
                     "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "not empty" in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
    # --force: the earlier run's files are gone (its plots too), the user's file stays
    assert cli.main(["run", "rv_roll_const_q", "--duration", "0.2", "--out", str(out), "--mavlink", "none",
                     "--no-plots", "--force"]) == 0
    assert not any((out / n).exists() for n in pngs), "an earlier run's plot survived --force"
    assert (out / "my_notes.txt").read_text() == "the user's own file"
    second = summary(out)
    assert "my_notes.txt" not in second["files"] and not any(n.endswith(".png") for n in second["files"])
    assert sorted(p.name for p in out.iterdir()) == sorted(second["files"] + ["my_notes.txt"])
    assert len((out / "timeseries.csv").read_text().splitlines()) == 1 + 200


def test_help_says_how_out_is_treated(capsys):
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--force" in text and "refused" in text


# -- stopping and killing ------------------------------------------------------------------------

def test_sigterm_to_hil_writes_every_counter(tmp_path):
    out = tmp_path / "term"
    proc = _hil(["run", "rv_roll_fig22", "--out", str(out), "--mavlink", "none", "--no-plots"],
                start_new_session=True)
    try:
        _wait_rows(out, proc, 1500)
        proc.send_signal(signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    assert proc.returncode == 3, stdout + stderr
    for side in ("plant", "fsw"):
        stats = json.loads((out / f"{side}_stats.json").read_text())
        assert stats["error"] == "terminated by SIGTERM"
        assert stats["ticks"] > 1000 and stats["digest"]["sha256"]
    s = summary(out)
    assert s["completed"] is False and s["failure"] == "interrupted"
    for key in ("frames_lost", "integrity_errors", "duplicates", "tick_gaps", "ticks", "deadline_misses"):
        assert s[key] is not None, key
    assert s["criteria"]["wire_clean"]["ok"]
    assert _procs_mentioning(str(out)) == []


def test_sigkilled_fsw_counters_are_null_not_zero(tmp_path):
    out = tmp_path / "kill"
    proc = _hil(["run", "rv_roll_fig22", "--out", str(out), "--mavlink", "none", "--no-plots"],
                start_new_session=True)
    try:
        _wait_rows(out, proc, 1500)
        [pid] = [pid for pid, cmd in _procs_mentioning(str(out)) if "-m fsw.main" in cmd]
        os.kill(pid, signal.SIGKILL)
        proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    assert not (out / "fsw_stats.json").exists()
    s = summary(out)
    assert s["completed"] is False
    # the fsw's counters are unknown: null, never a clean 0
    assert s["tick_gaps"] is None and s["frames_lost"] is None and s["integrity_errors"] is None
    assert s["digest_fsw"] is None and s["deadline_misses"] is None
    assert s["wire"]["plant"]["frames_lost"] is not None  # the plant's are known
    assert s["criteria"]["wire_clean"]["ok"] is False


def _last_csv_time(out: Path) -> float:
    lines = (out / "timeseries.csv").read_bytes().split(b"\n")[:-1]  # only complete lines
    return float(lines[-1].split(b",")[0])


def _last_can_log_time(out: Path) -> float:
    lines = (out / "can.log").read_bytes().split(b"\n")[:-1]
    return float(lines[-1].split(b")")[0].lstrip(b"("))


def _tlog_span_s(path: Path) -> float:
    """Sim time from the first to the last complete record of a lockstep .tlog (sim-time stamps)."""
    from pymavlink.dialects.v20 import common as mavlink2

    data = path.read_bytes()
    parser = mavlink2.MAVLink(None)
    i, stamps = 0, []
    while i + 8 + 12 <= len(data):
        stamp = int.from_bytes(data[i:i + 8], "big")
        length = data[i + 9] + 12 + (13 if data[i + 10] & 1 else 0)  # v2: header 10 + crc 2 (+ signature)
        if data[i + 8] != 0xFD or i + 8 + length > len(data):
            break
        parser.decode(bytearray(data[i + 8:i + 8 + length]))  # raises on a corrupt record
        stamps.append(stamp)
        i += 8 + length
    return (stamps[-1] - stamps[0]) / 1e6


def test_sigkilled_run_keeps_its_logs_up_to_100ms_before(tmp_path):
    # A live MAVLink listener is the independent clock: the newest ATTITUDE it received says how
    # far the fsw had got when everything was SIGKILLed at once (the plant is at most one tick
    # ahead of it). Each log on disk must reach that time less its 100 ms flush period
    # (before the fix: the truth log lagged by its 1 MiB buffer, ~7 s of data, and the tlog by
    # its 1 s wall-clock flush, ~5-8 s of lockstep time).
    from pymavlink.dialects.v20 import common as mavlink2

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.2)
    port = sock.getsockname()[1]
    parser = mavlink2.MAVLink(None)
    parser.robust_parsing = True
    out = tmp_path / "sigkill"
    proc = _hil(["run", "rv_roll_fig22", "--out", str(out), "--mavlink", f"udpout:127.0.0.1:{port}",
                 "--no-plots"], start_new_session=True)
    newest_ms = -1

    def take(data: bytes) -> None:
        nonlocal newest_ms
        for msg in parser.parse_buffer(data) or ():
            if msg.get_type() == "ATTITUDE":
                newest_ms = max(newest_ms, msg.time_boot_ms)

    try:
        deadline = time.monotonic() + 60
        while newest_ms < 4000 and time.monotonic() < deadline and proc.poll() is None:
            try:
                take(sock.recv(65535))
            except socket.timeout:
                pass
        assert newest_ms >= 4000, "the run did not get going"
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(10)
        sock.settimeout(0.0)
        while True:  # what was sent before the kill is still queued here
            try:
                take(sock.recv(65535))
            except BlockingIOError:
                break
    finally:
        sock.close()
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    t_kill = newest_ms / 1000.0
    margin = 0.1 + 0.02 + 0.005  # flush period, telemetry period (50 Hz), a few ticks
    assert _last_csv_time(out) >= t_kill - margin
    assert _last_can_log_time(out) >= t_kill - margin
    assert _tlog_span_s(out / "telemetry.tlog") >= t_kill - margin


# -- the summary's counter rules (unit) ------------------------------------------------------------

def test_sum_counters_is_null_when_a_side_is_missing():
    assert sum_counters(1, 2, 0) == 3
    assert sum_counters(0, None) is None


def test_wire_criterion():
    clean = {"frames_lost": 0, "integrity_errors": 0, "duplicates": 0, "out_of_order": 0, "tick_gaps": 0,
             "faults_injected": {"silenced": 0, "corrupted": 0, "dropped": 0}}
    assert wire_criterion(clean)["ok"]
    for key in ("frames_lost", "integrity_errors", "duplicates", "out_of_order", "tick_gaps"):
        assert not wire_criterion({**clean, key: 1})["ok"], key
        assert not wire_criterion({**clean, key: None})["ok"], key
    assert not wire_criterion({**clean, "faults_injected": None})["ok"]
    # with injected faults: exactly the corrupted frames as integrity errors, losses within
    # what was dropped or silenced
    faulty = {**clean, "faults_injected": {"silenced": 0, "corrupted": 40, "dropped": 10}}
    assert wire_criterion({**faulty, "integrity_errors": 40, "frames_lost": 10})["ok"]
    assert not wire_criterion({**faulty, "integrity_errors": 41, "frames_lost": 10})["ok"]
    assert not wire_criterion({**faulty, "integrity_errors": 40, "frames_lost": 11})["ok"]


# -- counters and swallowed problems reach the summary -------------------------------------------

def test_telemetry_and_bus_counters_reach_the_summary(tmp_path, capsys):
    from tests.tools.test_run_bench import free_udp_port

    out = tmp_path / "tlm"
    assert cli.main(["run", "rv_roll_const_q", "--duration", "0.3", "--out", str(out), "--no-plots",
                     "--mavlink", f"udpout:127.0.0.1:{free_udp_port()}"]) == 0
    s = summary(out)
    stats = json.loads((out / "fsw_stats.json").read_text())
    assert stats["telemetry"] == s["telemetry"]
    t = s["telemetry"]
    assert t["tx_packets"] > 0 and t["tlog_records"] == t["tx_packets"]
    for key in ("tx_errors", "rx_bad", "rx_errors", "handler_errors", "tlog_errors"):
        assert t[key] == 0, key
    assert s["wire"]["plant"]["bus_tx_overruns"] == 0 and s["wire"]["fsw"]["bus_tx_overruns"] == 0


def test_error_counters_give_one_summary_line():
    from tools import run_cmd

    quiet = {"telemetry": {"tx_errors": 0}, "wire": {"plant": {"bus_tx_overruns": 0}, "fsw": {}}}
    assert run_cmd._errors_line(quiet) is None
    noisy = {"telemetry": {"tx_errors": 3, "rx_bad": 1, "handler_errors": 2, "tlog_errors": 4,
                           "last_handler_error": "KeyError: 'x'"},
             "wire": {"plant": {"bus_tx_overruns": 7, "tick_resends": 1}, "fsw": {"tick_corrupt": 1}}}
    line = run_cmd._errors_line(noisy)
    assert "\n" not in line
    for needle in ("tx errors 3", "rx bad 1", "handler errors 2", "tlog errors 4", "KeyError: 'x'",
                   "plant bus tx overruns 7", "plant tick resends 1", "fsw tick corrupt 1"):
        assert needle in line, needle


def test_fsw_prints_one_line_for_its_error_counters():
    from fsw.main import error_counters_line

    assert error_counters_line({"telemetry": None, "bus_tx_overruns": 0}) is None
    line = error_counters_line({"telemetry": {"tx_errors": 2, "handler_errors": 1,
                                              "last_handler_error": "ValueError: v"}, "bus_tx_overruns": 5})
    assert "tx errors 2" in line and "ValueError: v" in line and "bus tx overruns 5" in line


def test_phase_plane_fallback_is_reported_not_silent(tmp_path, monkeypatch):
    # the rv_roll phase-plane overlay falling back to a copy of the plain path: before, silently
    import io

    from tools import apps, run_cmd
    from tools.inprocess import InProcessRun
    from tools.rv_roll import phase_plane
    from tools.summary import load_timeseries

    sc = scenario.load("rv_roll_const_q", {"run.duration_s": "0.3"})
    csv = io.StringIO()
    InProcessRun(sc, csv_file=csv).run()
    (tmp_path / "ts.csv").write_text(csv.getvalue())
    ts = load_timeseries(tmp_path / "ts.csv")

    def refuse(*args, **kwargs):
        raise ValueError("no isoclines for these parameters")

    monkeypatch.setattr(phase_plane, "plot_phase_plane", refuse)
    problems = run_cmd._plots(apps.get("rv_roll"), ts, sc.all_settings(), tmp_path, "t")
    assert any("phase_plane.png" in p and "no isoclines" in p for p in problems), problems
