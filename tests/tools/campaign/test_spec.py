"""Campaign files: refusals (exit 2, one line), run list stability, the fraction intervals."""

from __future__ import annotations

import json

import pytest
from scipy.stats import binomtest

from tools import cli
from tools.campaign import population, runlist, spec

GOOD = """
[campaign]
scenario = "rv_roll_const_q"
runs = 4
seed = 3
set = {{ "run.duration_s" = 0.5 }}
collect = ["roll_rate_max_rad_s"]
criteria = ["fraction(pass) >= 0.5", "p99(total_impulse_lbf_s) <= 1000"]
[dispersions]
"vehicle.y0_ft" = {{ dist = "uniform", lo = 0.002, hi = 0.01 }}
"thruster.F0_lbf" = {{ dist = "{dist}", mean = 10.0, sd = 1.0 }}
"control.switch_dead_time_s" = {{ dist = "list", values = [0.0, 0.002] }}
[classify]
spin_up = "spun_up"
limit_cycle = "true"
"""


def _dry_run(tmp_path, text: str, capsys) -> tuple[int, str, str]:
    path = tmp_path / "c.toml"
    path.write_text(text)
    rc = cli.main(["campaign", str(path), "--dry-run"])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_good_file_lists_its_runs(tmp_path, capsys):
    rc, out, err = _dry_run(tmp_path, GOOD.format(dist="normal"), capsys)
    assert rc == 0, err
    lines = out.splitlines()
    assert lines[0] == "campaign c: scenario rv_roll_const_q, 4 runs"
    settings = [json.loads(line.split(None, 3)[3]) for line in lines[2:]]
    assert [s["control.switch_dead_time_s"] for s in settings] == [0.0, 0.002, 0.0, 0.002]  # list: i % 2
    assert all(0.002 <= s["vehicle.y0_ft"] <= 0.01 for s in settings)


@pytest.mark.parametrize("edit, words", [
    (("seed = 3", "sed = 3"), "unknown key 'sed' in [campaign]"),
    (('"normal"', '"gaussian"'), "unknown distribution 'gaussian'"),
    (("sd = 1.0", "sd = -1.0"), "sd must be > 0"),
    (("p99(total_impulse_lbf_s)", "p99(max_nose_wheel_deviation_m)"),
     "criteria: scenario rv_roll_const_q does not report 'max_nose_wheel_deviation_m'"),
    (('"spun_up"', '"spun_up and lift_off"'), "does not report 'lift_off'"),
    (('"spun_up"', '"__import__(1)"'), "Call is not allowed"),
    (('"vehicle.y0_ft" =', '"vehicle.y9_ft" ='), "unknown key 'vehicle.y9_ft'"),
    (("lo = 0.002, hi = 0.01", "lo = 1.5, hi = 1.9"), "row 0 "),   # a drawn value out of y0's +-1 ft
    (("fraction(pass) >= 0.5", "fraction(pass) >> 0.5"), "expected STAT(KEY) OP NUMBER"),
])
def test_bad_files_refused_with_one_line_and_exit_2(tmp_path, capsys, edit, words):
    text = GOOD.format(dist="normal").replace(*edit)
    rc, out, err = _dry_run(tmp_path, text, capsys)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert words in err


def test_rows_do_not_depend_on_the_campaign_size(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(GOOD.format(dist="normal"))
    small = runlist.build(spec.load(path))
    path.write_text(GOOD.format(dist="normal").replace("runs = 4", "runs = 40"))
    big = runlist.build(spec.load(path))
    assert [r.run_id for r in big[:4]] == [r.run_id for r in small]
    assert len({r.run_id for r in big}) == 40
    r = big[7]  # run_id names (scenario, settings, seed) alone
    assert r.run_id == runlist.run_id(r.scenario, dict(reversed(list(r.settings.items()))), r.seed)
    assert r.run_id != runlist.run_id(r.scenario, {**r.settings, "vehicle.y0_ft": 0.003}, r.seed)


def test_truncated_normal_stays_within_its_bounds(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(GOOD.format(dist="normal").replace("sd = 1.0", "sd = 1.0, lo = 9.5, hi = 10.2")
                    .replace("runs = 4", "runs = 200"))
    vals = [r.settings["thruster.F0_lbf"] for r in runlist.build(spec.load(path))]
    assert 9.5 <= min(vals) and max(vals) <= 10.2
    # truncated to [-0.5, +0.2] sigma: the mean sits below the centre, E = mu - sd (phi(b) - phi(a)) / (Phi(b) - Phi(a))
    from scipy.stats import truncnorm
    expected = truncnorm.mean(-0.5, 0.2, loc=10.0, scale=1.0)
    assert abs(sum(vals) / len(vals) - expected) < 4 * truncnorm.std(-0.5, 0.2) / len(vals) ** 0.5


@pytest.mark.parametrize("k, n", [(0, 10), (3, 10), (997, 1000), (1000, 1000), (20, 20)])
def test_fraction_intervals_against_scipy(k, n):
    # oracle: scipy's binomtest (its own Wilson and exact Clopper-Pearson implementations)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert population.wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    assert population.clopper_pearson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-9)


def test_population_statistics():
    cr = population.parse("p90(x) <= 9.5")
    assert cr.value([float(i) for i in range(11)] + [None]) == (9.0, 1)  # numpy's linear percentile of 0..10
    assert cr.holds(9.0) and not cr.holds(None)
    assert population.parse("fraction(pass) >= 0.75").value([True, True, True, False]) == (0.75, 0)



FAULT_SET = """
[campaign]
scenario = "rv_roll_const_q"
set = {{ "run.duration_s" = 0.5 }}
[[sweep]]
name = "delay"
grid = {{ "fault.from_s" = [0.1, 0.2] }}
set = {{ "fault.kind" = "{kind}", "fault.ticks" = {ticks} }}
run_criteria = {{ {criteria} }}
"""


@pytest.mark.parametrize("kind, ticks, criteria, words", [
    ("delay", 20, "fault_detect_ms = { lo = 0 }", "[[sweep]] #1 run_criteria fault_detect_ms: expected true/false"),
    ("delay", 20, "fault_detect_msec = [0, 5]",
     "sweep delay run_criteria: scenario rv_roll_const_q does not report 'fault_detect_msec'"),
    ("melt", 20, "fault_detected = true", "fault.kind='melt': choose one of none, stuck"),
    ("delay", -7, "fault_detected = true", "fault.ticks='-7' is out of range"),
])
def test_fault_sets_refused_with_one_line_and_exit_2(tmp_path, capsys, kind, ticks, criteria, words):
    rc, out, err = _dry_run(tmp_path, FAULT_SET.format(kind=kind, ticks=ticks, criteria=criteria), capsys)
    assert rc == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and words in err, err


def test_fault_set_rows_and_their_own_criteria(tmp_path, capsys):
    text = FAULT_SET.format(kind="delay", ticks=20, criteria="fault_detect_ms = [5.0, 5.0]")
    rc, out, err = _dry_run(tmp_path, text, capsys)
    assert rc == 0, err
    settings = [json.loads(line.split(None, 3)[3]) for line in out.splitlines()[2:]]
    assert [s["fault.from_s"] for s in settings] == [0.1, 0.2]
    assert all(s["fault.kind"] == "delay" and s["fault.ticks"] == 20 for s in settings)
    c = spec.load(tmp_path / "c.toml")
    assert c.sweeps[0].run_criteria == {"fault_detect_ms": [5.0, 5.0]} and c.run_criteria == {}
