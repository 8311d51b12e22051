"""MAVProxy (the real ground station, ArduPilot/MAVProxy 1.8.75) against a signed bench run.

Issue 14: "MAVProxy with its ``signing`` module and the same key can set a parameter", and
MAVProxy without it cannot. One two-process ``hil run --mavlink udpin:... --mavlink-key FILE``
(key from ``hil keygen --passphrase-stdin``) and three headless MAVProxy processes, all on
loopback (``--master=udpout:`` to the fsw's port):

- *keyed*: ``signing key PASSPHRASE`` (MAVProxy's ``sha256(passphrase)``), fetches the parameter
  list over the signed link and ``param set CTRL_PD 26``; the fsw must apply it (its
  "parameters applied" STATUSTEXT, the value read back by ``param fetch``, and
  ``fsw_stats.json``'s final parameter table); then ``signing setup OTHER`` (a signed
  SETUP_SIGNING) must be answered "SETUP_SIGNING ignored" and change no key;
- *keyless* (no signing) and *wrong key* (another passphrase): they cannot read the list (the
  vehicle handles nothing unsigned or wrongly signed), so they are given the parameter's name by
  ``param preload`` and then ``param set CTRL_PD 27``. MAVProxy must give up ("Failed to set")
  and the fsw must have received those PARAM_SETs (its tlog holds every packet received, before
  verification), refused them (``refused.unsigned`` / ``refused.bad_signature`` counted) and
  never answered a 27: the final value is still 26 and no PARAM_VALUE 27 left the fsw.

The run is long (``--duration``) and ended by SIGTERM once MAVProxy is done (``hil run`` then
stops both processes and writes its counters, as on Ctrl-C). Skipped when MAVProxy is not
installed (``scripts/setup.sh`` installs it headless: README, "MAVLink 2 signing").
"""

from __future__ import annotations

import importlib.util
import json
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from interfaces.mavlink import signing as sig
from interfaces.mavlink.tlog import read_tlog
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, free_udp_port
from tests.tools.test_run_bench import ROOT, _env

MAVPROXY = Path(sys.executable).parent / "mavproxy.py"
pytestmark = pytest.mark.skipif(importlib.util.find_spec("MAVProxy") is None or not MAVPROXY.exists(),
                                reason="MAVProxy is not installed (scripts/setup.sh installs it)")

PASSPHRASE = "hilbench-mavproxy-interop"
WRONG_PASSPHRASE = "not-the-vehicles-passphrase"
FSW_SYSTEM = 1
KEYED, KEYLESS, WRONG = 250, 251, 252
"""MAVProxy source system ids, to tell the three apart in the fsw's tlog."""


