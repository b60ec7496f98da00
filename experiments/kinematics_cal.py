"""Calibrating the drive kinematics: effective wheel radius r and contact distance R.

Encoder-only heading drifts because the as-built robot's effective wheel
radius and contact distance differ from the drawing (DESIGN.md §4: +1.5 %
and −1.8 %, a 3.4 % over-rotation). A team can measure both on its own
robot: drive it for ≈ 14 s under the overhead camera (turns in place both
ways, forward/back and sideways, gently enough not to slip), and compare
the wheel rotations its encoders counted with the motion the camera saw.

Model (eq. 1 with the wheel angles kept nominal). Wheel i's surface speed is
``r·ω_i = d_iᵀ·(vx, vy) + R·ω`` with ``d_i = (−sin φi, cos φi)``,
``φi = αi + 90°``; integrated over a window of camera frames::

    Δφ_i = a · d_iᵀ·Δs + b · Δθ,      a = 1/r,  b = R/r

where Δφ_i is the encoder-counted wheel rotation (rad), Δs the body-frame
displacement (right, forward; m) and Δθ the heading change (rad), both from
vision. Linear in (a, b): one least-squares fit over all windows and wheels,
then ``r = 1/a``, ``R = b/a``. Displacements are sums of frame-to-frame
steps each turned into the body frame at its mid heading, so no noisy pose
is differentiated; windows of several frames keep the camera noise (which
sits in the regressors, biasing the slope towards zero by about
noise²/signal²) far below the signal.

r and R are fitted in common for all wheels (the controller's
:class:`robot_ctrl.RobotParams` holds one radius; it could hold one R per
wheel, but that is not fitted: see :func:`scatter_limit`).

The simulator draws its as-built robot from the controller's configuration
(``World.add_robot`` → ``RobotBuild.draw(config.robot, ...)``), so a
calibrated configuration given to a new world would build a different
robot. :func:`same_robot_spec` compensates the build errors so the robot
stays the one that was calibrated; :func:`run_rotation_with_config` uses it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from experiments.lab import DEFAULT_LAB, Lab
from experiments.rig import VisionRig
from experiments.rotation import RotationTrial, run_rotation_trial
from robot_ctrl import ControllerConfig, MotionCommand, RobotParams, config_to_toml
from robot_ctrl.kinematics import OmniKinematics
from sim2d import RobotBuild, World
from sim2d.clock import BASE_RATE_HZ, CONTROL_PERIOD_TICKS

FRAME_STRIDE = 3
"""Vision processes every 3rd camera frame: 20 Hz, on the ticks of every 7th encoder read."""
WINDOW_FRAMES = 5
"""Processed frames per fitting window (0.25 s at 20 Hz)."""
MIN_WINDOWS = 12
"""Fewest moving windows a fit accepts."""
MIN_TURN_RAD = math.pi
"""The drive must turn at least this much in total (sum of |Δθ| over windows), rad."""
MIN_TRANSLATION_M = 0.3
"""The drive must translate at least this far in total (sum of |Δs|), m."""
MAX_CONDITION = 1e3
"""Largest condition number of the column-scaled design matrix."""
STILL_WHEEL_RAD = 0.01
"""A window in which no wheel turned more than this (≈ 10 counts) is at rest and not used."""
REJECT_SIGMA = 6.0
"""A window whose largest wheel residual exceeds this many robust σ is rejected (slip)."""

DRIVE_PARAMS = RobotParams(max_yaw_rate_rad_s=2.5, max_yaw_accel_rad_s2=8.0, max_accel_mps2=1.0)
"""Limits during the drive: 2.5 rad/s, 8 rad/s² (0.6 m/s² at the wheels), 1 m/s², well
inside the traction limit μ·g ≈ 7.8 m/s², so the wheels do not slip."""


@dataclass(frozen=True)
class DriveSegment:
    """One leg of the calibration drive, held for ``seconds``.

    Attributes:
        right_mps, forward_mps: robot-frame translation command, m/s.
        turn_rad: heading target relative to the start heading (unwrapped), rad.
        seconds: how long the command is held, s.
    """

    right_mps: float
    forward_mps: float
    turn_rad: float
    seconds: float


CALIBRATION_DRIVE: tuple[DriveSegment, ...] = (
    DriveSegment(0.0, 0.0, 0.0, 0.5),
    DriveSegment(0.0, 0.0, 2.0 * math.pi, 3.5),   # one turn counter-clockwise
    DriveSegment(0.0, 0.0, 0.0, 3.5),             # and back, clockwise
    DriveSegment(0.0, 0.4, 0.0, 1.5),             # forward ≈ 0.5 m
    DriveSegment(0.0, -0.4, 0.0, 1.5),            # back
    DriveSegment(0.4, 0.0, 0.0, 1.5),             # right
    DriveSegment(-0.4, 0.0, 0.0, 1.5),            # left
    DriveSegment(0.0, 0.0, 0.0, 0.5),
)
"""The default drive: 14 s at the lab centre, ending ≈ where it started."""


@dataclass(frozen=True)
class KinematicSamples:
    """Windows of the drive: what the encoders counted and what the camera saw.

    Attributes:
        wheel_rotation_rad: (n, w) encoder-counted wheel rotation Δφ_i per window, rad.
        body_displacement: (n, 3) body-frame (right m, forward m, Δθ rad) per window.
        frames: camera frames offered.
        frames_seen: frames in which the robot was found.
        frames_used: frames inside the windows returned.
    """

    wheel_rotation_rad: np.ndarray
    body_displacement: np.ndarray
    frames: int
    frames_seen: int
    frames_used: int


@dataclass(frozen=True)
class KinematicFit:
    """Least-squares r and R (see the module docstring) and how well they fit.

    Attributes:
        wheel_radius_m, wheel_distance_m: fitted r and R, m.
        wheel_radius_se_m, wheel_distance_se_m: their standard errors, m
            (from the residual variance and (XᵀX)⁻¹, propagated through
            r = 1/a, R = b/a; residuals taken as independent, though the
            four wheels of a window share its camera error and the
            per-wheel scatter is systematic).
        residual_rms_rad: RMS wheel-rotation residual per window, rad.
        windows_used: windows in the final fit.
        windows_rejected: moving windows rejected as outliers (slip).
        condition_number: of the column-scaled design matrix.
    """

    wheel_radius_m: float
    wheel_distance_m: float
    wheel_radius_se_m: float
    wheel_distance_se_m: float
    residual_rms_rad: float
    windows_used: int
    windows_rejected: int
    condition_number: float

    @property
    def residual_rms_mm(self) -> float:
        """The residual as wheel surface travel, ``r·rms``, mm."""
        return 1000.0 * self.wheel_radius_m * self.residual_rms_rad


@dataclass(frozen=True)
class KinematicCalibration:
    """The result of one calibration drive.

    Attributes:
        seed: the robot (build and sensors) that was driven.
        fit: the fitted values, errors and residual.
        frames, frames_seen, frames_used: camera frames processed, in which
            the robot was found, and inside the windows used.
        nominal: the robot parameters the drive started from.
        config: ``nominal`` configuration with r and R replaced by the fit.
    """

    seed: int
    fit: KinematicFit
    frames: int
    frames_seen: int
    frames_used: int
    nominal: RobotParams
    config: ControllerConfig

    @property
    def wheel_radius_m(self) -> float:
        """Fitted effective wheel radius r, m."""
        return self.fit.wheel_radius_m

    @property
    def wheel_distance_m(self) -> float:
        """Fitted effective contact distance R, m."""
        return self.fit.wheel_distance_m


def drive_directions(wheel_angles_deg: tuple[float, ...]) -> np.ndarray:
    """(w, 2) drive directions ``d_i = (−sin φi, cos φi)``, φi = αi + 90°, robot frame
    (right, forward)."""
    phi = np.radians(np.asarray(wheel_angles_deg, dtype=np.float64) + 90.0)
    return np.column_stack([-np.sin(phi), np.cos(phi)])


def samples_from_series(t_s: np.ndarray, poses: np.ndarray, log_tick: np.ndarray,
                        wheel_speeds_mps: np.ndarray, wheel_radius_m: float,
                        window_frames: int = WINDOW_FRAMES) -> KinematicSamples:
    """Cut a drive into windows of ``window_frames`` frame steps.

    Args:
        t_s: camera frame times, s (multiples of 1/840 s).
        poses: (n, 3) world (x_m, y_m, theta_rad) per frame, NaN where unseen.
        log_tick: control-period ticks of the encoder log.
        wheel_speeds_mps: (k, w) encoder speeds as logged (counts converted with
            ``wheel_radius_m``), each the rotation over the period ending at its tick.
        wheel_radius_m: the radius the robot's driver converted counts with, m.
        window_frames: frame steps per window; windows with an unseen frame are dropped.

    Wheel rotation: ``Φ_i(tick) = Σ v_i·T / r`` over the log up to that tick,
    linearly interpolated at frame ticks between reads. Displacement: frame
    steps ``δs = Rot(−θ_mid)·δp`` (right = (sin θ, −cos θ), forward = (cos θ,
    sin θ)) and ``δθ = wrap(θ₁ − θ₀)``, summed over the window.
    """
    t = np.asarray(t_s, dtype=np.float64)
    pose = np.asarray(poses, dtype=np.float64)
    speeds = np.asarray(wheel_speeds_mps, dtype=np.float64)
    ticks = np.asarray(log_tick, dtype=np.float64)
    if window_frames < 1:
        raise ValueError(f"window_frames: must be >= 1, got {window_frames!r}")
    if pose.ndim != 2 or pose.shape != (len(t), 3):
        raise ValueError(f"poses: need shape ({len(t)}, 3), got {pose.shape}")
    if speeds.ndim != 2 or speeds.shape[0] != len(ticks):
        raise ValueError("wheel_speeds_mps: needs one row per log tick")
    seen = np.all(np.isfinite(pose), axis=1)
    frames_seen = int(np.count_nonzero(seen))
    if frames_seen == 0:
        raise ValueError(f"robot not seen: vision found it in none of {len(t)} frames")
    if len(t) < window_frames + 1:
        raise ValueError(f"too few frames: {len(t)} (a window needs {window_frames + 1})")
    frame_tick = np.round(t * BASE_RATE_HZ)
    if len(ticks) < 2 or frame_tick[0] < ticks[0] or frame_tick[-1] > ticks[-1]:
        raise ValueError("wheel_speeds_mps: the encoder log does not cover the frames")
    period_s = CONTROL_PERIOD_TICKS / BASE_RATE_HZ
    cumulative = np.cumsum(speeds * (period_s / wheel_radius_m), axis=0)
    phi = np.column_stack([np.interp(frame_tick, ticks, cumulative[:, i])
                           for i in range(speeds.shape[1])])
    theta = pose[:, 2]
    d_theta = np.angle(np.exp(1j * np.diff(theta)))
    mid = theta[:-1] + 0.5 * d_theta
    dx, dy = np.diff(pose[:, 0]), np.diff(pose[:, 1])
    steps = np.column_stack([np.sin(mid) * dx - np.cos(mid) * dy,
                             np.cos(mid) * dx + np.sin(mid) * dy, d_theta])
    count = (len(t) - 1) // window_frames
    rotation, displacement = [], []
    used = np.zeros(len(t), dtype=bool)
    for k in range(count):
        lo, hi = k * window_frames, (k + 1) * window_frames
        if not np.all(seen[lo:hi + 1]):
            continue
        displacement.append(steps[lo:hi].sum(axis=0))
        rotation.append(phi[hi] - phi[lo])
        used[lo:hi + 1] = True
    nw = speeds.shape[1]
    return KinematicSamples(np.array(rotation).reshape(-1, nw),
                            np.array(displacement).reshape(-1, 3), len(t), frames_seen,
                            int(np.count_nonzero(used)))


def _solve(design: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    params, *_ = np.linalg.lstsq(design, target, rcond=None)
    return params, target - design @ params


def fit_kinematics(samples: KinematicSamples, wheel_angles_deg: tuple[float, ...],
                   reject_sigma: float = REJECT_SIGMA) -> KinematicFit:
    """Fit ``Δφ_i = a·d_iᵀ·Δs + b·Δθ`` over all windows and wheels (module docstring).

    Windows at rest are left out; after a first fit, windows whose largest
    wheel residual exceeds ``reject_sigma`` robust σ (1.4826·MAD of all
    residuals) are dropped as slip and the fit is repeated once.

    Raises ValueError: too few moving windows, a drive that turns or
    translates too little, or a design too ill-conditioned to separate a and b.
    """
    rot = np.asarray(samples.wheel_rotation_rad, dtype=np.float64)
    disp = np.asarray(samples.body_displacement, dtype=np.float64)
    directions = drive_directions(tuple(wheel_angles_deg))
    nw = len(directions)
    if rot.ndim != 2 or rot.shape[1] != nw or disp.shape != (rot.shape[0], 3):
        raise ValueError(f"samples: need (n, {nw}) wheel rotations and (n, 3) displacements")
    moving = np.max(np.abs(rot), axis=1, initial=0.0) > STILL_WHEEL_RAD
    rot, disp = rot[moving], disp[moving]
    if len(rot) < MIN_WINDOWS:
        raise ValueError(f"too few frames: {len(rot)} moving windows, needs {MIN_WINDOWS}")

    def design_of(d: np.ndarray) -> np.ndarray:
        # rows wheel-major: [d_iᵀ·Δs, Δθ] for every window, wheel after wheel
        return np.vstack([np.column_stack([d[:, :2] @ directions[i], d[:, 2]])
                          for i in range(nw)])

    def check(d: np.ndarray) -> float:
        turned = float(np.sum(np.abs(d[:, 2])))
        moved = float(np.sum(np.hypot(d[:, 0], d[:, 1])))
        if turned < MIN_TURN_RAD:
            raise ValueError(f"ill-conditioned drive: it turns {turned:.2f} rad in total, "
                             f"needs {MIN_TURN_RAD:.2f} (turn in place both ways)")
        if moved < MIN_TRANSLATION_M:
            raise ValueError(f"ill-conditioned drive: it translates {moved:.2f} m in total, "
                             f"needs {MIN_TRANSLATION_M:.2f} (drive forward and sideways)")
        x = design_of(d)
        cond = float(np.linalg.cond(x / np.linalg.norm(x, axis=0)))
        if not cond < MAX_CONDITION:
            raise ValueError(f"ill-conditioned drive: turning and translating are not "
                             f"separable (condition number {cond:.3g})")
        return cond

    cond = check(disp)
    params, res = _solve(design_of(disp), rot.T.reshape(-1))
    # slip: a window whose worst wheel is off by > reject_sigma robust σ (1.4826·MAD)
    per_window = np.max(np.abs(res.reshape(nw, -1)), axis=0)
    sigma = 1.4826 * float(np.median(np.abs(res - np.median(res))))
    keep = per_window <= reject_sigma * max(sigma, 1e-9)
    rejected = int(np.count_nonzero(~keep))
    if rejected:
        rot, disp = rot[keep], disp[keep]
        if len(rot) < MIN_WINDOWS:
            raise ValueError(f"too few frames: {len(rot)} windows left after rejecting "
                             f"{rejected} as slip, needs {MIN_WINDOWS}")
        cond = check(disp)
        params, res = _solve(design_of(disp), rot.T.reshape(-1))
    design = design_of(disp)
    a, b = (float(v) for v in params)
    if not (a > 0 and b > 0):
        raise ValueError(f"fit: non-physical a = 1/r = {a:.4g}, b = R/r = {b:.4g} "
                         "(wheel order or angles wrong?)")
    dof = max(len(res) - 2, 1)
    # Cov(a, b) = σ²·(XᵀX)⁻¹,  σ² = RSS / (n − 2)
    cov = float(res @ res) / dof * np.linalg.inv(design.T @ design)
    # r = 1/a: ∂r/∂a = −1/a²;  R = b/a: ∇R = (−b/a², 1/a)
    grad_r = np.array([-1.0 / a**2, 0.0])
    grad_big_r = np.array([-b / a**2, 1.0 / a])
    return KinematicFit(1.0 / a, b / a, math.sqrt(grad_r @ cov @ grad_r),
                        math.sqrt(grad_big_r @ cov @ grad_big_r),
                        math.sqrt(float(np.mean(res**2))), len(rot), rejected, cond)


def calibrated_config(base: ControllerConfig, fit: KinematicFit) -> ControllerConfig:
    """``base`` with its wheel radius and (common) contact distance replaced by the fit."""
    robot = replace(base.robot, wheel_radius_m=fit.wheel_radius_m,
                    wheel_distance_m=fit.wheel_distance_m)
    return replace(base, robot=robot)


def record_drive(world: World, rig: VisionRig, team: str, robot_id: int,
                 drive: tuple[DriveSegment, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run ``drive`` with the camera on: frame times (s), vision poses and truth poses
    ((n, 3) world x_m, y_m, theta_rad; vision NaN where unseen)."""
    start = world.robot_controller(team, robot_id).heading_unwrapped_rad
    times: list[float] = []
    seen: list[tuple[float, float, float]] = []
    truth: list[tuple[float, float, float]] = []
    for seg in drive:
        world.command(team, robot_id, MotionCommand(seg.right_mps, seg.forward_mps,
                                                    start + seg.turn_rad,
                                                    heading_unwrapped=True))
        series = rig.track(team, robot_id, seg.seconds)
        times += series.t_s
        seen += series.vision
        truth += series.truth
    return (np.array(times), np.array(seen).reshape(-1, 3), np.array(truth).reshape(-1, 3))


