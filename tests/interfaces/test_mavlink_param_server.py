"""Parameter protocol over a duck-typed table: list, read, set, refusals, streaming.

The UDP tests use a pymavlink ground station on 127.0.0.1 against a TelemetryLink;
``FakeTable`` is shared with the monitor tests.
"""

from __future__ import annotations

import pytest
from pymavlink.dialects.v20 import common as mavlink2

from interfaces.mavlink.param_server import ParamServer, ParamTable
from interfaces.mavlink.telemetry import TelemetryLink
from tests.interfaces.test_mavlink_telemetry import LOOPBACK, drain, ground, pair_link, recv

REAL32 = mavlink2.MAV_PARAM_TYPE_REAL32
INT32 = mavlink2.MAV_PARAM_TYPE_INT32


class FakeTable:
    """A tiny typed parameter table with ranges, as the flight software's would be."""

    def __init__(self) -> None:
        self.values: dict[str, float] = {"RR_KP": 1.5, "RR_NTAPS": 4, "RR_DEADBAND": 0.02}
        self.types = {"RR_KP": REAL32, "RR_NTAPS": INT32, "RR_DEADBAND": REAL32}
        self.ranges = {"RR_KP": (0.0, 10.0), "RR_NTAPS": (1, 16), "RR_DEADBAND": (0.0, 0.5)}
        self.set_calls: list[tuple[str, float]] = []

    def names(self) -> list[str]:
        return list(self.values)

    def get(self, name: str) -> float:
        return self.values[name]

    def param_type(self, name: str) -> int:
        return self.types[name]

    def set(self, name: str, value: float) -> str | None:
        self.set_calls.append((name, value))
        lo, hi = self.ranges[name]
        if not lo <= value <= hi:
            return f"out of range [{lo:g}, {hi:g}]"
        self.values[name] = value
        return None


@pytest.fixture
def vehicle():
    """(ground conn, link, table): the ground station already knows the link's address."""
    conn, port = ground()
    table = FakeTable()
    link = TelemetryLink(f"udpout:{LOOPBACK}:{port}", system_id=1, component_id=1, params=table)
    link.heartbeat("INIT", False, False)
    recv(conn, "HEARTBEAT")
    assert recv(conn, "STATUSTEXT").text.startswith("mode INIT")
    yield conn, link, table
    link.close()
    conn.close()


def test_fake_table_satisfies_the_protocol():
    assert isinstance(FakeTable(), ParamTable)


def test_request_list_sends_every_value_with_count_and_index(vehicle):
    conn, link, table = vehicle
    conn.mav.param_request_list_send(1, 1)
    got = [recv(conn, "PARAM_VALUE", link=link) for _ in range(3)]
    assert [(m.param_id, m.param_index, m.param_count) for m in got] == [
        ("RR_KP", 0, 3), ("RR_NTAPS", 1, 3), ("RR_DEADBAND", 2, 3)]
    assert got[0].param_value == pytest.approx(1.5) and got[0].param_type == REAL32
    assert got[1].param_value == 4.0 and got[1].param_type == INT32  # C-cast encoding


def test_request_read_by_id_and_by_index(vehicle):
    conn, link, _ = vehicle
    conn.mav.param_request_read_send(1, 1, b"RR_DEADBAND", -1)
    by_id = recv(conn, "PARAM_VALUE", link=link)
    assert (by_id.param_id, by_id.param_index) == ("RR_DEADBAND", 2)
    assert by_id.param_value == pytest.approx(0.02)
    conn.mav.param_request_read_send(1, 1, b"", 1)
    by_index = recv(conn, "PARAM_VALUE", link=link)
    assert (by_index.param_id, by_index.param_value) == ("RR_NTAPS", 4.0)


def test_set_accepted_changes_the_table_and_echoes(vehicle):
    conn, link, table = vehicle
    conn.mav.param_set_send(1, 1, b"RR_KP", 2.25, REAL32)
    echo = recv(conn, "PARAM_VALUE", link=link)
    assert (echo.param_id, echo.param_value, echo.param_index) == ("RR_KP", 2.25, 0)
    assert table.values["RR_KP"] == 2.25
    conn.mav.param_set_send(1, 1, b"RR_NTAPS", 8, INT32)
    echo = recv(conn, "PARAM_VALUE", link=link)
    assert echo.param_value == 8.0 and table.values["RR_NTAPS"] == 8
    assert isinstance(table.set_calls[-1][1], int)  # integer types reach the table as int


