"""UDP endpoints for the league's datagrams: multicast or unicast, IPv4.

* :func:`parse_address` — ``"224.5.23.2:10006"`` → ``Address("224.5.23.2", 10006)``,
  validated (IPv4 literal, port 1 .. 65535).
* :class:`UdpReceiver` — binds ``PORT`` and, for a multicast group, joins it on one
  interface (given by its IPv4 address); for a unicast address it binds that address.
  ``receive(timeout_s)`` waits at most that long (0: poll) and returns a
  :class:`Datagram` or None.
* :class:`UdpSender` — sends to one address; for a multicast group it sets the
  outgoing interface (``IP_MULTICAST_IF``), the TTL (``IP_MULTICAST_TTL``) and loop-back
  delivery to receivers on this host (``IP_MULTICAST_LOOP``).

Both default to the loopback interface 127.0.0.1 and TTL 0, which keeps multicast on
this host: a team publishing to its field network passes that network's interface
address and TTL 1. A port that is already taken raises :class:`PortInUseError`.
"""

from __future__ import annotations

import errno
import ipaddress
import select
import socket
import time
from dataclasses import dataclass
from typing import NamedTuple

LOOPBACK_INTERFACE = "127.0.0.1"
"""Default interface: multicast stays on this host."""
MAX_DATAGRAM_BYTES = 65535
"""Largest UDP datagram a receiver reads (anything longer is truncated by the kernel)."""


class AddressError(ValueError):
    """A ``HOST:PORT`` that is not an IPv4 address and port; the message is one line."""


class PortInUseError(OSError):
    """The address a receiver binds is taken by another socket; the message is one line."""


class Address(NamedTuple):
    """An IPv4 address and UDP port (a tuple, as the socket API takes it)."""

    host: str
    port: int

    @property
    def is_multicast(self) -> bool:
        """Whether ``host`` is a multicast group (224.0.0.0/4)."""
        return ipaddress.IPv4Address(self.host).is_multicast

    def __str__(self) -> str:
        return f"{self.host}:{self.port}"


def _ipv4(text: str, what: str) -> str:
    try:
        return str(ipaddress.IPv4Address(text))
    except ValueError:
        raise AddressError(f"{what} must be an IPv4 address such as 224.5.23.2, "
                           f"got {text!r}") from None


def parse_address(text: str) -> Address:
    """``"HOST:PORT"`` as an :class:`Address`; raises AddressError (host: an IPv4
    literal, no name lookup; port: 1 .. 65535)."""
    host, sep, port_text = str(text).strip().rpartition(":")
    if not sep or not host:
        raise AddressError(f"expected HOST:PORT such as 224.5.23.2:10006, got {text!r}")
    host = _ipv4(host, "the host")
    try:
        port = int(port_text)
    except ValueError:
        raise AddressError(f"the port must be an integer, got {port_text!r}") from None
    if not 1 <= port <= 65535:
        raise AddressError(f"the port must be in 1 .. 65535, got {port}")
    return Address(host, port)


@dataclass(frozen=True)
class Datagram:
    """One received datagram: its bytes, who sent it, and when (``time.time_ns()``,
    nanoseconds since the unix epoch, as SSL log files record it)."""

    payload: bytes
    sender: Address
    receive_time_ns: int


class UdpReceiver:
    """Receives datagrams sent to ``address`` (multicast: joined on ``interface``).

    A multicast receiver binds the group's port with ``SO_REUSEADDR`` (several programs
    on one host may listen to the same group) and joins the group on the interface
    whose IPv4 address is ``interface``. A unicast receiver binds ``address`` itself,
    exclusively. Use as a context manager, or call :meth:`close`.
    """

    def __init__(self, address: Address, interface: str = LOOPBACK_INTERFACE) -> None:
        self.address = Address(_ipv4(address.host, "the host"), int(address.port))
        self.interface = _ipv4(interface, "the interface")
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            if self.address.is_multicast:
                self._socket.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                self._bind((self.address.host, self.address.port))
                membership = (socket.inet_aton(self.address.host)
                              + socket.inet_aton(self.interface))
                self._socket.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP,
                                        membership)
            else:
                self._bind((self.address.host, self.address.port))
            self._socket.setblocking(False)
        except BaseException:
            self._socket.close()
            raise

    def _bind(self, where: tuple[str, int]) -> None:
        try:
            self._socket.bind(where)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortInUseError(errno.EADDRINUSE,
                                     f"UDP {where[0]}:{where[1]} is already in use by another "
                                     "program") from None
            raise

    @property
    def port(self) -> int:
        """The bound port (the one asked for; for port 0, the one the system chose)."""
        return int(self._socket.getsockname()[1])

    def fileno(self) -> int:
        """The socket's descriptor (for ``select``)."""
        return self._socket.fileno()

    def receive(self, timeout_s: float = 0.0) -> Datagram | None:
        """The next datagram, waiting at most ``timeout_s`` seconds (0: only what has
        already arrived); None when none came."""
        if timeout_s < 0:
            raise ValueError(f"timeout_s must be >= 0, got {timeout_s}")
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                payload, sender = self._socket.recvfrom(MAX_DATAGRAM_BYTES)
            except BlockingIOError:
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                select.select([self._socket], [], [], left)
                continue
            return Datagram(payload, Address(sender[0], int(sender[1])), time.time_ns())

    def close(self) -> None:
        """Leave the group (the kernel does it on close) and close the socket."""
        self._socket.close()

    def __enter__(self) -> UdpReceiver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class UdpSender:
    """Sends datagrams to ``address``.

    For a multicast group the datagrams leave through the interface whose IPv4 address
    is ``interface`` with time-to-live ``ttl`` (0: never beyond this host; 1: the local
    network), and are looped back to receivers on this host.
    """

    def __init__(self, address: Address, interface: str = LOOPBACK_INTERFACE,
                 ttl: int = 0) -> None:
        self.address = Address(_ipv4(address.host, "the host"), int(address.port))
        self.interface = _ipv4(interface, "the interface")
        if not 0 <= ttl <= 255:
            raise ValueError(f"ttl must be in 0 .. 255, got {ttl}")
        self.ttl = ttl
        self._socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        try:
            if self.address.is_multicast:
                self._socket.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF,
                                        socket.inet_aton(self.interface))
                self._socket.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, ttl)
                self._socket.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
        except BaseException:
            self._socket.close()
            raise

    def send(self, payload: bytes) -> int:
        """Send one datagram; returns the bytes sent."""
        return self._socket.sendto(payload, (self.address.host, self.address.port))

    def close(self) -> None:
        """Close the socket."""
        self._socket.close()

    def __enter__(self) -> UdpSender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