def calibrate_kinematics(seed: int, config: ControllerConfig | None = None, *,
                         drive: tuple[DriveSegment, ...] = CALIBRATION_DRIVE,
                         from_truth: bool = False,
                         lab: Lab = DEFAULT_LAB) -> KinematicCalibration:
    """Drive an as-built robot (built from ``seed``) on the lab floor and fit r and R.

    ``config``: the robot's configuration (default nominal); the drive runs
    with it but with the gentler limits of :data:`DRIVE_PARAMS`, and the
    result is ``config`` with r and R replaced. ``from_truth`` fits against
    simulator truth at the camera's frame times instead of vision (a
    diagnostic: what camera noise costs). Raises ValueError on bad data.
    """
    base = config if config is not None else lab.robot
    drive_robot = replace(base.robot, max_yaw_rate_rad_s=DRIVE_PARAMS.max_yaw_rate_rad_s,
                          max_yaw_accel_rad_s2=DRIVE_PARAMS.max_yaw_accel_rad_s2,
                          max_accel_mps2=DRIVE_PARAMS.max_accel_mps2)
    world = lab.world(seed)
    lab.add_robot(world, "blue", 0, 0.0, 0.0, 0.0, "fusion",
                  config=replace(base, robot=drive_robot))
    rig = lab.rig(world, seed, vision=not from_truth)
    rig.frame_stride = 1 if from_truth else FRAME_STRIDE
    t_s, seen, truth = record_drive(world, rig, "blue", 0, drive)
    if from_truth:
        keep = np.arange(len(t_s)) % FRAME_STRIDE == 0  # the frames vision would process
        t_s, seen = t_s[keep], truth[keep]
    log = world.robot_log("blue", 0)
    samples = samples_from_series(t_s, seen, log.tick, log.wheel_speeds_mps,
                                  drive_robot.wheel_radius_m)
    fit = fit_kinematics(samples, base.robot.wheel_angles_deg)
    return KinematicCalibration(seed, fit, samples.frames, samples.frames_seen,
                                samples.frames_used, base.robot, calibrated_config(base, fit))


