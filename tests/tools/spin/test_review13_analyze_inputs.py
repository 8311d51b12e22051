"""Review of issue 13: ``hil analyze spin`` with inputs outside the airframe's physical range.

Common brief: "clear one-line errors for bad input (exit 2, no traceback)". The plant's own
ranges (``plant_sim/spin/params.py`` SETTINGS, which ``hil run --set`` enforces): U 20..100 m/s,
Ixx 0..22 kg m^2, m 1..1000 kg, I 0.1..1000 kg m^2, actuator 0.5..200 Hz. ``hil analyze spin``
takes any float: zero raises ZeroDivisionError (traceback, exit 1), negative values give a
report for an airframe that cannot exist (exit 0).
"""

from __future__ import annotations

import pytest

from tools.cli import main as hil


@pytest.mark.parametrize("item", ["U_mps=0", "m_kg=0", "I_kgm2=0",          # ZeroDivisionError today
                                  "U_mps=-50", "Ixx_kgm2=-1", "actuator_hz=-16"])  # accepted today
def test_out_of_range_airframe_is_a_usage_error(item, capsys):
    try:
        rc = hil(["analyze", "spin", "--json", "--set", item, "--set", "roll_hz=2"])
    except Exception as exc:  # noqa: BLE001 - the defect: an exception escapes to the user
        pytest.fail(f"{item}: {type(exc).__name__}: {exc} (a traceback, not a usage error)")
    err = capsys.readouterr().err
    assert rc == 2, f"{item}: exit {rc}"
    assert item.split("=")[0] in err and len(err.strip().splitlines()) == 1, err
