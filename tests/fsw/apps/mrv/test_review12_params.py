"""Review of issue 12 (fsw parameters of the mrv app): "parameters for the gains, wn schedule
and guidance"; "fsw: ``control.wn_mode`` (scheduled / constant)".

1. The wn schedule of (7-1) (reading A: W sqrt(qbar / 1e4) clipped to [W / sqrt(10), W],
   W = 3 sqrt(10)) has no parameter: ``CTRL_WN_MODE`` only switches it off for a constant and
   ``CTRL_WN_CONST`` is that constant. Every parameter at the ends of its range is tried here;
   none moves the scheduled wn at 4000 psf off the 6.0 rad/s of (7-1) (notes section 1).
2. ``control.wn_mode`` takes 0 / 1 only: ``hil run ... --set control.wn_mode=constant``
   answers "is not a number", although the parameter tables support named values
   (``fsw.params.ParamDef.choices``, used by the spin app's ``control.topology``).
"""

from __future__ import annotations

import math

import pytest

from fsw.apps.mrv import app as mrv
from fsw.apps.mrv import coefficients as C
from fsw.apps.mrv.scales import RATE_Q
from fsw.params import DESIGN
from interfaces.can.codec import E2ECodec, dbc_path
from tests.tools.test_run_bench import hil_subprocess

QBAR_4000 = 4000 * 8          #: AIR.QBAR words, 2^-3 psf
WN_4000 = 6.0                 #: (7-1) reading A: 3 sqrt(4000 / 1000) rad/s


@pytest.fixture(scope="module")
def codec():
    return E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES)


def _scheduled_wn(codec, changes: dict) -> float | None:
    p = mrv.new_param_table()
    if p.update(changes) is not None:
        return None
    app = mrv.build(p, None, codec, C)
    if app.ctrl.slow_loop.wn_mode != 0:      # constant: not the schedule
        return None
    return RATE_Q.to_float(app.ctrl.slow_loop.schedule(QBAR_4000))


def test_some_parameter_moves_the_wn_schedule(codec):
    assert _scheduled_wn(codec, {}) == pytest.approx(WN_4000, abs=1e-6)
    moved = {}
    for d in mrv.PARAMS:
        if d.apply == DESIGN:
            continue
        for value in (d.lo, d.hi):
            wn = _scheduled_wn(codec, {d.name: value})
            if wn is not None and not math.isclose(wn, WN_4000, abs_tol=1e-3):
                moved[d.name] = wn
    # before: {} (the schedule's W and its qbar breakpoints are constants of slow_loop.py)
    assert moved, "no parameter changes the scheduled wn"


def test_wn_mode_takes_its_names(tmp_path):
    proc = hil_subprocess(["run", "mrv_roll90", "--set", "control.wn_mode=constant", "--set",
                           "run.duration_s=0.05", "--out", str(tmp_path / "run"), "--can", "virtual",
                           "--mavlink", "none", "--no-plots"], timeout=120)
    # before: exit 2, "hil: error: control.wn_mode: 'constant' is not a number"
    assert "not a number" not in proc.stderr, proc.stderr[-400:]
    assert proc.returncode in (0, 1), proc.stderr[-400:]