def calibration_toml(cal: KinematicCalibration) -> str:
    """The calibrated configuration as robot_ctrl TOML (:func:`robot_ctrl.config_to_toml`),
    headed by comments saying where r and R came from."""
    f = cal.fit
    head = [
        "# smallsize calibrate-kinematics: wheel radius and contact distance fitted from a",
        f"# {cal.frames_used}-frame camera drive (robot seed {cal.seed}):",
        f"#   r = {1000 * f.wheel_radius_m:.4f} ± {1000 * f.wheel_radius_se_m:.4f} mm "
        f"(nominal {1000 * cal.nominal.wheel_radius_m:.4f})",
        f"#   R = {1000 * f.wheel_distance_m:.4f} ± {1000 * f.wheel_distance_se_m:.4f} mm "
        f"(nominal {1000 * float(np.mean(cal.nominal.wheel_distances_m)):.4f})",
        f"#   residual {f.residual_rms_mm:.3f} mm RMS of wheel travel per window",
        "",
    ]
    return "\n".join(head) + config_to_toml(cal.config)


def write_calibration(cal: KinematicCalibration, path: str | Path) -> Path:
    """Write :func:`calibration_toml` to ``path`` (folders created) atomically — a temporary
    beside it, renamed when complete (:func:`experiments.outputs.write_text`); returns the
    path."""
    from experiments.outputs import write_text

    return write_text(path, calibration_toml(cal))


