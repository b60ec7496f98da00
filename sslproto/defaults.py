"""The league's default addresses (what SSL-Vision, the game controller, trackers and
simulators use out of the box; each program lets a team change them)."""

from __future__ import annotations

from sslproto.udp import Address

VISION = Address("224.5.23.2", 10006)
"""SSL-Vision detections and geometry (``SSL_WrapperPacket``)."""
VISION_LEGACY = Address("224.5.23.2", 10005)
"""The 2010 vision format (legacy logs only)."""
SIMULATOR_VISION = Address("224.5.23.2", 10020)
"""A simulator's vision output (``SSL_WrapperPacket``), apart from a real SSL-Vision."""
ESTIMATES = Address("224.5.23.2", 10040)
"""Our simulator's heading estimates beside the truth (``HeadingEstimates``, our own
message, not a league format; a port no league program uses)."""
TRACKER = Address("224.5.23.2", 10010)
"""Tracked objects (``TrackerWrapperPacket``)."""
REFEREE = Address("224.5.23.1", 10003)
"""The game controller's referee packets (``Referee``)."""

SIMULATOR_CONTROL_PORT = 10300
"""UDP port of a simulator for ``SimulatorCommand`` (answer: ``SimulatorResponse``)."""
SIMULATOR_BLUE_PORT = 10301
"""UDP port of a simulator for the blue team's ``RobotControl``."""
SIMULATOR_YELLOW_PORT = 10302
"""UDP port of a simulator for the yellow team's ``RobotControl``."""

GC_AUTOREF_PORT = 10007
"""TCP port of the game controller for auto referees (length-delimited, :mod:`.framing`)."""
GC_TEAM_PORT = 10008
"""TCP port of the game controller for teams (length-delimited)."""
GC_REMOTE_CONTROL_PORT = 10011
"""TCP port of the game controller for a team's remote control (length-delimited)."""

__all__ = [
    "ESTIMATES",
    "GC_AUTOREF_PORT",
    "GC_REMOTE_CONTROL_PORT",
    "GC_TEAM_PORT",
    "REFEREE",
    "SIMULATOR_BLUE_PORT",
    "SIMULATOR_CONTROL_PORT",
    "SIMULATOR_VISION",
    "SIMULATOR_YELLOW_PORT",
    "TRACKER",
    "VISION",
    "VISION_LEGACY",
]
