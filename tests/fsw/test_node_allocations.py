"""What the fsw node's per-tick path allocates: measured, not zero (the codec's debt).

Between the plant's TICK and the fsw's ACK the node decodes each frame (cantools returns a
new dict of signals per frame, python-can a Message per frame sent), hands it to the app,
runs the app's tick and encodes its frames and the ACK. The app's part is proven
allocation-free (tests/fsw/apps/*/test_step_proofs.py); this module measures the node's part
per frame with :func:`tests.stepcheck.objects_left_per_call` (objects the call made that were
not plain ints, CPython's free lists emptied) and locates them: every one is in the codec
(``interfaces/can/codec.py``), cantools or python-can, and in ``fsw/node.py``'s own glue (the
ACK's dict and the float time stamp), none in an app, a law or the executive. The numbers
are asserted exactly so that the README's statement of them stays true; a precompiled codec
(issue 15) is what will bring them to zero.
"""

from __future__ import annotations

import pytest

from fsw.apps.rollout import app as ro
from fsw.apps.rollout import coefficients as C
from fsw.apps.rv_roll import app as rv
from fsw.node import FswNode
from interfaces.can.codec import E2ECodec, dbc_path
from tests.stepcheck import objects_left_per_call

#: objects left per handled frame, measured (cantools 45.1, python-can 4.6, CPython 3.11): a
#: decoded sensor frame (cantools' dicts and key tables, the codec's (name, signals) tuple;
#: on some rollout frames an int of cantools' that no state holds is left too, counted 5
#: instead of 4), and a TICK (the app's tick: none; per frame sent, the codec's and
#: cantools' encode objects; the node's float time stamp and the ACK's dict)
EXPECTED = {"rv_roll": {"sensor": {5}, "TICK": {13}}, "rollout": {"sensor": {4, 5}, "TICK": {14}}}  # TICK: +1 for the run digest (tick mark)


class NullBus:
    """A bus that accepts every frame and keeps none."""

    def send(self, msg) -> None:
        pass


def _sensor_frames(app_name: str, k: int):
    if app_name == "rv_roll":
        yield "RATE_SENSOR", {"STATUS": 1, "ROLL_RATE": 2000 + k % 300, "SAMPLE_TICK": k}
        if k % 10 == 0:
            yield "THRUST_AIR", {"STATUS": 1, "THRUST": 100, "QBAR": 3000}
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


def _node(app_name: str):
    if app_name == "rv_roll":
        codec = E2ECodec(dbc_path(rv.APP), rx_names=rv.RX_NAMES)
        app = rv.build(rv.new_param_table(), None, codec)
    else:
        codec = E2ECodec(dbc_path(ro.APP), rx_names=ro.RX_NAMES)
        app = ro.build(ro.new_param_table(), None, codec, C)
    plant = E2ECodec(dbc_path(app_name))
    msgs = []
    for k in range(120):
        for name, sig in _sensor_frames(app_name, k):
            msgs.append((name, plant.encode(name, sig, k * 1e-3)))
        msgs.append(("TICK", plant.encode("TICK", {"TICK": k, "FLAGS": 0, "BASE_US": 1000}, k * 1e-3)))
    return FswNode(app, codec, NullBus()), app, msgs


@pytest.mark.parametrize("app_name", ["rv_roll", "rollout"])
def test_node_glue_allocations_are_measured(app_name):
    node, app, msgs = _node(app_name)
    warm = [(m,) for _, m in msgs[:len(msgs) // 5]]
    measured = msgs[len(msgs) // 5:]
    got = objects_left_per_call(node.handle, [(m,) for _, m in measured], [node, app, node.codec], warmup=warm)
    per_kind: dict[str, set[int]] = {}
    for (name, _), n in zip(measured, got.objects):
        per_kind.setdefault("TICK" if name == "TICK" else "sensor", set()).add(n)
    assert node.ticks == 120 and app.mode == 1          # it flew: every tick ran, mode ACTIVE
    assert per_kind == EXPECTED[app_name], (per_kind, sorted(got.sites.items()))
    # where: the codec, cantools, python-can and the node's own ACK glue; no app, law, executive
    files = {site.split(":")[0] for site in got.sites}
    assert files <= {"codec.py", "utils.py", "message.py", "node.py"}, files
    assert not any(s.startswith(("app.py", "executive.py")) for s in got.sites)
