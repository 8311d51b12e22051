"""Opening a python-can bus from a spec string.

Spec grammar: ``INTERFACE[:CHANNEL]``.

================  ==============================================================================
``localbus:NAME``  this project's Unix-datagram bus (default; no privileges, no network)
``virtual:NAME``   python-can's in-process bus (single-process runs and unit tests)
``socketcan:vcan0`` Linux kernel CAN, the real pseudo-HIL target (needs ``AF_CAN`` and a vcan)
``remote:URL``     python-can-remote client, e.g. ``remote:ws://127.0.0.1:54701/``; a host
                   other than loopback (127.0.0.0/8, ::1, ``localhost``) only with
                   ``allow_remote_host`` (``hil run --allow-remote-host``, or
                   ``HIL_ALLOW_REMOTE_HOST=1`` for the processes it starts)
``udp_multicast:GROUP``  python-can's UDP multicast, e.g. ``udp_multicast:239.74.163.2``; only
                   inside a private network namespace (``HIL_NETNS=1``, set by
                   :mod:`tools.netns`, which ``hil run`` uses for it), hop limit 0
================  ==============================================================================

With no spec, python-can's own environment conventions are honoured: ``CAN_INTERFACE``,
``CAN_CHANNEL`` and ``CAN_CONFIG`` (a JSON object of extra keyword arguments); without those the
default is ``localbus``. Any error in a spec raises :class:`BusSpecError` with one line that says
what to write instead.
"""

from __future__ import annotations

import ipaddress
import json
import os
import socket
from dataclasses import dataclass, field
from urllib.parse import urlsplit

import can

DEFAULT_INTERFACE = "localbus"
SUPPORTED = ("localbus", "virtual", "socketcan", "remote", "udp_multicast")
ALLOW_REMOTE_HOST_ENV = "HIL_ALLOW_REMOTE_HOST"
"""Set to ``1`` (by ``hil run --allow-remote-host``) to let a remote bus URL name another host."""


class BusSpecError(ValueError):
    """A bus spec that cannot be opened here; the message is one line for the user."""


@dataclass(frozen=True)
class BusSpec:
    """A parsed bus spec: python-can interface name, channel and extra keyword arguments."""

    interface: str
    channel: str
    options: dict = field(default_factory=dict)

    def __str__(self) -> str:
        return f"{self.interface}:{self.channel}"

    @property
    def multiprocess(self) -> bool:
        """False for python-can's ``virtual`` bus, which only connects buses of one process."""
        return self.interface != "virtual"


def parse_spec(spec: str | None, default_channel: str = "hil",
               allow_remote_host: bool | None = None) -> BusSpec:
    """Parse ``spec`` (or the ``CAN_*`` environment when ``spec`` is empty) into a BusSpec.

    A ``remote`` URL whose host is not loopback is refused unless ``allow_remote_host``
    (None: ``$HIL_ALLOW_REMOTE_HOST`` is ``1``): frames would leave this machine, unencrypted
    and unauthenticated.
    """
    options: dict = {}
    if not spec:
        interface = os.environ.get("CAN_INTERFACE", DEFAULT_INTERFACE)
        channel = os.environ.get("CAN_CHANNEL", "")
        config = os.environ.get("CAN_CONFIG")
        if config:
            try:
                options = json.loads(config)
            except json.JSONDecodeError as exc:
                raise BusSpecError(f"CAN_CONFIG is not valid JSON: {exc.msg}") from None
            if not isinstance(options, dict):
                raise BusSpecError("CAN_CONFIG must be a JSON object of keyword arguments")
    else:
        interface, _, channel = spec.partition(":")
    interface = interface.strip().lower()
    channel = channel.strip()
    if interface not in SUPPORTED:
        raise BusSpecError(f"unknown CAN interface {interface!r} in {spec or 'CAN_INTERFACE'!r}; "
                           f"use one of: {', '.join(s + ':CHANNEL' for s in SUPPORTED)}")
    if interface == "remote":
        if channel and not channel.startswith(("ws://", "wss://")):
            raise BusSpecError(f"remote bus needs a websocket URL like remote:ws://127.0.0.1:54701/, "
                               f"got {channel!r}")
        if allow_remote_host is None:
            allow_remote_host = os.environ.get(ALLOW_REMOTE_HOST_ENV) == "1"
        if channel and not allow_remote_host:
            _check_loopback_url(channel)
    elif interface == "udp_multicast":
        channel = channel or "239.74.163.2"
        _check_multicast_group(channel)
    elif interface == "socketcan":
        channel = channel or "vcan0"
    elif interface == "localbus":
        from interfaces.can.localbus import bus_directory
        channel = channel or default_channel
        try:
            bus_directory(channel)
        except ValueError as exc:
            raise BusSpecError(str(exc)) from None
    else:
        channel = channel or default_channel
    return BusSpec(interface, channel, options)


