"""Free loopback ports for tests that start servers (bound on 127.0.0.1 only)."""

from __future__ import annotations

import socket


def free_ports(n: int, kind: int = socket.SOCK_DGRAM) -> list[int]:
    """``n`` distinct ports the OS had free on 127.0.0.1 for sockets of ``kind``."""
    socks = [socket.socket(socket.AF_INET, kind) for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()
