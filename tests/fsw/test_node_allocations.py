"""The fsw node's per-tick path (fsw/node.py with interfaces/can/precompiled.py) constructs nothing.

Between the plant's TICK and the fsw's ACK the node decodes each frame, hands it to the app,
runs the app's tick and encodes its frames and the ACK. The app's part is proven
allocation-free (tests/fsw/apps/*/test_step_proofs.py); this module proves the node's part
per frame with :func:`tests.stepcheck.objects_left_per_call` (objects the call made and did
not free, other than ints stored in state, CPython's free lists emptied): **zero** per
decoded sensor frame, and per TICK exactly one, the float time stamp of the tick's frames
(``tick * period``, the sim time python-can carries on every Message), which replaces the
previous tick's in the codec's reused Messages; and with ``sys.getallocatedblocks`` that
10^4 handled frames do not grow the heap. Before the precompiled codec (cantools and the
generic E2E codec) the same path left 5 objects per sensor frame and 13-14 per TICK
(:data:`CANTOOLS_PATH`, measured here too, so the comparison stays true).
"""

from __future__ import annotations

import inspect

import pytest

import fsw.node

from fsw.apps.rollout import app as ro
from fsw.apps.rollout import coefficients as C
from fsw.apps.rv_roll import app as rv
from fsw.node import FswNode
from interfaces.can.codec import E2ECodec, dbc_path
from interfaces.can.precompiled import PrecompiledCodec
from tests.stepcheck import assert_no_allocation, objects_left_per_call

#: objects left per handled frame by the cantools path (cantools 45.1, python-can 4.6, CPython
#: 3.11): cantools' dicts and key tables and the codec's (name, signals) tuple per sensor frame
#: (5 on some rollout frames: an int of cantools' no state holds); per TICK cantools' encode
#: objects and a Message per frame sent, the time stamps, the run digest's tick mark
CANTOOLS_PATH = {"rv_roll": {"sensor": {4, 5}, "TICK": {10}}, "rollout": {"sensor": {4, 5}, "TICK": {11}}}
#: the precompiled path: nothing per sensor frame; per TICK the one float time stamp
PRECOMPILED = {"rv_roll": {"sensor": {0}, "TICK": {1}}, "rollout": {"sensor": {0}, "TICK": {1}}}


STAMP_LINE = 1 + inspect.getsource(fsw.node).splitlines().index("        stamp = tick * self.app.period_s")


class NullBus:
    """A bus that accepts every frame and keeps none."""

    def send(self, msg) -> None:
        pass


def _sensor_frames(app_name: str, k: int):
    if app_name == "rv_roll":
        yield "RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": 2000 + k % 300, "SAMPLE_TICK": k}
        if k % 10 == 0:
            yield "THRUST_AIR", {"STATUS": 1, "THRUST": 100, "QBAR": 3000, "SAMPLE_TICK": k & 0xFFFF}
        return
    t = k & 0xFFFF
    yield "WHEEL_SPEED", {"STATUS": 1, "W_LEFT": 36000, "W_RIGHT": 36050, "SAMPLE_TICK": t}
    yield "WHEEL_NOSE", {"STATUS": 1, "W_NOSE": 36400, "SAMPLE_TICK": t}
    yield "BRAKE_PRESS", {"STATUS": 1, "P_LEFT": 300, "P_RIGHT": 310, "SAMPLE_TICK": t}
    yield "STEER_POS", {"STATUS": 1, "DELTA_S": 0, "DELTA_R": 0, "SAMPLE_TICK": t}
    if k % 10 == 0:
        yield "INS_NAV", {"STATUS": 1, "PSI": -40, "R": -3, "SAMPLE_TICK": t}
        yield "INS_VEL", {"STATUS": 1, "VX": 5000, "SAMPLE_TICK": t}
        yield "INS_POS", {"STATUS": 1, "Y": 120, "X": k // 20, "SAMPLE_TICK": t}


def _node(app_name: str, codec_type=PrecompiledCodec, ticks: int = 120):
    module = rv if app_name == "rv_roll" else ro
    codec = codec_type(dbc_path(module.APP), rx_names=module.RX_NAMES)
    app = rv.build(rv.new_param_table(), None, codec) if module is rv else ro.build(ro.new_param_table(), None, codec, C)
    plant = E2ECodec(dbc_path(app_name))  # fresh Messages, as a bus delivers them
    msgs = []
    for k in range(ticks):
        for name, sig in _sensor_frames(app_name, k):
            msgs.append((name, plant.encode(name, sig, k * 1e-3)))
        msgs.append(("TICK", plant.encode("TICK", {"TICK": k, "FLAGS": 0, "BASE_US": 1000}, k * 1e-3)))
    return FswNode(app, codec, NullBus()), app, msgs


def _per_kind(app_name: str, codec_type):
    node, app, msgs = _node(app_name, codec_type)
    warm = [(m,) for _, m in msgs[:len(msgs) // 5]]
    measured = msgs[len(msgs) // 5:]
    got = objects_left_per_call(node.handle, [(m,) for _, m in measured], [node, app, node.codec], warmup=warm)
    per_kind: dict[str, set[int]] = {}
    for (name, _), n in zip(measured, got.objects):
        per_kind.setdefault("TICK" if name == "TICK" else "sensor", set()).add(n)
    assert node.ticks == 120 and app.mode == 1          # it flew: every tick ran, mode ACTIVE
    return per_kind, got


@pytest.mark.parametrize("app_name", ["rv_roll", "rollout"])
def test_node_path_leaves_only_the_tick_time_stamp(app_name):
    per_kind, got = _per_kind(app_name, PrecompiledCodec)
    assert per_kind == PRECOMPILED[app_name], (per_kind, sorted(got.sites.items()))
    assert set(got.sites) == {f"node.py:{STAMP_LINE} (24 B)"}, got.sites  # one float, in run_tick


@pytest.mark.parametrize("app_name", ["rv_roll", "rollout"])
def test_cantools_path_allocated_per_frame(app_name):
    # the comparison of the module docstring: what the precompiled codec removed
    per_kind, got = _per_kind(app_name, E2ECodec)
    assert per_kind == CANTOOLS_PATH[app_name], (per_kind, sorted(got.sites.items()))


@pytest.mark.parametrize("app_name", ["rv_roll", "rollout"])
def test_node_path_does_not_grow_the_heap(app_name):
    # (the roll-out changes mode twice in its first ~2200 ticks and records each event: the
    # measured window of the last 10^4 frames starts after them)
    ticks = 12_000 if app_name == "rv_roll" else 4_800
    node, app, msgs = _node(app_name, ticks=ticks)
    box = [0]

    def handle_next() -> None:
        i = box[0]
        node.handle(msgs[i][1])
        box[0] = i + 1

    assert_no_allocation(handle_next, n=10_000, warmup=len(msgs) - 10_000)
    assert node.ticks == ticks
