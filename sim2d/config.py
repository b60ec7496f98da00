"""Simulator parameters as one TOML file: the robot as built, its sensors, the ball, the camera.

A team models *its* robot by editing a file, not code. The file mirrors the
parameter dataclasses section by section, keys are the dataclass field names
(which carry the units), and every key is optional::

    [robot.chassis]          # sim2d.robot.ChassisParams
    mass_kg = 2.7
    [robot.errors]           # sim2d.robot.AsBuiltErrors
    radius_mean = 0.02
    [sensors.gyro]           # sim2d.sensors.GyroParams
    noise_density_rad_s_rthz = 0.0012
    [camera]                 # sim2d.camera.CameraParams
    camera_xyz_m = [0.0, 0.0, 3.5]

``smallsize sim config dump`` writes every key with its default, a comment
from the dataclass docstring and its allowed range; ``smallsize sim config
check FILE`` validates one.

Every value read from a file must make physical sense, not just have the right
type: :data:`SIM_LIMITS` gives the allowed range of every key with the reason,
and :func:`check_sim_config` adds the checks that involve several keys (a
chassis's inertia against its mass and radius, the motor's damping against the
840 Hz tick, the camera's memory per frame, its field of view and a lens
distortion the renderer can invert, the sensors' sample periods against the
world's schedule). A value outside them raises ``ValueError`` naming its key
path, so ``sim config check`` refuses (exit 2) whatever the simulator would
refuse, or silently get wrong, later.

How a :class:`SimConfig` reaches the simulator::

    cfg = load_sim_config("my_robot_sim.toml")
    world = world_from_config(Field.lab(), seed, cfg)   # World(..., sensors=cfg.sensors,
                                                        #       ball=cfg.ball)
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, spec=cfg.robot)   # chassis, drive, errors
    rig = VisionRig(world, camera=cfg.camera)   # or CameraRecorder(world, cfg.camera)

The sensors and the ball belong to the world (every robot carries the same
sensor models); the robot spec is per robot (``add_robot(spec=...)``); the
camera is a :class:`~sim2d.camera.CameraParams` handed to whatever renders
frames. The controller's own configuration (the *nominal* values the robot
believes, :mod:`robot_ctrl.params`) is a separate file, passed as
``add_robot(config=...)``: the difference between the two is the robot's
mechanical error.

The mapping is generic (:mod:`sim2d.toml_mapping`: any frozen dataclass of
numbers, booleans, strings, tuples, unions and nested dataclasses; floats
written with ``repr`` so that a dump reads back bit for bit).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, is_dataclass
from pathlib import Path
from typing import Any

from robot_ctrl.limits import Limit
from sim2d.ball import BALL_LIMITS, BallParams
from sim2d.camera.model import CameraParams
from sim2d.clock import BASE_RATE_HZ, COMPASS_PERIOD_TICKS, CONTROL_PERIOD_TICKS, DT_S
from sim2d.robot import SimRobotSpec
from sim2d.toml_mapping import dataclass_from_table, dataclass_to_toml, join_key
from sim2d.world import SensorSuite, World
from vision.field import MAX_ROBOT_HEIGHT_M, MAX_ROBOT_RADIUS_M, Field

__all__ = [
    "MAX_CAMERA_SIDE_PX",
    "MAX_FRAME_BYTES",
    "MAX_NOISE_BANK_BYTES",
    "SIM_LIMITS",
    "SimConfig",
    "check_sim_config",
    "dataclass_from_table",
    "dataclass_to_toml",
    "load_sim_config",
    "sim_config_from_toml",
    "sim_config_to_toml",
    "world_from_config",
]

@dataclass(frozen=True)
class SimConfig:
    """Everything a team changes to model its robot, sensors and camera in the simulator.

    Attributes:
        robot: the robot as built: chassis, drive train, mechanical errors
            (``World.add_robot(spec=...)``).
        sensors: gyro, compass and encoder models of every robot of a world.
        ball: the ball and its carpet friction.
        camera: the overhead camera: placement, lens, imperfections.
    """

    robot: SimRobotSpec = field(default_factory=SimRobotSpec)
    sensors: SensorSuite = field(default_factory=SensorSuite)
    ball: BallParams = field(default_factory=BallParams)
    camera: CameraParams = field(default_factory=CameraParams)


# ---------------------------------------------------------------- physical limits

_TWO_PI = 2.0 * math.pi
_INF = math.inf

MAX_CAMERA_SIDE_PX = 4096
"""Largest image width or height, px (machine-vision sensors over SSL fields: ≤ 2448 px)."""

MAX_FRAME_BYTES = 3 * 2448 * 2048
"""Largest BGR frame, bytes (15.0 MB, a 5-megapixel 2448 × 2048 camera). The renderer
holds about 220 bytes of working maps per pixel (measured: 100 MB at 780 × 580), so a
frame at this limit needs ≈ 1.1 GB; 100 000 × 100 000 px would need 2.2 TB."""

MAX_NOISE_BANK_BYTES = 256 * 2**20
"""Largest camera noise bank (2 × noise_bank_frames × frame bytes), bytes (256 MiB)."""

SIM_LIMITS: dict[str, Limit] = {
    # robot.chassis (sim2d.robot.ChassisParams)
    "robot.chassis.mass_kg": Limit(0.5, 10.0, "SSL robots weigh 1.5–3.5 kg; below 0.5 kg four "
                                   "drives do not fit, above 10 kg they cannot move it"),
    "robot.chassis.radius_m": Limit(0.03, 0.15, f"the rules allow {MAX_ROBOT_RADIUS_M} m; up to "
                                    "0.15 m for larger lab robots"),
    "robot.chassis.front_flat_m": Limit(0.0, 0.15, "inside the chassis: also < radius_m",
                                        low_open=True),
    "robot.chassis.height_m": Limit(0.02, 0.3, f"the rules allow {MAX_ROBOT_HEIGHT_M} m; the "
                                    "marker plane must lie well below the camera"),
    "robot.chassis.yaw_inertia_kgm2": Limit(0.0, 1.0, "also 0.1·m·r² ≤ I ≤ m·r²: no body of "
                                            "mass m within radius r has more than m·r², and the "
                                            "wheel units at the rim alone give ≈ 0.1·m·r²",
                                            low_open=True),
    "robot.chassis.elasticity": Limit(0.0, 1.0, "a restitution above 1 creates energy"),
    "robot.chassis.friction": Limit(0.0, 2.0, "plastic and aluminium shells: μ ≈ 0.2–0.6; no "
                                    "dry contact reaches 2"),
    # robot.drive (sim2d.robot.DriveParams)
    "robot.drive.torque_constant_nm_per_a": Limit(0.0, 1.0, "SSL drive motors: 0.01–0.05 N·m/A",
                                                  low_open=True),
    "robot.drive.resistance_ohm": Limit(0.01, 100.0, "small brushless windings: 0.1–10 Ω"),
    "robot.drive.current_limit_a": Limit(0.0, 100.0, "SSL motor drivers: 2–20 A",
                                         low_open=True),
    "robot.drive.gear_ratio": Limit(0.5, 50.0, "direct drive (1) to 50:1; SSL drives 1–5"),
    "robot.drive.supply_v": Limit(0.0, 60.0, "SSL robots: 12–25 V; 60 V is the extra-low-"
                                  "voltage safety limit", low_open=True),
    "robot.drive.rotor_inertia_kgm2": Limit(0.0, 1e-3, "a 50 W rotor is ≈ 1e-5 kg·m²; also the "
                                            "motor-damping check below", low_open=True),
    "robot.drive.wheel_inertia_kgm2": Limit(0.0, 1e-3, "a 40 g omni wheel is ≈ 2e-5 kg·m²; also "
                                            "the motor-damping check below", low_open=True),
    "robot.drive.viscous_nms": Limit(0.0, 0.1, "bearing and gear drag at the wheel "
                                     "(default 2e-4 N·m·s)"),
    "robot.drive.coulomb_nm": Limit(0.0, 1.0, "also below the motor's stall torque at the wheel "
                                    "(else the wheel never turns)"),
    "robot.drive.mu_drive": Limit(0.0, 2.0, "rubber on carpet: 0.5–1.2 (grSim 0.8)",
                                  low_open=True),
    "robot.drive.mu_lateral": Limit(0.0, 2.0, "also ≤ mu_drive: the rollers of an omni wheel "
                                    "slide more easily than the wheel drives"),
    # robot.errors (sim2d.robot.AsBuiltErrors)
    "robot.errors.radius_mean": Limit(-0.5, 0.5, "relative; real builds differ by a few %",
                                      low_open=True, high_open=True),
    "robot.errors.radius_std": Limit(0.0, 0.1, "relative scatter per wheel (machining: < 1 %)"),
    "robot.errors.distance_mean": Limit(-0.5, 0.5, "relative; real builds differ by a few %",
                                        low_open=True, high_open=True),
    "robot.errors.distance_std": Limit(0.0, 0.1, "relative scatter per wheel"),
    "robot.errors.angle_std_deg": Limit(0.0, 10.0, "mounting scatter (default 0.5°)"),
    # sensors.gyro (sim2d.sensors.GyroParams)
    "sensors.gyro.noise_density_rad_s_rthz": Limit(0.0, 0.1, "ADXRS610: 8.7e-4 rad/s/√Hz; "
                                                   "0.1 is 100 times worse than any MEMS gyro"),
    "sensors.gyro.bias_random_walk_rad_s_rts": Limit(0.0, 0.01, "MEMS: of order 1e-4 rad/s/√s"),
    "sensors.gyro.turn_on_bias_std_rad_s": Limit(0.0, 0.5, "untrimmed MEMS nulls are within "
                                                 "±3 °/s (0.05 rad/s)"),
    "sensors.gyro.scale_factor_error_std": Limit(0.0, 0.2, "relative; MEMS parts: < 3 %"),
    "sensors.gyro.saturation_rad_s": Limit(0.0, _INF, "a range; inf: no saturation",
                                           low_open=True),
    "sensors.gyro.sample_period_s": Limit(0.0, 1.0, f"must be the controller period, "
                                          f"{CONTROL_PERIOD_TICKS} ticks of {BASE_RATE_HZ} Hz: "
                                          "the world samples the gyro once per control period "
                                          "and the noise is scaled with this period",
                                          low_open=True),
    # sensors.compass (sim2d.sensors.CompassParams)
    "sensors.compass.horizontal_field_ut": Limit(0.0, 100.0, "the earth's field is at most "
                                                 "≈ 65 µT", low_open=True),
    "sensors.compass.north_angle_rad": Limit(-_TWO_PI, _TWO_PI, "an angle: at most one turn"),
    "sensors.compass.deviation_amplitude_deg": Limit(0.0, 20.0, "the compass model's range",
                                                     high_open=True),
    "sensors.compass.hard_iron_fraction": Limit(0.0, 1.0, "a share of the deviation"),
    "sensors.compass.noise_ut": Limit(0.0, 10.0, "HMC6352: ≈ 0.13 µT; 10 µT is 20° of heading "
                                      "noise"),
    "sensors.compass.output_step_rad": Limit(0.0, math.radians(10.0), "HMC6352: 0.1°; at most "
                                             "10°"),
    "sensors.compass.disturbance_ut_per_a": Limit(0.0, 10.0, "≈ 0.3 µT/A at the compass"),
    "sensors.compass.sample_period_s": Limit(0.0, 1.0, f"must be the compass period, "
                                             f"{COMPASS_PERIOD_TICKS} ticks of {BASE_RATE_HZ} Hz "
                                             "(20 Hz): the world samples the compass on that "
                                             "schedule", low_open=True),
    # sensors.encoders (sim2d.sensors.EncoderParams)
    "sensors.encoders.counts_per_motor_rev": Limit(1, 2**20, "up to a 20-bit encoder"),
    "sensors.encoders.gear_ratio": Limit(0.5, 50.0, "as the drive's gear (1 if the encoder sits "
                                         "on the wheel)"),
    # camera (sim2d.camera.CameraParams)
    "camera.width_px": Limit(16, MAX_CAMERA_SIDE_PX, "machine-vision cameras over SSL fields "
                           f"have ≤ 2448 px a side; also at most {MAX_FRAME_BYTES / 1e6:.1f} MB "
                           "per BGR frame"),
    "camera.height_px": Limit(16, MAX_CAMERA_SIDE_PX, "machine-vision cameras over SSL fields "
                           f"have ≤ 2448 px a side; also at most {MAX_FRAME_BYTES / 1e6:.1f} MB "
                           "per BGR frame"),
    "camera.period_ticks": Limit(1, BASE_RATE_HZ, "an integer number of 840 Hz ticks, from "
                                 "840 fps to 1 fps"),
    "camera.focal_px": Limit(1.0, 1e6, "also a horizontal field of view of 1°–170°",
                             low_open=False),
    "camera.camera_xyz_m": Limit(-20.0, 20.0, "within 20 m of the field centre; z also above "
                                 "0.5 m"),
    "camera.yaw_rad": Limit(-_TWO_PI, _TWO_PI, "an angle: at most one turn"),
    "camera.tilt_rad": Limit(-math.pi / 2, math.pi / 2, "the optical axis must point down at "
                             "the floor", low_open=True, high_open=True),
    "camera.dist_coeffs": Limit(-5.0, 5.0, "exactly 5 (k1 k2 p1 p2 k3); |p1|, |p2| ≤ 0.05; the "
                                "radial distortion must grow monotonically to the image corner "
                                "(else it cannot be undone)"),
    "camera.principal_offset_px": Limit(-float(MAX_CAMERA_SIDE_PX), float(MAX_CAMERA_SIDE_PX),
                                        "also within half the image: the principal point lies "
                                        "in the image"),
    "camera.imperfections.noise_std_dn": Limit(0.0, 64.0, "σ in 0–255 digital numbers"),
    "camera.imperfections.noise_bank_frames": Limit(1, 64, "also the noise bank's memory "
                                                    f"({MAX_NOISE_BANK_BYTES // 2**20} MiB)"),
    "camera.imperfections.blur_sigma_px": Limit(0.0, 20.0, "a defocused lens blurs a few px"),
    "camera.imperfections.vignetting": Limit(0.0, 1.0, "a relative loss", high_open=True),
    "camera.imperfections.light_spots": Limit(0, 64, "ceiling lights"),
    "camera.imperfections.light_spot_gain": Limit(0.0, 2.0, "relative brightening"),
    "camera.imperfections.color_gain_std": Limit(0.0, 0.5, "relative white-balance error"),
    "camera.imperfections.shade_jitter_dn": Limit(0.0, 64.0, "σ in digital numbers"),
    # ball (sim2d.ball.BallParams; the dataclass checks the same ranges)
    **{f"ball.{name}": Limit(lo, hi, "see sim2d.ball.BallParams")
       for name, (lo, hi, _unit) in BALL_LIMITS.items()},
}
"""Allowed range of every key of the simulator's TOML file (a tuple key: of each element),
with the reason. :func:`check_sim_config` applies it and the checks across keys."""


def _leaves(obj: Any, path: str = "") -> list[tuple[str, Any]]:
    """(key path, value) of every non-dataclass field, depth first."""
    out: list[tuple[str, Any]] = []
    for f in fields(obj):
        if not f.init:
            continue
        value = getattr(obj, f.name)
        key = join_key(path, f.name)
        if is_dataclass(value):
            out.extend(_leaves(value, key))
        else:
            out.append((key, value))
    return out


def _fail(keys: str, message: str, got: Any) -> ValueError:
    return ValueError(f"{keys}: {message}, got {got!r}")


def check_sim_config(cfg: SimConfig) -> None:
    """Raise ValueError naming the key path unless every value is within
    :data:`SIM_LIMITS` and the keys agree with each other and with the simulator.

    Checks across keys:

    * chassis: ``front_flat_m < radius_m``; ``0.1·m·r² ≤ yaw_inertia_kgm2 ≤ m·r²``;
    * drive: the motor's mechanical time constant ``J_w / (g²·kt²/R + b)``
      (``J_w = g²·J_rotor + J_wheel``) is at least one 1/840 s tick, else the
      simulator's explicit motor step oscillates and diverges (a NaN wheel
      angle); ``coulomb_nm`` below the stall torque ``g·kt·I_max``;
      ``mu_lateral ≤ mu_drive``;
    * sensors: the gyro's ``sample_period_s`` is the controller period
      (6 ticks) and the compass's the compass period (42 ticks), since the
      world samples them on those ticks;
    * camera: a BGR frame of at most :data:`MAX_FRAME_BYTES`; a noise bank of
      at most :data:`MAX_NOISE_BANK_BYTES`; a horizontal field of view of
      1°–170°; the principal point inside the image; z of the camera above
      0.5 m; 5 distortion coefficients, tangential ones at most 0.05, and a
      radial distortion that grows monotonically out to the image corner.

    A numeric key without a row in :data:`SIM_LIMITS` (a field added later)
    must at least be finite.
    """
    for key, value in _leaves(cfg):
        items = value if isinstance(value, tuple) else (value,)
        numbers = [v for v in items if isinstance(v, (int, float)) and not isinstance(v, bool)]
        limit = SIM_LIMITS.get(key)
        name = key.rsplit(".", 1)[-1]
        for v in numbers:
            if limit is not None and not limit.holds(v):
                raise _fail(key, f"must be within {limit.text(name)} ({limit.reason})", value)
            if limit is None and not math.isfinite(v):
                raise _fail(key, "must be finite", value)
    ch, dr = cfg.robot.chassis, cfg.robot.drive
    if not ch.front_flat_m < ch.radius_m:
        raise _fail("robot.chassis.front_flat_m, robot.chassis.radius_m",
                    f"front_flat_m must be smaller than radius_m = {ch.radius_m:g}",
                    ch.front_flat_m)
    mr2 = ch.mass_kg * ch.radius_m ** 2
    if not 0.1 * mr2 <= ch.yaw_inertia_kgm2 <= mr2:
        raise _fail("robot.chassis.yaw_inertia_kgm2, robot.chassis.mass_kg, "
                    "robot.chassis.radius_m",
                    f"yaw_inertia_kgm2 must be within 0.1·m·r² = {0.1 * mr2:.3g} and "
                    f"m·r² = {mr2:.3g} kg·m² for "
                    f"mass_kg = {ch.mass_kg:g} and radius_m = {ch.radius_m:g} (no body of that "
                    "mass within that radius has more; the wheel units at the rim alone give "
                    "≈ 0.1·m·r²)", ch.yaw_inertia_kgm2)
    j_wheel = dr.inertia_at_wheel_kgm2
    damping = dr.gear_ratio ** 2 * dr.torque_constant_nm_per_a ** 2 / dr.resistance_ohm
    tau_s = j_wheel / (damping + dr.viscous_nms)
    if tau_s < DT_S:
        raise _fail(", ".join(f"robot.drive.{k}" for k in (
                        "rotor_inertia_kgm2", "wheel_inertia_kgm2", "gear_ratio",
                        "torque_constant_nm_per_a", "resistance_ohm", "viscous_nms")),
                    f"the motor's mechanical time constant J_w/(g²·kt²/R + b) is "
                    f"{tau_s * 1e3:.3g} ms, shorter than one 840 Hz tick ({DT_S * 1e3:.3g} ms): "
                    "the simulator's motor step would oscillate and diverge (more inertia, "
                    "less kt or gear, or more resistance)",
                    (dr.rotor_inertia_kgm2, dr.wheel_inertia_kgm2, dr.gear_ratio,
                     dr.torque_constant_nm_per_a, dr.resistance_ohm, dr.viscous_nms))
    stall_nm = dr.gear_ratio * dr.torque_constant_nm_per_a * dr.current_limit_a
    if not dr.coulomb_nm < stall_nm:
        raise _fail("robot.drive.coulomb_nm, robot.drive.gear_ratio, "
                    "robot.drive.torque_constant_nm_per_a, robot.drive.current_limit_a",
                    f"coulomb_nm must be below the motor's stall torque at the "
                    f"wheel, g·kt·I_max = {stall_nm:.3g} N·m (else the wheel never turns)",
                    dr.coulomb_nm)
    if not dr.mu_lateral <= dr.mu_drive:
        raise _fail("robot.drive.mu_lateral, robot.drive.mu_drive",
                    f"mu_lateral must be at most mu_drive = {dr.mu_drive:g} (an "
                    "omni wheel's rollers slide more easily than the wheel drives)",
                    dr.mu_lateral)
    for key, period_s, ticks in (
            ("sensors.gyro.sample_period_s", cfg.sensors.gyro.sample_period_s,
             CONTROL_PERIOD_TICKS),
            ("sensors.compass.sample_period_s", cfg.sensors.compass.sample_period_s,
             COMPASS_PERIOD_TICKS)):
        if abs(period_s * BASE_RATE_HZ - ticks) > 1e-9 * ticks:
            raise _fail(key, f"must be {ticks} ticks of {BASE_RATE_HZ} Hz = {ticks}/"
                        f"{BASE_RATE_HZ} s = {ticks / BASE_RATE_HZ!r} s, the period on which "
                        "the world samples this sensor", period_s)
    _check_camera(cfg.camera)


def _check_camera(cam: CameraParams) -> None:
    w, h = cam.width_px, cam.height_px
    frame = 3 * w * h
    if frame > MAX_FRAME_BYTES:
        raise _fail("camera.width_px, camera.height_px",
                    f"a {w} × {h} BGR frame is {frame / 1e6:.1f} MB, more than the "
                    f"{MAX_FRAME_BYTES / 1e6:.1f} MB limit (a 5-megapixel camera; rendering "
                    "takes ≈ 220 bytes per pixel)", (w, h))
    bank = 2 * cam.imperfections.noise_bank_frames * frame
    if cam.imperfections.noise_std_dn > 0 and bank > MAX_NOISE_BANK_BYTES:
        raise _fail("camera.imperfections.noise_bank_frames, camera.width_px, "
                    "camera.height_px",
                    f"a noise bank of {bank / 2**20:.0f} MiB at {w} × {h} px is more than "
                    f"{MAX_NOISE_BANK_BYTES // 2**20} MiB", cam.imperfections.noise_bank_frames)
    fov_deg = math.degrees(2.0 * math.atan(0.5 * w / cam.focal_px))
    if not 1.0 <= fov_deg <= 170.0:
        raise _fail("camera.focal_px, camera.width_px",
                    f"focal_px gives a horizontal field of view of {fov_deg:.3g}° at "
                    f"{w} px, outside 1°–170° (no lens of this model)", cam.focal_px)
    ox, oy = cam.principal_offset_px
    if not (abs(ox) <= 0.5 * w and abs(oy) <= 0.5 * h):
        raise _fail("camera.principal_offset_px, camera.width_px, camera.height_px",
                    "principal_offset_px must put the principal point inside the "
                    f"image (|x| ≤ {0.5 * w:g}, |y| ≤ {0.5 * h:g} px)", cam.principal_offset_px)
    if not cam.camera_xyz_m[2] > 0.5:
        raise _fail("camera.camera_xyz_m", "the camera must hang above the field (z > 0.5 m)",
                    cam.camera_xyz_m)
    dist = cam.dist_coeffs
    if len(dist) != 5:
        raise _fail("camera.dist_coeffs", "needs exactly 5 coefficients (k1 k2 p1 p2 k3, the "
                    "calibration's OpenCV model)", dist)
    k1, k2, p1, p2, k3 = dist
    if not (abs(p1) <= 0.05 and abs(p2) <= 0.05):
        raise _fail("camera.dist_coeffs", "the tangential terms p1, p2 must be at most 0.05 "
                    "(a decentred lens gives < 0.01)", dist)
    corner = math.hypot(0.5 * w + abs(ox), 0.5 * h + abs(oy)) / cam.focal_px
    for i in range(1, 101):
        r2 = (corner * i / 100.0) ** 2
        # d/dr of r·(1 + k1 r² + k2 r⁴ + k3 r⁶)
        if 1.0 + 3.0 * k1 * r2 + 5.0 * k2 * r2 ** 2 + 7.0 * k3 * r2 ** 3 <= 0.0:
            raise _fail("camera.dist_coeffs, camera.focal_px, camera.width_px, "
                        "camera.height_px, camera.principal_offset_px",
                        "dist_coeffs: the radial distortion folds back inside the "
                        f"image (it stops growing at {100.0 * i / 100.0:.0f} % of the way to "
                        "the corner), so the image cannot be undistorted", dist)


def world_from_config(field: Field, seed: int, cfg: SimConfig, log: bool = True) -> World:
    """A :class:`World` with the configuration's sensors and ball (robots: add them with
    ``world.add_robot(..., spec=cfg.robot)``)."""
    return World(field, seed, sensors=cfg.sensors, ball=cfg.ball, log=log)


def sim_config_from_toml(text: str) -> SimConfig:
    """Parse a simulator configuration from TOML text.

    Missing sections and keys keep their defaults. Unknown sections or keys,
    values of the wrong type, values a dataclass rejects and values outside
    the physical limits (:func:`check_sim_config`) raise ``ValueError``
    naming the key path (``sensors.gyro.noise_ut: ...``).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"not valid TOML: {exc}") from None
    cfg = dataclass_from_table(SimConfig, data)
    check_sim_config(cfg)
    return cfg


def load_sim_config(path: str | Path) -> SimConfig:
    """Read a simulator configuration TOML file (see :func:`sim_config_from_toml`)."""
    return sim_config_from_toml(Path(path).read_text(encoding="utf-8"))


def sim_config_to_toml(cfg: SimConfig) -> str:
    """Write a configuration as commented TOML that :func:`sim_config_from_toml` reads back
    exactly."""
    header = [
        "# smallsize simulator configuration (sim2d.config.SimConfig).",
        "# SI units unless the key names another (deg, dn, px, ut); every key is optional:",
        "# a missing key keeps its default. Check a file with `smallsize sim config check FILE`.",
        "",
        "",
    ]
    return "\n".join(header) + dataclass_to_toml(cfg, limits=SIM_LIMITS)


# ---------------------------------------------------------------- TOML → dataclass