# ----------------------------------------------------------------- simulator truth


def simulated_build(seed: int, drawing: RobotParams | None = None,
                    lab: Lab = DEFAULT_LAB) -> RobotBuild:
    """The as-built robot the lab world of ``seed`` makes from ``drawing`` (default
    ``lab.robot.robot``), as :func:`calibrate_kinematics` drives it (simulator truth)."""
    world = lab.world(seed)
    plan = drawing if drawing is not None else lab.robot.robot
    lab.add_robot(world, "blue", 0, 0.0, 0.0, 0.0, "fusion", config=replace(lab.robot, robot=plan))
    return world.robot_build("blue", 0)


def effective_kinematics(build: RobotBuild) -> tuple[float, float]:
    """The common (r, R) that best describe a build's per-wheel geometry, m.

    Simulator truth (a team does not know it). Fitting the model to exact
    per-wheel data ``Δφ_i = (d_iᵀ·Δs + R_i·Δθ)/r_i`` over motions that turn
    and translate independently gives, to first order in the angle errors,
    ``a = mean(1/r_i)`` and ``b = mean(R_i/r_i)``: ``r = 1/mean(1/r_i)``,
    ``R = r·mean(R_i/r_i)``.
    """
    radii = np.asarray(build.wheel_radii_m)
    dist = np.asarray(build.wheel_distances_m)
    r = 1.0 / float(np.mean(1.0 / radii))
    return r, r * float(np.mean(dist / radii))


