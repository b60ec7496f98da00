"""Several cameras, one picture: the team client's merge of detection frames.

A field is seen by several cameras, each sending its own ``SSL_DetectionFrame``
(``camera_id``) at the camera rate; their views overlap near the halfway line. The
client keeps the newest frame of each camera and, when asked, merges the frames captured
within one camera period (``window_s``, default 1/60 s) of the newest one:

* a robot (team, id) seen by several cameras becomes one sighting at the
  confidence-weighted mean position ``Σ cᵢ pᵢ / Σ cᵢ`` (plain mean when every cᵢ = 0),
  with the confidence-weighted circular mean heading ``atan2(Σ cᵢ sin θᵢ, Σ cᵢ cos θᵢ)``
  of the sightings that have one, the highest confidence, and the newest capture time;
* balls closer than ``ball_merge_m`` (0.1 m) to a ball already taken (most confident
  first) are merged into it the same way; the result is ordered by confidence.

Frames older than ``max_age_s`` (0.1 s) behind the newest are forgotten, so a camera that
stops sending stops contributing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from strategy.client_wire import BallSighting, CameraFrame, RobotSighting


@dataclass(frozen=True, slots=True)
class MergedRobot:
    """One robot after the merge.

    Attributes:
        sighting: the merged sighting (world frame, m, rad).
        t_capture_s: capture time of the newest frame that saw it, s (unix time).
        cameras: how many cameras saw it.
    """

    sighting: RobotSighting
    t_capture_s: float
    cameras: int


@dataclass(frozen=True, slots=True)
class MergedFrame:
    """The merged view of the field.

    Attributes:
        t_capture_s: capture time of the newest frame merged, s (unix time).
        camera_ids: the cameras whose frames were merged, ascending.
        robots: one per identity, sorted by (team, id).
        balls: merged balls, most confident first.
    """

    t_capture_s: float
    camera_ids: tuple[int, ...]
    robots: tuple[MergedRobot, ...]
    balls: tuple[BallSighting, ...]


def _weights(confidences: list[float]) -> list[float]:
    total = sum(confidences)
    if total <= 0.0:
        return [1.0 / len(confidences)] * len(confidences)
    return [c / total for c in confidences]


def merge_robots(sightings: list[RobotSighting]) -> RobotSighting:
    """One sighting from several of the same robot (module docstring)."""
    first = sightings[0]
    if len(sightings) == 1:
        return first
    w = _weights([s.confidence for s in sightings])
    x = sum(wi * s.x_m for wi, s in zip(w, sightings, strict=True))
    y = sum(wi * s.y_m for wi, s in zip(w, sightings, strict=True))
    with_heading = [(wi, s.theta_rad) for wi, s in zip(w, sightings, strict=True)
                    if s.theta_rad is not None]
    theta = None
    if with_heading:
        # Circular mean: uniform weights if the robot's sightings all had confidence 0.
        sw = sum(wi for wi, _ in with_heading) or 1.0
        sin_sum = sum(wi * math.sin(t) for wi, t in with_heading) / sw
        cos_sum = sum(wi * math.cos(t) for wi, t in with_heading) / sw
        theta = math.atan2(sin_sum, cos_sum)
    return RobotSighting(first.team, first.robot_id, x, y, theta,
                         max(s.confidence for s in sightings))


def merge_balls(balls: list[BallSighting], merge_m: float) -> tuple[BallSighting, ...]:
    """Balls within ``merge_m`` of a more confident one merged into it (module docstring)."""
    clusters: list[list[BallSighting]] = []
    for b in sorted(balls, key=lambda b: -b.confidence):
        for cluster in clusters:
            head = cluster[0]
            if math.hypot(b.x_m - head.x_m, b.y_m - head.y_m) < merge_m:
                cluster.append(b)
                break
        else:
            clusters.append([b])
    out = []
    for cluster in clusters:
        w = _weights([b.confidence for b in cluster])
        out.append(BallSighting(sum(wi * b.x_m for wi, b in zip(w, cluster, strict=True)),
                                sum(wi * b.y_m for wi, b in zip(w, cluster, strict=True)),
                                max(b.confidence for b in cluster)))
    return tuple(sorted(out, key=lambda b: -b.confidence))


class CameraMerge:
    """The newest frame of each camera, merged on request (module docstring).

    Args:
        window_s: frames captured within this long before the newest are merged, s.
        max_age_s: frames older than this behind the newest are forgotten, s.
        ball_merge_m: balls closer than this are one ball, m.
    """

    def __init__(self, window_s: float = 1.0 / 60.0, max_age_s: float = 0.1,
                 ball_merge_m: float = 0.1) -> None:
        if not (window_s >= 0.0 and max_age_s >= window_s and ball_merge_m >= 0.0):
            raise ValueError("need 0 <= window_s <= max_age_s and ball_merge_m >= 0")
        self.window_s = float(window_s)
        self.max_age_s = float(max_age_s)
        self.ball_merge_m = float(ball_merge_m)
        self._latest: dict[int, CameraFrame] = {}

    def add(self, frame: CameraFrame) -> bool:
        """Keep ``frame`` as its camera's newest; False (ignored) when that camera already
        sent a frame captured later (a reordered or replayed datagram)."""
        held = self._latest.get(frame.camera_id)
        if held is not None and frame.t_capture_s < held.t_capture_s:
            return False
        self._latest[frame.camera_id] = frame
        return True

    def merged(self) -> MergedFrame | None:
        """The merged view of the frames within ``window_s`` of the newest; None before any."""
        if not self._latest:
            return None
        newest = max(f.t_capture_s for f in self._latest.values())
        for cam in [c for c, f in self._latest.items()
                    if f.t_capture_s < newest - self.max_age_s]:
            del self._latest[cam]
        frames = sorted((f for f in self._latest.values()
                         if f.t_capture_s >= newest - self.window_s),
                        key=lambda f: f.camera_id)
        by_identity: dict[tuple[str, int], list[tuple[float, RobotSighting]]] = {}
        balls: list[BallSighting] = []
        for f in frames:
            for r in f.robots:
                by_identity.setdefault((r.team, r.robot_id), []).append((f.t_capture_s, r))
            balls.extend(f.balls)
        robots = tuple(MergedRobot(merge_robots([s for _, s in seen]),
                                   max(t for t, _ in seen), len(seen))
                       for _, seen in sorted(by_identity.items()))
        return MergedFrame(newest, tuple(f.camera_id for f in frames), robots,
                           merge_balls(balls, self.ball_merge_m))


__all__ = ["CameraMerge", "MergedFrame", "MergedRobot", "merge_balls", "merge_robots"]
