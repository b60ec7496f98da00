"""Robot tracker: one Kalman filter per robot over the detections of each frame.

State of each robot (world frame of DESIGN.md §3, marker plane)::

    x = [x, y, vx, vy, θ, ω]ᵀ      (m, m, m/s, m/s, rad unwrapped, rad/s)

Constant-velocity model with white, piecewise-constant accelerations (the
model of filterpy's ``Q_discrete_white_noise``), per axis pair (p, v), filtered by
:class:`LinearKalman`::

    x[k+1] = F x[k] + w,    F_axis = [[1, dt], [0, 1]],
    Q_axis = σa² [[dt⁴/4, dt³/2], [dt³/2, dt²]]

with σa the linear acceleration noise for x and y and the angular one for θ.
``dt`` comes from the frames' timestamps, so dropped or skipped frames only
lengthen one prediction. Measurement ``z = [x, y, θ]`` (``H`` picks x, y, θ);
the measured heading is first moved to the 2π branch nearest the predicted
(unwrapped) heading, so the innovation is the wrapped difference and the
state heading never jumps at ±π.

Association per frame (SSL-Vision-like identity, plus what SSL-Vision lacks):

1. predict every track to the frame's time; drop tracks not measured for
   longer than ``timeout_s``;
2. decoded detections (team + robot ID) update the track of that identity;
   several detections of one identity → the one nearest the prediction, if
   within the gate ``gate_m + gate_speed_mps · (time since last measurement)``;
   an identity seen only outside its gate for ``reacquire_frames`` frames in
   a row re-initialises the track there (a robot moved by hand); a new
   identity starts a track;
3. undecoded detections (a corner dot hidden, ``robot_id is None``) of a team
   update a not-yet-updated track of that team when they lie within its gate,
   their heading is within ``heading_gate_rad`` of its prediction, and every
   visible corner colour matches the track's ID in the ID table (nearest
   pairs first, one detection per track); an undecoded detection without a
   heading (fewer than two corners) is too ambiguous and is not used;
4. tracks without a measurement coast (prediction only); their confidence
   falls linearly from the last measured confidence to 0 at ``timeout_s``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robot_ctrl.angles import wrap
from vision.pattern import ID_TABLE
from vision.types import FrameDetections, RobotDetection, TrackedRobot

_DIM_X = 6
_DIM_Z = 3
_H = np.array([[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
               [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
               [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]])
"""Measurement matrix: z = [x, y, θ]."""

_TIME_EPS_S = 1e-9
"""Tolerance on timestamps (ties, timeouts)."""


@dataclass(frozen=True, slots=True)
class TrackerConfig:
    """Noise figures and gates of :class:`RobotTracker` (SI units).

    Attributes:
        accel_sigma_mps2: σ of the white linear acceleration, m/s² (SSL robots
            are commanded at 3–4 m/s², DESIGN.md §4).
        yaw_accel_sigma_rad_s2: σ of the white angular acceleration, rad/s²
            (a turn to 5 rad/s within 0.5 s; the wheels' 3–4 m/s² at R = 0.08 m
            would allow up to ≈ 45 rad/s²).
        position_sigma_m: σ of a measured centre position, m (centre-dot
            centroid ≈ 0.1–0.3 px at ≈ 6 mm/px, plus calibration residue).
        heading_sigma_rad: σ of a measured heading, rad (0.5°: four corner
            dots 65 mm from the centre, each good to ≈ 1 mm; the pipeline's
            end-to-end heading RMS on the simulated camera is ≤ 0.5°).
        initial_speed_sigma_mps: σ of the unknown velocity of a new track, m/s.
        initial_yaw_rate_sigma_rad_s: σ of the unknown yaw rate of a new track, rad/s.
        gate_m: association gate around the predicted position, m (less than
            two robot radii would be too tight for a hard collision; more than
            a robot diameter still separates robots, which are ≥ 0.18 m apart).
        gate_speed_mps: gate growth per second without a measurement, m/s.
        heading_gate_rad: largest |heading − prediction| for recovering an
            undecoded detection, rad.
        reacquire_frames: frames in a row that an identity is seen only
            outside its gate before its track restarts there.
        recovered_confidence_scale: factor on the confidence of a detection
            recovered by consistency (its ID is inferred, not read).
    """

    accel_sigma_mps2: float = 4.0
    yaw_accel_sigma_rad_s2: float = 10.0
    position_sigma_m: float = 0.002
    heading_sigma_rad: float = math.radians(0.5)
    initial_speed_sigma_mps: float = 2.0
    initial_yaw_rate_sigma_rad_s: float = 10.0
    gate_m: float = 0.2
    gate_speed_mps: float = 4.0
    heading_gate_rad: float = math.radians(40.0)
    reacquire_frames: int = 3
    recovered_confidence_scale: float = 0.8

    def __post_init__(self) -> None:
        for name in ("accel_sigma_mps2", "yaw_accel_sigma_rad_s2", "position_sigma_m",
                     "heading_sigma_rad", "initial_speed_sigma_mps",
                     "initial_yaw_rate_sigma_rad_s", "gate_m", "heading_gate_rad"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name}: must be a positive number, got {value!r}")
        if not (math.isfinite(self.gate_speed_mps) and self.gate_speed_mps >= 0.0):
            raise ValueError(f"gate_speed_mps: must be >= 0, got {self.gate_speed_mps!r}")
        if self.reacquire_frames < 1:
            raise ValueError(f"reacquire_frames: must be >= 1, got {self.reacquire_frames!r}")
        if not 0.0 <= self.recovered_confidence_scale <= 1.0:
            raise ValueError("recovered_confidence_scale: must be in [0, 1], got "
                             f"{self.recovered_confidence_scale!r}")


# ------------------------------------------------------------------ the filter
#
# filterpy's ``KalmanFilter`` arithmetic with numpy only: importing ``filterpy.kalman``
# imports ``scipy.stats``, which alone took about a second of every start-up.

class LinearKalman:
    """A linear Kalman filter with state ``x`` (n × 1) and covariance ``P`` (n × n)::

        predict(F, Q):   x ← F x,                 P ← F P Fᵀ + Q
        update(z):       y = z − H x               (innovation)
                         S = H P Hᵀ + R,  K = P Hᵀ S⁻¹
                         x ← x + K y
                         P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ   (Joseph form: symmetric
                                                                and positive for any K)

    Every product is taken in filterpy's ``KalmanFilter`` order (``dot(dot(F, P), F.T)``,
    ``PHT = dot(P, H.T)``, ``S⁻¹`` by ``numpy.linalg.inv``), so it gives filterpy's
    floats bit for bit (a test runs both).

    Args:
        x: initial state, (n, 1).
        P: initial covariance, (n, n).
        H: measurement matrix, (m, n).
        R: measurement noise covariance, (m, m).
    """

    __slots__ = ("H", "P", "R", "_eye", "x")

    def __init__(self, x: np.ndarray, P: np.ndarray, H: np.ndarray, R: np.ndarray) -> None:
        self.x = np.asarray(x, dtype=np.float64)
        self.P = np.asarray(P, dtype=np.float64)
        self.H = np.asarray(H, dtype=np.float64)
        self.R = np.asarray(R, dtype=np.float64)
        n = self.x.shape[0]
        if self.x.shape != (n, 1) or self.P.shape != (n, n) or self.H.shape[1] != n or \
                self.R.shape != (self.H.shape[0], self.H.shape[0]):
            raise ValueError(f"LinearKalman: inconsistent shapes x {self.x.shape}, "
                             f"P {self.P.shape}, H {self.H.shape}, R {self.R.shape}")
        self._eye = np.eye(n)

    def predict(self, F: np.ndarray, Q: np.ndarray) -> None:
        """One step of the model ``x[k+1] = F x[k] + w``, ``w ~ N(0, Q)``."""
        # x = Fx
        self.x = np.dot(F, self.x)
        # P = FPF' + Q  (filterpy scales FPF' by its fading factor α² = 1: the same floats)
        self.P = np.dot(np.dot(F, self.P), F.T) + Q

    def update(self, z: np.ndarray) -> None:
        """Fuse a measurement ``z`` (m × 1) of ``H x`` with noise ``R``."""
        H, R = self.H, self.R
        # y = z - Hx
        y = z - np.dot(H, self.x)
        PHT = np.dot(self.P, H.T)
        # S = HPH' + R, K = PH'S^-1
        S = np.dot(H, PHT) + R
        K = np.dot(PHT, np.linalg.inv(S))
        # x = x + Ky
        self.x = self.x + np.dot(K, y)
        # P = (I-KH)P(I-KH)' + KRK'  (Joseph form)
        I_KH = self._eye - np.dot(K, H)
        self.P = np.dot(np.dot(I_KH, self.P), I_KH.T) + np.dot(np.dot(K, R), K.T)


def white_acceleration_q(dt_s: float, var: float) -> np.ndarray:
    """``var · [[dt⁴/4, dt³/2], [dt³/2, dt²]]``: the noise of a (position, rate) pair
    under piecewise-constant white acceleration of variance ``var`` over ``dt_s``
    (filterpy's ``Q_discrete_white_noise(dim=2)``, the same floats)."""
    dt = dt_s
    return np.array([[.25 * dt ** 4, .5 * dt ** 3],
                     [.5 * dt ** 3, dt ** 2]]) * var


# ---------------------------------------------------------------- pure math


def constant_velocity_model(dt_s: float, accel_sigma_mps2: float,
                            yaw_accel_sigma_rad_s2: float) -> tuple[np.ndarray, np.ndarray]:
    """``(F, Q)`` of the state ``[x, y, vx, vy, θ, ω]`` over ``dt_s`` seconds.

    ``F`` integrates each velocity into its position; ``Q`` is the
    piecewise-constant white-acceleration noise ``σ² [[dt⁴/4, dt³/2], [dt³/2, dt²]]``
    of each (position, rate) pair (filterpy's ``Q_discrete_white_noise``).
    """
    F = np.eye(_DIM_X)
    F[0, 2] = F[1, 3] = F[4, 5] = dt_s
    Q = np.zeros((_DIM_X, _DIM_X))
    q_lin = white_acceleration_q(dt_s, accel_sigma_mps2 ** 2)
    q_yaw = white_acceleration_q(dt_s, yaw_accel_sigma_rad_s2 ** 2)
    for (p, v), q in (((0, 2), q_lin), ((1, 3), q_lin), ((4, 5), q_yaw)):
        Q[np.ix_([p, v], [p, v])] = q
    return F, Q


@functools.lru_cache(maxsize=64)
def _cached_model(dt_s: float, accel_sigma_mps2: float,
                  yaw_accel_sigma_rad_s2: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`constant_velocity_model`, computed once per (dt, σ, σ_yaw) — a frame's
    tracks and every frame of a steady camera share one — and read-only."""
    F, Q = constant_velocity_model(dt_s, accel_sigma_mps2, yaw_accel_sigma_rad_s2)
    F.flags.writeable = False
    Q.flags.writeable = False
    return F, Q


def nearest_branch(angle_rad: float, reference_rad: float) -> float:
    """``angle_rad`` moved by a multiple of 2π to within π of ``reference_rad``.

    ``reference + wrap(angle − reference)``: the unwrapped measurement whose
    innovation against an unwrapped prediction is the wrapped difference.
    """
    return reference_rad + wrap(angle_rad - reference_rad)


def corners_consistent(corner_colors: Sequence[str | None], robot_id: int) -> bool:
    """True when every visible corner colour matches ``robot_id``'s row of the ID table.

    ``corner_colors`` is in (front left, front right, back left, back right)
    order with None for a corner whose dot was not found.
    """
    expected = ID_TABLE[robot_id]
    return all(seen is None or seen == want
               for seen, want in zip(corner_colors, expected, strict=True))


# ------------------------------------------------------------------ tracker


class _Track:
    """Mutable state of one robot's track (private to the tracker)."""

    __slots__ = ("confidence_measured", "kf", "rejected_streak", "robot_id", "t_measured_s",
                 "t_state_s", "team")

    def __init__(self, team: str, robot_id: int, kf: LinearKalman, t_s: float,
                 confidence: float) -> None:
        self.team = team
        self.robot_id = robot_id
        self.kf = kf
        self.t_state_s = t_s
        self.t_measured_s = t_s
        self.confidence_measured = confidence
        self.rejected_streak = 0

    @property
    def position(self) -> np.ndarray:
        return self.kf.x[:2, 0]

    @property
    def heading_unwrapped(self) -> float:
        return float(self.kf.x[4, 0])


def _check_calibrated(detection: RobotDetection, frame_index: int) -> None:
    if detection.x_m is None or detection.y_m is None or (
            detection.robot_id is not None and detection.theta_rad is None):
        raise ValueError(
            f"RobotTracker needs calibrated detections (x_m, y_m, theta_rad): frame "
            f"{frame_index} has a {detection.team} robot at pixel "
            f"({detection.pixel_x:.1f}, {detection.pixel_y:.1f}) without world coordinates; "
            "run the vision pipeline with a CameraCalibration")


class RobotTracker:
    """Filtered robot poses from per-frame detections (see the module docstring).

    Args:
        frame_period_s: nominal camera period, s; converts the time since a
            track's last measurement into ``frames_missed``.
        timeout_s: a track not measured for longer than this is dropped, s.
        config: noise figures and gates (defaults: :class:`TrackerConfig`).
    """

    def __init__(self, frame_period_s: float = 1.0 / 60.0, timeout_s: float = 0.5,
                 config: TrackerConfig | None = None) -> None:
        if not (math.isfinite(frame_period_s) and frame_period_s > 0.0):
            raise ValueError(f"frame_period_s: must be a positive number, got {frame_period_s!r}")
        if not (math.isfinite(timeout_s) and timeout_s > 0.0):
            raise ValueError(f"timeout_s: must be a positive number, got {timeout_s!r}")
        self.frame_period_s = float(frame_period_s)
        self.timeout_s = float(timeout_s)
        self.config = config if config is not None else TrackerConfig()
        c = self.config
        self._R = np.diag([c.position_sigma_m ** 2, c.position_sigma_m ** 2,
                           c.heading_sigma_rad ** 2])
        self._tracks: dict[tuple[str, int], _Track] = {}
        self._t_s: float | None = None

    def reset(self) -> None:
        """Forget every track and the clock."""
        self._tracks.clear()
        self._t_s = None

    # ------------------------------------------------------------- one frame

    def update(self, detections: FrameDetections) -> tuple[TrackedRobot, ...]:
        """Advance to ``detections.t_s``, fold in the frame's robots, return every live track.

        Raises:
            ValueError: a detection without world coordinates (uncalibrated
                pipeline) or a timestamp earlier than the previous frame's.
        """
        for det in detections.robots:
            _check_calibrated(det, detections.frame_index)
        t_s = float(detections.t_s)
        if not math.isfinite(t_s):
            raise ValueError(f"frame {detections.frame_index}: t_s must be finite, got {t_s!r}")
        if self._t_s is not None and t_s < self._t_s - _TIME_EPS_S:
            raise ValueError(f"frame {detections.frame_index}: t_s = {t_s:.6f} s is earlier "
                             f"than the previous frame's {self._t_s:.6f} s")
        self._t_s = t_s if self._t_s is None else max(t_s, self._t_s)

        self._predict_all(t_s)
        updated: set[tuple[str, int]] = set()
        self._associate_decoded(detections.robots, t_s, updated)
        self._recover_undecoded(detections.robots, t_s, updated)
        # Tracks in neither step coast: their state is the prediction alone.
        return tuple(self._output(track, t_s) for _, track in sorted(self._tracks.items()))

    # ------------------------------------------------------------- the steps

    def _predict_all(self, t_s: float) -> None:
        c = self.config
        for key in list(self._tracks):
            track = self._tracks[key]
            if t_s - track.t_measured_s > self.timeout_s + _TIME_EPS_S:
                del self._tracks[key]
                continue
            dt_s = t_s - track.t_state_s
            if dt_s > _TIME_EPS_S:
                F, Q = _cached_model(dt_s, c.accel_sigma_mps2, c.yaw_accel_sigma_rad_s2)
                track.kf.predict(F=F, Q=Q)
                track.t_state_s = t_s

    def _gate_m(self, track: _Track, t_s: float) -> float:
        return self.config.gate_m + self.config.gate_speed_mps * (t_s - track.t_measured_s)

    def _associate_decoded(self, robots: Sequence[RobotDetection], t_s: float,
                           updated: set[tuple[str, int]]) -> None:
        by_identity: dict[tuple[str, int], list[RobotDetection]] = {}
        for det in robots:
            if det.robot_id is not None:
                by_identity.setdefault((det.team, det.robot_id), []).append(det)
        for key, dets in by_identity.items():
            track = self._tracks.get(key)
            if track is None:
                best = max(dets, key=lambda d: d.confidence)
                self._tracks[key] = self._new_track(key, best, t_s)
                updated.add(key)
                continue
            pos = track.position
            dists = [math.hypot(d.x_m - pos[0], d.y_m - pos[1]) for d in dets]
            i = int(np.argmin(dists))
            if dists[i] <= self._gate_m(track, t_s):
                self._measure(track, dets[i], t_s, dets[i].confidence)
                updated.add(key)
                continue
            track.rejected_streak += 1
            if track.rejected_streak >= self.config.reacquire_frames:
                self._tracks[key] = self._new_track(key, dets[i], t_s)
                updated.add(key)

    def _recover_undecoded(self, robots: Sequence[RobotDetection], t_s: float,
                           updated: set[tuple[str, int]]) -> None:
        c = self.config
        pairs: list[tuple[float, int, tuple[str, int]]] = []
        for j, det in enumerate(robots):
            if det.robot_id is not None or det.theta_rad is None:
                continue
            for key, track in self._tracks.items():
                if key in updated or track.team != det.team:
                    continue
                pos = track.position
                dist = math.hypot(det.x_m - pos[0], det.y_m - pos[1])
                if dist > self._gate_m(track, t_s):
                    continue
                if abs(wrap(det.theta_rad - track.heading_unwrapped)) > c.heading_gate_rad:
                    continue
                if not corners_consistent(det.corner_colors, track.robot_id):
                    continue
                pairs.append((dist, j, key))
        used: set[int] = set()
        for _, j, key in sorted(pairs):
            if j in used or key in updated:
                continue
            det = robots[j]
            self._measure(self._tracks[key], det, t_s,
                          det.confidence * c.recovered_confidence_scale)
            used.add(j)
            updated.add(key)

    # ---------------------------------------------------------------- filters

    def _new_track(self, key: tuple[str, int], det: RobotDetection, t_s: float) -> _Track:
        c = self.config
        x = np.array([[det.x_m], [det.y_m], [0.0], [0.0], [det.theta_rad], [0.0]],
                     dtype=np.float64)
        P = np.diag([c.position_sigma_m ** 2, c.position_sigma_m ** 2,
                     c.initial_speed_sigma_mps ** 2, c.initial_speed_sigma_mps ** 2,
                     c.heading_sigma_rad ** 2, c.initial_yaw_rate_sigma_rad_s ** 2])
        kf = LinearKalman(x, P, _H.copy(), self._R.copy())
        return _Track(key[0], key[1], kf, t_s, det.confidence)

    def _measure(self, track: _Track, det: RobotDetection, t_s: float,
                 confidence: float) -> None:
        # z = [x, y, θ on the branch of the predicted heading]; innovation y = z − Hx.
        theta = nearest_branch(float(det.theta_rad), track.heading_unwrapped)
        track.kf.update(np.array([[det.x_m], [det.y_m], [theta]], dtype=np.float64))
        track.t_measured_s = t_s
        track.rejected_streak = 0
        track.confidence_measured = float(confidence)

    def _output(self, track: _Track, t_s: float) -> TrackedRobot:
        age_s = max(0.0, t_s - track.t_measured_s)
        x = track.kf.x[:, 0]
        decay = max(0.0, 1.0 - age_s / self.timeout_s)
        return TrackedRobot(
            team=track.team, robot_id=track.robot_id,
            x_m=float(x[0]), y_m=float(x[1]), theta_rad=wrap(float(x[4])),
            vx_mps=float(x[2]), vy_mps=float(x[3]), omega_rad_s=float(x[5]),
            confidence=min(1.0, max(0.0, track.confidence_measured * decay)),
            frames_missed=round(age_s / self.frame_period_s))
