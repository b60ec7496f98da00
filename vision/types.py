"""What the vision stages hand each other: typed, frozen, SI (pixels where named).

Pixel coordinates are of the *distorted* input image (x right, y down, pixel
centres at integers) unless a field says otherwise; world coordinates are
the field frame of DESIGN.md §3 on the marker plane (robot height) for
robots and on the ball's centre plane for balls.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Blob:
    """A connected region of one colour class.

    Attributes:
        color: "blue" | "yellow" | "pink" | "green" | "orange".
        pixel_x, pixel_y: sub-pixel centroid, px.
        area_px: pixel count.
        x_m, y_m: centroid back-projected onto the marker plane, m (None
            without a calibration).
    """

    color: str
    pixel_x: float
    pixel_y: float
    area_px: float
    x_m: float | None = None
    y_m: float | None = None


@dataclass(frozen=True, slots=True)
class RobotDetection:
    """One robot pattern found in one frame.

    Attributes:
        team: "blue" or "yellow" (the centre dot's colour).
        robot_id: 0–15 from the ID table, or None when undecodable (a corner
            missing or a colour combination not in the table).
        pixel_x, pixel_y: pattern centre in the image, px.
        corner_colors: colour of each corner in (front left, front right,
            back left, back right) order, None where no dot was found.
        confidence: 0–1, how well the dots fit the standard pattern.
        x_m, y_m: pattern centre on the marker plane, m (None uncalibrated).
        theta_rad: heading fitted from all dots found, rad in [-π, π)
            (None uncalibrated, with fewer than two corners, when the corners
            found fit two slot assignments equally well — two diagonal
            corners, or two on one side — or when the rigid fit's RMS
            residual exceeds the pattern config's limit).
    """

    team: str
    robot_id: int | None
    pixel_x: float
    pixel_y: float
    corner_colors: tuple[str | None, str | None, str | None, str | None]
    confidence: float
    x_m: float | None = None
    y_m: float | None = None
    theta_rad: float | None = None


@dataclass(frozen=True, slots=True)
class BallDetection:
    """An orange ball.

    Attributes:
        pixel_x, pixel_y: centroid, px.
        area_px: pixel count.
        confidence: 0–1.
        x_m, y_m: on the plane at the ball's centre height, m (None uncalibrated).
    """

    pixel_x: float
    pixel_y: float
    area_px: float
    confidence: float
    x_m: float | None = None
    y_m: float | None = None


@dataclass(frozen=True, slots=True)
class FrameDetections:
    """Everything the detection stages found in one frame.

    Attributes:
        frame_index: index of the frame in its video (0 for a still image).
        t_s: capture time, s.
        robots: robot patterns, decoded or not.
        balls: balls.
        blobs: every marker-colour blob (for the tracker's recovery of robots
            whose pattern is incomplete).
        rejected_robots, rejected_balls: robots and balls found outside the field and
            left out of ``robots`` and ``balls`` (:func:`vision.detect.reject_off_field`).
    """

    frame_index: int
    t_s: float
    robots: tuple[RobotDetection, ...]
    balls: tuple[BallDetection, ...]
    blobs: tuple[Blob, ...]
    rejected_robots: int = 0
    rejected_balls: int = 0

    @property
    def rejected_off_field(self) -> int:
        """Robots and balls left out because they were outside the field."""
        return self.rejected_robots + self.rejected_balls


@dataclass(frozen=True, slots=True)
class Rejection:
    """A candidate the pipeline looked at and left out, and why (for people to check).

    Attributes:
        kind: "blob" (a colour region), "robot" (a team-colour dot or a fitted pattern)
            or "ball" (an orange blob).
        reason: why, in a few words ("too small", "off the field", ...).
        pixel_x, pixel_y: where, px (centroid or pattern centre).
        radius_px: its size in the image (a blob's equal-area radius), px.
        color: the blob's colour class, or None.
    """

    kind: str
    reason: str
    pixel_x: float
    pixel_y: float
    radius_px: float
    color: str | None = None


@dataclass(frozen=True, slots=True)
class TrackedRobot:
    """A robot's filtered state after one frame (the tracker's output).

    Attributes:
        team, robot_id: identity.
        x_m, y_m: position on the marker plane, m.
        theta_rad: heading, rad in [-π, π).
        vx_mps, vy_mps: velocity, m/s.
        omega_rad_s: yaw rate, rad/s.
        confidence: 0–1 (lower while coasting without a measurement).
        frames_missed: consecutive frames without a measurement (0 = seen now).
    """

    team: str
    robot_id: int
    x_m: float
    y_m: float
    theta_rad: float
    vx_mps: float
    vy_mps: float
    omega_rad_s: float
    confidence: float
    frames_missed: int