def _check_loopback_url(url: str) -> None:
    try:
        host = urlsplit(url).hostname
    except ValueError as exc:
        raise BusSpecError(f"remote bus URL {url!r}: {exc}") from None
    if host == "localhost":
        return
    try:
        if host and ipaddress.ip_address(host).is_loopback:
            return
    except ValueError:
        pass  # a host name: never looked up, so never known to be this machine
    raise BusSpecError(f"remote bus URL {url!r}: host {host!r} is not this machine (127.0.0.1, ::1 or "
                       "localhost); CAN frames would cross the network unauthenticated: pass "
                       f"--allow-remote-host (or set {ALLOW_REMOTE_HOST_ENV}=1) if you mean it")


def _check_multicast_group(group: str) -> None:
    try:
        packed = socket.inet_pton(socket.AF_INET6 if ":" in group else socket.AF_INET, group)
    except OSError:
        raise BusSpecError(f"udp_multicast group {group!r} is not an IP address") from None
    is_multicast = (packed[0] >> 4) == 0xE if len(packed) == 4 else packed[0] == 0xFF
    if not is_multicast:
        raise BusSpecError(f"udp_multicast group {group!r} is not a multicast address")


def realtime_bus_options(spec: BusSpec, mode: str) -> dict:
    """Extra bus options for ``mode``: in realtime no node may block on a slow peer, so the
    localbus drops (and counts) frames to a full receive queue instead of waiting."""
    return {"send_timeout": 0.0} if mode == "realtime" and spec.interface == "localbus" else {}


def open_bus(spec: BusSpec, **extra) -> can.BusABC:
    """Open ``spec``; failures become one-line :class:`BusSpecError` messages."""
    kwargs = dict(spec.options)
    kwargs.update(extra)
    if spec.interface == "socketcan" and not _af_can_available():
        raise BusSpecError("socketcan needs kernel CAN (AF_CAN), which this machine lacks; "
                           "use the default localbus, or run on Linux with a vcan0 "
                           "('ip link add dev vcan0 type vcan && ip link set up vcan0')")
    if spec.interface == "udp_multicast":
        if os.environ.get("HIL_NETNS") != "1":
            raise BusSpecError("udp_multicast is only used inside a private network namespace "
                               "(it would put frames on the LAN); 'hil run --can udp_multicast:GROUP' "
                               "creates one, or set HIL_NETNS=1 inside your own")
        kwargs.setdefault("hop_limit", 0)
    if spec.interface == "remote" and not spec.channel:
        raise BusSpecError("remote bus needs a URL: remote:ws://127.0.0.1:PORT/")
    try:
        return can.Bus(interface=spec.interface, channel=spec.channel, **kwargs)
    except (can.CanError, OSError, ValueError, ImportError, TypeError) as exc:
        raise BusSpecError(f"cannot open CAN bus {spec}: {exc}") from None


def _af_can_available() -> bool:
    if not hasattr(socket, "AF_CAN"):
        return False
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
    except OSError:
        return False
    return True
