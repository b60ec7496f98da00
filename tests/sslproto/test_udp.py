"""UDP endpoints on loopback only: unicast 127.0.0.1, multicast on the 127.0.0.1
interface with TTL 0; bounded in count (a few datagrams) and in time (2 s waits)."""

from __future__ import annotations

import socket

import pytest

from sslproto import defaults
from sslproto.udp import (
    Address,
    AddressError,
    PortInUseError,
    UdpReceiver,
    UdpSender,
    parse_address,
)

WAIT_S = 2.0
"""Longest wait for a datagram that should arrive (it comes in microseconds)."""
GROUP = "224.5.23.2"


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_parse_address():
    assert parse_address("224.5.23.2:10006") == ("224.5.23.2", 10006)
    assert parse_address(" 127.0.0.1:1 ").port == 1
    assert parse_address("224.5.23.1:10003").is_multicast
    assert not parse_address("127.0.0.1:10006").is_multicast
    assert str(parse_address("224.5.23.2:10006")) == "224.5.23.2:10006"
    for bad, why in [("224.5.23.2", "HOST:PORT"), (":10006", "HOST:PORT"),
                     ("vision:10006", "IPv4"), ("224.5.23.2:0", "1 .. 65535"),
                     ("224.5.23.2:65536", "1 .. 65535"), ("224.5.23.2:x", "integer"),
                     ("300.1.1.1:5", "IPv4"), ("[::1]:5", "IPv4")]:
        with pytest.raises(AddressError, match=why):
            parse_address(bad)


def test_defaults_are_the_leagues():
    assert parse_address("224.5.23.2:10006") == defaults.VISION
    assert parse_address("224.5.23.2:10020") == defaults.SIMULATOR_VISION
    assert parse_address("224.5.23.2:10010") == defaults.TRACKER
    assert parse_address("224.5.23.1:10003") == defaults.REFEREE
    assert (defaults.SIMULATOR_CONTROL_PORT, defaults.SIMULATOR_BLUE_PORT,
            defaults.SIMULATOR_YELLOW_PORT) == (10300, 10301, 10302)


def test_unicast_round_trip_and_timeout():
    address = Address("127.0.0.1", free_udp_port())
    with UdpReceiver(address) as rx, UdpSender(address) as tx:
        assert rx.receive(0.0) is None                    # nothing yet: poll returns
        assert rx.receive(0.01) is None
        for i in range(3):
            assert tx.send(b"packet %d" % i) == 8
        got = [rx.receive(WAIT_S) for _ in range(3)]
    assert [d.payload for d in got] == [b"packet 0", b"packet 1", b"packet 2"]
    assert all(d.sender.host == "127.0.0.1" for d in got)
    assert got[0].receive_time_ns <= got[2].receive_time_ns


def test_multicast_round_trip_on_loopback_with_ttl_0():
    address = Address(GROUP, free_udp_port())
    with UdpReceiver(address, interface="127.0.0.1") as a, \
            UdpReceiver(address, interface="127.0.0.1") as b, \
            UdpSender(address, interface="127.0.0.1", ttl=0) as tx:
        assert tx.ttl == 0
        tx.send(b"\x0a\x00")
        tx.send(b"second")
        assert [a.receive(WAIT_S).payload, a.receive(WAIT_S).payload] == [b"\x0a\x00", b"second"]
        assert [b.receive(WAIT_S).payload, b.receive(WAIT_S).payload] == [b"\x0a\x00", b"second"]
        assert a.receive(0.0) is None


def test_a_taken_unicast_port_is_a_clear_error():
    address = Address("127.0.0.1", free_udp_port())
    with UdpReceiver(address), pytest.raises(PortInUseError) as caught:
        UdpReceiver(address)
    message = str(caught.value)
    assert f"127.0.0.1:{address.port} is already in use" in message
    assert "\n" not in message


def test_bad_interface_and_ttl():
    with pytest.raises(AddressError, match="interface"):
        UdpSender(Address(GROUP, 10006), interface="lo")
    with pytest.raises(ValueError, match="ttl"):
        UdpSender(Address(GROUP, 10006), ttl=256)
    with pytest.raises(ValueError, match="timeout_s"), \
            UdpReceiver(Address("127.0.0.1", free_udp_port())) as rx:
        rx.receive(-1.0)
