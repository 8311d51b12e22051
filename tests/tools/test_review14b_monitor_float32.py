"""Review 14b of issue 14: ``hil monitor --set-param ID=VALUE`` with a finite value beyond the
float32 a PARAM_SET carries (|VALUE| > 3.4028235e38, IEEE 754 binary32 max) ends in a traceback.

``parse_assignment`` refuses NaN and infinities ("value must be finite") but takes 1e39; then
``set_param`` packs it as float32 (``tools/monitor_cmd._float32``: ``struct.pack("<f", ...)``)
and raises ``OverflowError: float too large to pack with f format`` out of ``hil``, after the
vehicle's HEARTBEAT has arrived. Common brief: bad input ends with one line, exit 2, no
traceback. The fuzz target of every ``hil`` parser (tests/fuzz/test_fuzz_cli.py) cannot see it:
it stops at a sentinel where the connection would start. Reproduced on e150bc4 against a live
link: the traceback above, exit 1.
"""

from __future__ import annotations

import pytest

from tests.tools.test_monitor_cmd import _cli_with_vehicle


@pytest.mark.parametrize("value", ["1e39", "-3.5e38"])
def test_set_param_beyond_float32_is_a_one_line_usage_error(capsys, value):
    rc, out, err, vehicle = _cli_with_vehicle(["--set-param", f"RR_KP={value}", "--timeout", "3"],
                                              capsys)
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and err.startswith("hil: error: ")
    assert vehicle.table.values["RR_KP"] == 1.5  # FakeTable's default: nothing was set