def test_set_out_of_range_refused_with_unchanged_value_and_reason(vehicle):
    conn, link, table = vehicle
    conn.mav.param_set_send(1, 1, b"RR_KP", 20.0, REAL32)
    first = recv(conn, ["STATUSTEXT", "PARAM_VALUE"], link=link)
    assert first.get_type() == "STATUSTEXT"  # the reason comes before the echo
    assert first.severity == mavlink2.MAV_SEVERITY_WARNING
    assert first.text == "refused RR_KP=20: out of range [0, 10]"
    echo = recv(conn, "PARAM_VALUE", link=link)
    assert (echo.param_id, echo.param_value) == ("RR_KP", 1.5)
    assert table.values["RR_KP"] == 1.5
    assert link.params.sets_refused == 1 and link.params.sets_accepted == 0


def test_set_refusals_checked_before_the_table():
    table = FakeTable()
    link, peer, parser = pair_link(params=table)
    cases = [(b"RR_NTAPS", 2.5, "refused RR_NTAPS=2.5: not an integer"),
             (b"RR_KP", float("nan"), "refused RR_KP=nan: not finite"),
             (b"NO_SUCH", 1.0, "refused NO_SUCH: no such parameter")]
    for pid, value, text in cases:
        peer.send(parser.param_set_encode(1, 1, pid, value, REAL32).pack(parser))
        link.poll()
        got = drain(peer, parser)
        assert got[0].get_type() == "STATUSTEXT" and got[0].text == text
        assert [m.get_type() for m in got[1:]] == ([] if pid == b"NO_SUCH" else ["PARAM_VALUE"])
    assert table.set_calls == []
    link.close()


def test_table_raising_is_a_refusal_not_a_crash():
    class Raising(FakeTable):
        def set(self, name, value):
            raise KeyError("locked while armed")

    link, peer, parser = pair_link(params=Raising())
    peer.send(parser.param_set_encode(1, 1, b"RR_KP", 2.0, REAL32).pack(parser))
    link.poll()
    text, echo = drain(peer, parser)
    assert "locked while armed" in text.text and echo.param_value == 1.5
    link.close()


def test_requests_for_other_components_are_ignored():
    link, peer, parser = pair_link(params=FakeTable(), system_id=1, component_id=1)
    peer.send(parser.param_request_list_encode(2, 1).pack(parser))
    peer.send(parser.param_request_read_encode(1, 50, b"RR_KP", -1).pack(parser))
    link.poll()
    assert drain(peer, parser) == []
    peer.send(parser.param_request_read_encode(0, 0, b"RR_KP", -1).pack(parser))  # broadcast
    link.poll()
    assert [m.param_id for m in drain(peer, parser)] == ["RR_KP"]
    link.close()


def test_list_is_streamed_in_bursts_across_polls():
    class Big(FakeTable):
        def __init__(self):
            super().__init__()
            self.values = {f"P{i:02d}": float(i) for i in range(40)}
            self.types = dict.fromkeys(self.values, REAL32)

    link, peer, parser = pair_link(params=Big())
    peer.send(parser.param_request_list_encode(1, 1).pack(parser))
    link.poll()
    first = drain(peer, parser)
    assert len(first) == 16 and link.params.pending == 24
    link.poll()
    link.poll()
    rest = drain(peer, parser)
    indices = [m.param_index for m in first + rest]
    assert indices == list(range(40)) and {m.param_count for m in rest} == {40}
    link.close()


@pytest.mark.parametrize("bad, why", [
    ({"A_NAME_OF_17_CHRS": REAL32}, "longer than 16"),
    ({"OK": 99}, "unknown MAV_PARAM_TYPE"),
])
def test_bad_tables_refused_at_init(bad, why):
    class Bad(FakeTable):
        def __init__(self):
            super().__init__()
            self.values = dict.fromkeys(bad, 0.0)
            self.types = dict(bad)

    link, _peer, _ = pair_link()
    with pytest.raises(ValueError, match=why):
        ParamServer(Bad(), link)
    link.close()
