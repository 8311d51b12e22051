"""Benchmark of the bench: prints figures, asserts nothing. ``python bench/bench_bench.py``.

1. The roll law's step cost (RollSwitchingLaw.step, and the whole 1 kHz control group).
2. Lockstep ticks per second of a two-process run against the same transport's bare echo
   rate, measured side by side in this run (localbus, and python-can-remote on 127.0.0.1).
3. Realtime mode: jitter p50/p99 of the flight software's 1 kHz cycle and deadline misses.
4. Peak resident memory of each process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from echo import echo_rate  # noqa: E402

from fsw.apps.rv_roll.app import RvRollApp, new_param_table  # noqa: E402
from fsw.apps.rv_roll.switching import RATE_Q, RollSwitchingConfig, RollSwitchingLaw  # noqa: E402


def law_cost() -> None:
    law = RollSwitchingLaw(RollSwitchingConfig(dead_ticks=30))
    rates = [RATE_Q.from_float(x) for x in (18.0, 26.0, 21.0, 19.0, 7.0, 14.0)] * 1000
    n = len(rates)
    box = [0]

    def step() -> None:
        i = box[0]
        law.step(rates[i])
        box[0] = i + 1 if i + 1 < n else 0

    reps = 200_000
    base = min(timeit.repeat(lambda: box.__setitem__(0, (box[0] + 1) % n), number=reps, repeat=5)) / reps
    per = min(timeit.repeat(step, number=reps, repeat=5)) / reps
    print(f"roll law step (30-tick dead-time line): {per * 1e6:.3f} us per call "
          f"({(per - base) * 1e6:.3f} us above the loop harness)")
    app = RvRollApp(new_param_table())
    app.on_input("RATE_SENSOR", {"ROLL_RATE": 2560, "STATUS": 1})
    control = app.executive.groups[0].task
    k = [0]

    def group() -> None:
        app.rate_in.arrived()
        control(k[0])
        k[0] += 1

    per_group = min(timeit.repeat(group, number=50_000, repeat=5)) / 50_000
    print(f"1 kHz control group (health, failsafe logic, law, roll angle): {per_group * 1e6:.2f} us")


def run(args: list[str]) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q", "--out", tmp,
               "--mavlink", "none", "--no-plots", *args]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if proc.returncode not in (0, 1):
            raise SystemExit(f"run failed: {proc.stdout}{proc.stderr}")
        return json.loads((Path(tmp) / "summary.json").read_text())


def lockstep_vs_echo(spec_for_echo: str, run_can: str, label: str, server=None) -> None:
    echo = echo_rate(spec_for_echo, 5000)
    s = run(["--can", run_can, "--duration", "10"])
    tps = s["ticks_per_s"]
    print(f"{label}: lockstep {tps:.0f} ticks/s = {tps / 1000:.2f}x real time at 1 kHz; bare echo "
          f"{echo:.0f} round trips/s; lockstep/echo = {tps / echo:.2f}")
    print(f"  peak RSS: plant {s['peak_rss_kib']['plant'] / 1024:.1f} MiB, fsw {s['peak_rss_kib']['fsw'] / 1024:.1f} MiB")


def remote_server():
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-m", "can_remote", "-i", "virtual", "-c", "bench",
                             "-H", "127.0.0.1", "-p", str(port)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    for _ in range(100):
        try:
            socket.create_connection(("127.0.0.1", port), 0.2).close()
            break
        except OSError:
            time.sleep(0.1)
    return proc, f"remote:ws://127.0.0.1:{port}/"


def main() -> None:
    law_cost()
    lockstep_vs_echo("localbus:bench-echo", "localbus:bench-run", "localbus (Unix datagrams)")
    proc, spec = remote_server()
    try:
        lockstep_vs_echo(spec, spec, "python-can-remote (websocket relay on 127.0.0.1)")
    finally:
        proc.terminate()
        proc.wait(5)
    s = run(["--mode", "realtime", "--duration", "5"])
    j = s["fsw_jitter_us"]
    print(f"realtime 1 kHz, 5 s: fsw cycle lateness p50 {j['p50']} us, p99 {j['p99']} us, max {j['max']} us; "
          f"deadline misses {s['deadline_misses']} of {j['cycles']} cycles; plant ack misses {s['ack_misses']}")


if __name__ == "__main__":
    main()
