"""Bit-exact lockstep, checked by digests of full-precision state (interfaces.can.digest).

README "The bench protocol": lockstep is bit-exact. Issue 9: compare runs by a digest of
full-precision state, not by the 6-9 digit CSV, for every app and a whole scenario of each:
two processes over localbus, ``--can virtual`` (one process) and ``tools.inprocess`` (no bus)
must give the same ``digest_fsw`` and ``digest_plant``; a change of one parameter by one ulp
must change them.
"""

from __future__ import annotations

import concurrent.futures
import math

import pytest

from interfaces.can.digest import RunDigest
from tools import scenario
from tools.inprocess import InProcessRun

from tests.tools.test_run_bench import hil_subprocess, summary

#: one whole scenario of each app (rollout_normal runs until the aircraft has stopped; the
#: seed 003 one with its IMU silence, FAILSAFE and recovery)
WHOLE = ("rv_roll_const_q", "rollout_normal", "spin_2hz", "mrv_imu_loss")


@pytest.fixture(scope="module")
def bus_runs(tmp_path_factory):
    """Each whole scenario over localbus (two processes) and --can virtual, two at a time."""
    base = tmp_path_factory.mktemp("digest")

    def one(name, can):
        out = base / f"{name}-{can or 'localbus'}"
        argv = ["run", name, "--out", str(out), "--mavlink", "none", "--no-plots"]
        proc = hil_subprocess(argv + (["--can", can] if can else []), timeout=240)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return summary(out)

    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        futures = {(n, c): pool.submit(one, n, c) for n in WHOLE for c in (None, "virtual")}
        yield {key: f.result(timeout=300) for key, f in futures.items()}


@pytest.mark.parametrize("name", WHOLE)
def test_whole_scenario_same_digests_two_processes_virtual_in_process(bus_runs, name):
    two, virtual = bus_runs[(name, None)], bus_runs[(name, "virtual")]
    assert "two processes" in two["transport"] and "single process" in virtual["transport"]
    run = InProcessRun(scenario.load(name))
    ticks = run.run()
    assert ticks == two["ticks"] == virtual["ticks"]
    digests = {"two processes": (two["digest_fsw"], two["digest_plant"]),
               "virtual": (virtual["digest_fsw"], virtual["digest_plant"]),
               "in process": (run.digest_fsw.hexdigest, run.digest_plant.hexdigest)}
    assert len(set(digests.values())) == 1, digests
    # the digests covered every tick: one state per plant tick, one tick mark per fsw tick
    assert run.digest_plant.states == ticks and run.digest_fsw.ticks == ticks
    assert run.digest_fsw.frames > 2 * ticks  # sensor frames in, actuator frames out


def _in_process(name: str, overrides: dict) -> tuple[str, str, str]:
    import io

    csv = io.StringIO()
    run = InProcessRun(scenario.load(name, overrides), csv_file=csv)
    run.run()
    return run.digest_fsw.hexdigest, run.digest_plant.hexdigest, csv.getvalue()


def test_one_ulp_of_a_plant_setting_changes_the_digest_not_the_csv():
    # the initial roll rate p0 = 18.8 rad/s one ulp (3.6e-15 rad/s) apart: the plant's float64
    # state differs in its last bits, which the 9-digit CSV cannot show and the digest must
    p0 = 18.8
    a = _in_process("rv_roll_const_q", {"run.duration_s": "0.5", "vehicle.p0_rad_s": repr(p0)})
    b = _in_process("rv_roll_const_q", {"run.duration_s": "0.5", "vehicle.p0_rad_s": repr(math.nextafter(p0, 99))})
    assert a[2] == b[2], "the CSV was expected to be blind to one ulp"
    assert a[1] != b[1]
    assert a[0] == b[0]  # the fsw saw the same integers: its digest is the same


def test_one_ulp_of_a_plant_setting_reaches_the_plant_process(tmp_path):
    # over two processes the settings go through plant_config.json: exactly, or the digest
    # of the run with the ulp-changed value would equal the plain one
    p0 = 18.8
    digests = []
    for i, value in enumerate((p0, math.nextafter(p0, 99))):
        out = tmp_path / f"p{i}"
        proc = hil_subprocess(["run", "rv_roll_const_q", "--duration", "0.5", "--out", str(out),
                               "--mavlink", "none", "--no-plots", "--set", f"vehicle.p0_rad_s={value!r}"])
        assert proc.returncode == 0, proc.stdout + proc.stderr
        s = summary(out)
        digests.append(s["digest_plant"])
        assert s["digest_plant"] == _in_process("rv_roll_const_q", {"run.duration_s": "0.5",
                                                                    "vehicle.p0_rad_s": repr(value)})[1]
    assert digests[0] != digests[1]


def test_one_ulp_of_an_fsw_parameter_reaches_the_fsw_process(tmp_path):
    # control.cmd_g (seed 002) is flown as ACC_Q.from_float(G), ties away from zero: 0.5 G plus
    # half an LSB is the tie (one LSB more), the double below it is not. Printed with 6 digits
    # both are "0.5": only an exact hand-over to the fsw process makes the two runs differ, as
    # they do in process. (The switching dead time of seed 000 served here until sub-tick dead
    # times became usage errors.)
    from fsw.apps.spin.laws import ACC_Q
    b = 0.5 + 2.0 ** -(ACC_Q.frac_bits + 1)
    a = math.nextafter(b, 0.0)
    assert ACC_Q.from_float(a) != ACC_Q.from_float(b) and f"{a:g}" == f"{b:g}"
    digests = []
    for i, value in enumerate((a, b)):
        out = tmp_path / f"cmd{i}"
        proc = hil_subprocess(["run", "spin_2hz", "--duration", "0.3", "--out", str(out),
                               "--mavlink", "none", "--no-plots", "--set", f"control.cmd_g={value!r}"])
        assert proc.returncode in (0, 1), proc.stdout + proc.stderr   # (0.3 s: criteria may fail)
        s = summary(out)
        inproc = _in_process("spin_2hz", {"run.duration_s": "0.3", "control.cmd_g": repr(value)})
        assert (s["digest_fsw"], s["digest_plant"]) == inproc[:2]
        digests.append(s["digest_fsw"])
    assert digests[0] != digests[1]


def test_digest_is_order_and_bit_sensitive():
    def dig(*steps):
        d = RunDigest()
        for kind, *args in steps:
            getattr(d, kind)(*args)
        return d.hexdigest

    base = dig(("frame", 0x110, b"\x01\x02"), ("tick", 0), ("state", [1.0, 2.0]))
    assert base == dig(("frame", 0x110, b"\x01\x02"), ("tick", 0), ("state", [1.0, 2.0]))
    assert base != dig(("frame", 0x110, b"\x01\x03"), ("tick", 0), ("state", [1.0, 2.0]))
    assert base != dig(("frame", 0x111, b"\x01\x02"), ("tick", 0), ("state", [1.0, 2.0]))
    assert base != dig(("tick", 0), ("frame", 0x110, b"\x01\x02"), ("state", [1.0, 2.0]))
    assert base != dig(("frame", 0x110, b"\x01\x02"), ("tick", 0), ("state", [1.0, math.nextafter(2.0, 3)]))
    assert base != dig(("frame", 0x110, b"\x01\x02"), ("tick", 0), ("state", [1.0, 2.0, 0.0]))