class MavProxy:
    """One headless MAVProxy process (``--non-interactive`` would not read stdin: commands go to
    its stdin; its stdout is collected line by line)."""

    def __init__(self, port: int, system: int, cmds: list[str]) -> None:
        argv = [sys.executable, str(MAVPROXY), f"--master=udpout:{LOOPBACK}:{port}", "--no-state",
                "--default-modules=signing,param", f"--source-system={system}", "--nowait"]
        for cmd in cmds:
            argv += ["--cmd", cmd]
        self.proc = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, bufsize=1)
        self.lines: queue.Queue[str] = queue.Queue()
        self.seen: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, cmd: str) -> None:
        self.proc.stdin.write(cmd + "\n")
        self.proc.stdin.flush()

    def wait_for(self, text: str, timeout: float) -> bool:
        """True once a line containing ``text`` was printed (now or before)."""
        end = time.monotonic() + timeout
        while True:
            if any(text in line for line in self.seen):
                return True
            remaining = end - time.monotonic()
            if remaining <= 0:
                return False
            try:
                self.seen.append(self.lines.get(timeout=min(remaining, 0.1)))
            except queue.Empty:
                pass

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.stdin.close()  # EOF on its input: MAVProxy stops
            try:
                self.proc.wait(5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    def output(self) -> str:
        self.wait_for("\0", 0)  # drain
        return "\n".join(self.seen)


def test_mavproxy_with_the_key_sets_a_parameter_and_without_it_cannot(tmp_path):
    key_file = tmp_path / "key"
    keygen = subprocess.run([sys.executable, "-m", "tools.cli", "keygen", str(key_file),
                             "--passphrase-stdin"], input=PASSPHRASE + "\n", cwd=ROOT, env=_env(),
                            capture_output=True, text=True, timeout=30)
    assert keygen.returncode == 0, keygen.stderr
    preload = tmp_path / "known.parm"
    preload.write_text("CTRL_PD 25\n")  # what an attacker may know: the name
    port = free_udp_port()
    out = tmp_path / "run"
    run = subprocess.Popen([sys.executable, "-m", "tools.cli", "run", "rv_roll_const_q",
                            "--duration", "300", "--out", str(out), "--no-plots",
                            "--mavlink", f"udpin:{LOOPBACK}:{port}", "--mavlink-key", str(key_file)],
                           cwd=ROOT, env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
    gcs = []
    try:
        keyed = MavProxy(port, KEYED, [f"signing key {PASSPHRASE}"])
        keyless = MavProxy(port, KEYLESS, [f"param preload {preload}"])
        wrong = MavProxy(port, WRONG, [f"signing key {WRONG_PASSPHRASE}", f"param preload {preload}"])
        gcs = [keyed, keyless, wrong]
        assert keyed.wait_for("Detected vehicle 1:1", 60), keyed.output()
        keyed.send("param fetch")
        assert keyed.wait_for("Received 8 parameters", 15), keyed.output()
        keyed.send("param set CTRL_PD 26")
        assert keyed.wait_for("AP: parameters applied: CTRL_PD", 10), keyed.output()
        keyed.send("param fetch CTRL_PD")
        assert keyed.wait_for("CTRL_PD = 26.0000000", 10), keyed.output()
        # MAVProxy's "signing setup" sends SETUP_SIGNING (signed: it holds the key now), which
        # the fsw answers and does not act on (the key comes only from the key file)
        keyed.send(f"signing setup {WRONG_PASSPHRASE}")
        assert keyed.wait_for("AP: SETUP_SIGNING ignored: key comes from key file", 10), keyed.output()
        keyed.send(f"signing key {PASSPHRASE}")  # "signing setup" also took the new key locally
        for attacker in (keyless, wrong):
            attacker.send("param set CTRL_PD 27")
        for attacker in (keyless, wrong):
            # MAVProxy's 3 tries 1 s apart, then it gives up
            assert attacker.wait_for("Failed to set CTRL_PD to 27 (no PARAM_VALUE received)", 15), \
                attacker.output()
        assert not any("Detected vehicle" in line for a in (keyless, wrong) for line in a.seen)
    finally:
        for g in gcs:
            g.stop()
        if run.poll() is None:
            run.send_signal(signal.SIGTERM)  # hil run: stop both processes, write the counters
        stdout, _ = run.communicate(timeout=60)
    stats = json.loads((out / "fsw_stats.json").read_text())
    assert stats["app"]["params"]["CTRL_PD"] == 26.0, stdout
    refused = stats["telemetry"]["refused"]
    assert refused["unsigned"] >= 3 and refused["bad_signature"] >= 3, refused
    sets = {KEYED: [], KEYLESS: [], WRONG: []}
    answers = []
    for _, msg in read_tlog(str(out / "telemetry.tlog")):
        kind, src = msg.get_type(), msg.get_srcSystem()
        if kind == "PARAM_SET" and src in sets:
            sets[src].append((msg.param_value, bool(msg.get_msgbuf()[2] & sig.IFLAG_SIGNED)))
        elif kind == "PARAM_VALUE" and src == FSW_SYSTEM and msg.param_id == "CTRL_PD":
            answers.append(msg.param_value)
    assert sets[KEYED] and all(value == 26.0 and signed for value, signed in sets[KEYED])
    # each attacker really sent its PARAM_SET 27 (three tries): unsigned, and signed by another key
    assert len(sets[KEYLESS]) >= 3 and all(v == 27.0 and not s for v, s in sets[KEYLESS])
    assert len(sets[WRONG]) >= 3 and all(v == 27.0 and s for v, s in sets[WRONG])
    assert 26.0 in answers and 27.0 not in answers