def scatter_limit(build: RobotBuild, params: RobotParams) -> float:
    """Relative yaw-rate error left in a pure rotation by per-wheel scatter, for a
    controller with ``params`` (simulator truth).

    In a turn at ω wheel i rolls at ``ω_i = (R_i/r_i)·ω``; the encoder yaw
    (eq. 2's ω row p) reads ``ω̂ = r·Σ p_i·ω_i``, so the error is
    ``r·Σ p_i·R_i/r_i − 1``. With common r, R the butterfly's weights
    ``p_i·R`` are 0.29/0.21/0.21/0.29, not ¼: the error is what a per-wheel R
    could still remove.
    """
    weights = np.asarray(OmniKinematics.from_params(params).D_pinv[2])
    ratio = np.asarray(build.wheel_distances_m) / np.asarray(build.wheel_radii_m)
    return float(params.wheel_radius_m * weights @ ratio - 1.0)


def run_rotation_with_config(target_deg: float, mode: str, seed: int,
                             config: ControllerConfig, vision: bool = False,
                             drawing: RobotParams | None = None) -> RotationTrial:
    """:func:`experiments.rotation.run_rotation_trial` with the robot running ``config``
    but built, as before, from ``drawing`` (default nominal :class:`RobotParams`):
    the build errors are compensated (:func:`same_robot_spec`) so the same
    seed is the same physical robot.
    """
    plan = drawing if drawing is not None else RobotParams()
    return run_rotation_trial(target_deg, mode, seed, vision=vision, config=config,
                              lab=replace(DEFAULT_LAB, design=plan))


