"""plant_sim.truth_log: the numbers of a truth log read back as its text reads back.

The oracle is CPython's own printf formatting and ``float()`` (correctly rounded both ways,
an implementation independent of :func:`fixed_round`'s integer rounding and division)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from plant_sim.truth_log import TruthLog, fixed_round

#: the decimals the four apps' truth rows print (%.2f ... %.9f)
DIGITS = st.integers(min_value=0, max_value=9)


def _text_value(v: float, digits: int) -> float:
    return float("%.*f" % (digits, v))


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.tobytes() == b.tobytes()  # -0.0 and 0.0 told apart, NaN payloads compared


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=50), DIGITS)
def test_fixed_round_reads_back_as_the_text_of_every_double(values, digits):
    x = np.array(values, dtype=np.float64)
    want = np.array([_text_value(v, digits) for v in values])
    assert _same_bits(fixed_round(x, digits), want)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.integers(min_value=-10**9, max_value=10**9), min_size=1, max_size=50),
       st.integers(min_value=1, max_value=12), DIGITS)
def test_fixed_round_on_halfway_cases(ks, e, digits):
    # (2k+1) / 2**e: dyadic numbers, exact ties of the decimal rounding for e <= digits + 1
    # (0.03125 at 4 decimals is the tie 312.5), and their neighbours one ulp away
    base = np.array([(2 * k + 1) / 2.0 ** e for k in ks])
    x = np.concatenate([base, np.nextafter(base, np.inf), np.nextafter(base, -np.inf)])
    want = np.array([_text_value(v, digits) for v in x])
    assert _same_bits(fixed_round(x, digits), want)


def test_a_numeric_log_gives_the_text_and_the_columns_the_text_reads_back_as():
    log = TruthLog()
    row = log.numeric(("t_s", "a", "mode"), "%.4f,%.2f,%s\n")
    rows = [(0.0, -0.004, 0), (0.001, 2.675, 3), (0.002, 1e6 / 3, 1)]  # 2.675: below the tie in binary
    for r in rows:
        row(r)
    text = "t_s,a,mode\n" + "".join("%.4f,%.2f,%s\n" % r for r in rows)
    assert log.csv_text() == text
    ts = log.timeseries()
    assert list(ts) == ["t_s", "a", "mode"]
    assert _same_bits(ts["a"], np.array([-0.0, 2.67, 333333.33]))  # '-0.00' reads back as -0.0
    assert ts["mode"].tolist() == [0.0, 3.0, 1.0]


def test_a_log_of_text_is_kept_as_written_and_has_no_columns():
    log = TruthLog()
    log.write("a,b\n1,2\n")
    assert log.csv_text() == "a,b\n1,2\n" and log.timeseries() is None


def test_one_row_has_no_series():
    log = TruthLog()
    log.numeric(("t_s",), "%.4f\n")((0.0,))
    assert log.timeseries() is None  # as load_timeseries' callers skip a CSV of one row
