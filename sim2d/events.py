"""What happened in a world: contacts and kicks, each with its tick."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Event:
    """A collision or a kick.

    Attributes:
        tick: base tick (840 Hz) at which it happened.
        t_s: ``tick / 840``, s.
        kind: "collision" (first contact of two bodies) or "kick".
        body_a: e.g. "blue/0", "yellow/3", "ball", "wall".
        body_b: the other body ("ball" for a kick).
        impulse_ns: magnitude of the contact impulse of that step (N·s), or
            the ball's momentum change for a kick.
    """

    tick: int
    t_s: float
    kind: str
    body_a: str
    body_b: str
    impulse_ns: float