@dataclass(frozen=True)
class KinematicVerification:
    """Encoder-only rotation by ``target_deg`` with nominal and calibrated kinematics.

    Attributes:
        seed: the robot.
        target_deg: the turn, degrees.
        nominal: the trial with nominal r and R.
        calibrated: the trial with the fitted r and R, same physical robot.
        improvement: |nominal error| / |calibrated error| (truth; inf when 0).
        predicted_nominal_deg, predicted_calibrated_deg: the turn error the
            build's kinematics predict, ``target·(1/(1 + e) − 1)`` with e from
            :func:`scatter_limit` (simulator truth): for the calibrated robot,
            what per-wheel scatter leaves.
    """

    seed: int
    target_deg: float
    nominal: RotationTrial
    calibrated: RotationTrial
    improvement: float
    predicted_nominal_deg: float
    predicted_calibrated_deg: float


def verify_calibration(cal: KinematicCalibration, target_deg: float = 360.0,
                       vision: bool = False) -> KinematicVerification:
    """Rotate the calibrated robot encoder-only by ``target_deg``, nominal vs calibrated."""
    base = replace(cal.config, robot=cal.nominal)
    nominal = run_rotation_with_config(target_deg, "encoder", cal.seed, base, vision,
                                       drawing=cal.nominal)
    calibrated = run_rotation_with_config(target_deg, "encoder", cal.seed, cal.config, vision,
                                          drawing=cal.nominal)
    build = simulated_build(cal.seed, cal.nominal)

    def predicted(params: RobotParams) -> float:
        return float(target_deg) * (1.0 / (1.0 + scatter_limit(build, params)) - 1.0)

    err = abs(calibrated.truth_error_deg)
    return KinematicVerification(cal.seed, float(target_deg), nominal, calibrated,
                                 abs(nominal.truth_error_deg) / err if err > 0 else math.inf,
                                 predicted(cal.nominal), predicted(cal.config.robot))
