"""Review of issue 12 (b): the IMU beyond its full scale.

The DBC gives the body rates +-8 rad/s at 2^-12 rad/s in 16 bits (README seed 003: "the rates
need +-8 rad/s"; a 90 deg roll at wn 9.5 rad/s peaks at 5.5 rad/s). A rate gyro past its full
scale reads full scale; on the code reviewed the plant hands the raw count to the codec, which
raises: ``hil run mrv_roll90 --set control.wn_mode=constant --set control.wn_const=10`` (both
in range) ends 3 s in with a traceback, ``OverflowError: IMU.P: raw value -33116 outside its
16-bit field`` (the -45 deg roll's 135 deg step at wn 10 peaks past 8 rad/s), exit 1, no
summary. A departing vehicle (the ``mrv_const_wn_cg70`` loss of control) goes the same way.

Here the plant's sensor frames are made for a state rolling at 9 rad/s (and -9 in pitch) and
put through the plant's own codec and the fsw's decoder, as on the bench.
"""

from __future__ import annotations

from fsw.apps.mrv import app as mrv
from interfaces.can.codec import E2ECodec, dbc_path
from plant_sim import main as plant_main
from plant_sim.mrv.io import SETTINGS
from plant_sim.settings import resolve

FULL = 2**15 - 1           #: 16-bit signed field: +7.99976 rad/s at 2^-12


def test_rates_beyond_full_scale_read_full_scale():
    # (a level start needs entry.gamma_deg = 0: test_review12b_level_entry_keys)
    values = resolve(SETTINGS, {"entry.level": "1", "entry.h_ft": "80000", "entry.v_fps": "9000",
                                "entry.gamma_deg": "0"})
    model, codec = plant_main.build("mrv", values, None)
    model.plant.state[10:13] = [9.0, -9.0, 0.5]      # p, q, r (rad/s)
    model._truth_tick = -1
    rx = E2ECodec(dbc_path(mrv.APP), rx_names=mrv.RX_NAMES)
    got = {}
    for name, signals in model.sensor_frames(0):
        decoded = rx.decode(codec.encode(name, dict(signals)))
        assert decoded is not None, name
        got.update(decoded[1])
    assert got["P"] == FULL and got["Q"] == -FULL - 1 and got["R"] == 2048
