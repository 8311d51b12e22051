"""A correctly signed packet withheld (e.g. by whoever took the datagram) and released later is
refused once it is older than the signing window, on a stream the fsw already knows too
(``interfaces.mavlink.signing.NEW_STREAM_WINDOW_S``; review 14c hole 1). Failed before the fix:
the known stream accepted any newer timestamp, however old."""

from __future__ import annotations

from interfaces.mavlink.signing import NEW_STREAM_WINDOW_S
from tests.interfaces.test_mavlink_signing import (  # noqa: F401  (signed_vehicle: a fixture)
    KEY, _exchange, packer, param_set, signed_vehicle)


def test_withheld_signed_write_released_after_the_window_is_refused(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    station = packer(KEY, wall)
    _exchange(link, peer, parser, param_set(station, 2.0))  # the stream is known now
    assert table.values["RR_KP"] == 2.0
    withheld = param_set(station, 3.0)  # signed now, newer than the last one: not a replay
    wall.t += NEW_STREAM_WINDOW_S + 1.0  # released 61 s later
    _exchange(link, peer, parser, withheld)
    assert table.values["RR_KP"] == 2.0
    assert link.refused_by_reason["stale_timestamp"] == 1


def test_withheld_signed_write_released_inside_the_window_is_taken(signed_vehicle):
    link, peer, parser, table, wall = signed_vehicle
    station = packer(KEY, wall)
    _exchange(link, peer, parser, param_set(station, 2.0))
    held = param_set(station, 3.0)
    wall.t += NEW_STREAM_WINDOW_S - 1.0  # the spec's one minute: still taken
    _exchange(link, peer, parser, held)
    assert table.values["RR_KP"] == 3.0
