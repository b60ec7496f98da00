"""Simulator parameters as TOML: round trip, partial files, errors, effect on a World, CLI."""

import math
import tomllib
from dataclasses import dataclass, field, replace

import pytest

from robot_ctrl import MotionCommand, wrap
from sim2d import Field
from sim2d.config import (
    SimConfig,
    dataclass_from_table,
    dataclass_to_toml,
    load_sim_config,
    sim_config_from_toml,
    sim_config_to_toml,
    world_from_config,
)


def _encoder_turn_error_deg(cfg: SimConfig, seed: int) -> float:
    """True turn minus 360° of an encoder-only robot commanded once around, degrees."""
    world = world_from_config(Field.lab(), seed, cfg, log=False)
    world.add_robot("blue", 0, 0.0, 0.0, 0.0, mode="encoder", spec=cfg.robot)
    world.run_for(0.2)
    start_truth = world.robot_truth("blue", 0).theta_rad
    start = world.robot_controller("blue", 0).heading_unwrapped_rad
    world.command("blue", 0, MotionCommand(0.0, 0.0, start + 2.0 * math.pi,
                                           heading_unwrapped=True))
    world.run_for(3.0)
    assert abs(world.robot_velocity("blue", 0)[2]) < 0.05  # came to rest
    return math.degrees(wrap(world.robot_truth("blue", 0).theta_rad - start_truth))


def test_default_dump_round_trips_exactly() -> None:
    text = sim_config_to_toml(SimConfig())
    assert sim_config_from_toml(text) == SimConfig()
    data = tomllib.loads(text)
    assert set(data) == {"robot", "sensors", "ball", "camera"}
    assert set(data["robot"]) == {"chassis", "drive", "errors"}
    assert set(data["sensors"]) == {"gyro", "compass", "encoders"}
    assert "imperfections" in data["camera"]
    # Floats are written with repr: the gyro noise density is 0.05 °/s/√Hz in rad, bit for bit.
    assert data["sensors"]["gyro"]["noise_density_rad_s_rthz"] == math.radians(0.05)
    assert data["camera"]["camera_xyz_m"] == [0.0, 0.0, 4.0]


def test_dump_comments_each_key_from_the_docstring() -> None:
    lines = sim_config_to_toml(SimConfig()).splitlines()
    i = lines.index("mass_kg = 2.5")
    assert lines[i - 1] == "# total mass (UBC Thunderbots measured 2.5 kg)."
    i = lines.index("[sensors.gyro]")
    j = next(k for k in range(i, len(lines)) if lines[k].startswith("noise_density"))
    assert lines[j - 1].startswith("# white rate noise density N (rad/s/√Hz)")
    assert all(len(line) <= 100 for line in lines)


def test_non_default_values_round_trip_exactly() -> None:
    base = SimConfig()
    cfg = replace(base,
                  sensors=replace(base.sensors, gyro=replace(base.sensors.gyro,
                                                             saturation_rad_s=math.inf,
                                                             scale_factor_error_std=0.1 / 3)),
                  # 5 coefficients: the camera's calibration refuses any other count
                  camera=replace(base.camera, dist_coeffs=(-0.1, 0.01, 0.0, 0.0, 1.0 / 3.0),
                                 width_px=1280,
                                 camera_xyz_m=(0.1, -0.2, 10.0 / 3.0)))
    assert sim_config_from_toml(sim_config_to_toml(cfg)) == cfg


def test_partial_file_changes_only_what_it_names(tmp_path) -> None:
    path = tmp_path / "team.toml"
    path.write_text("[sensors.gyro]\nscale_factor_error_std = 0.02\n\n"
                    "[camera]\ncamera_xyz_m = [0.0, 0.0, 3]\n", encoding="utf-8")
    cfg = load_sim_config(path)
    default = SimConfig()
    assert cfg.sensors.gyro.scale_factor_error_std == 0.02
    assert cfg.camera.camera_xyz_m == (0.0, 0.0, 3.0)
    assert isinstance(cfg.camera.camera_xyz_m[2], float)
    assert cfg.sensors.gyro == replace(default.sensors.gyro, scale_factor_error_std=0.02)
    assert cfg.camera == replace(default.camera, camera_xyz_m=(0.0, 0.0, 3.0))
    assert (cfg.robot, cfg.ball, cfg.sensors.compass, cfg.sensors.encoders) == (
        default.robot, default.ball, default.sensors.compass, default.sensors.encoders)
    assert sim_config_from_toml("") == default


def test_larger_wheel_radius_error_makes_encoder_turn_worse() -> None:
    default = SimConfig()
    errors = replace(default.robot.errors, radius_mean=default.robot.errors.radius_mean + 0.02)
    worse = sim_config_from_toml(f"[robot.errors]\nradius_mean = {errors.radius_mean!r}\n")
    assert worse.robot.errors == errors
    base_err = _encoder_turn_error_deg(default, seed=2)
    worse_err = _encoder_turn_error_deg(worse, seed=2)
    # Default build over-rotates ≈ 3.4 % (Table 1: 12.6° at 360°).
    assert 8.0 < base_err < 16.0
    # 2 % more rolling radius on R·(1 − 0.018): 360° · 0.02 / 0.982 ≈ 7.3° more.
    assert worse_err - base_err == pytest.approx(0.02 / 0.982 * 360.0, abs=1.0)


@pytest.mark.parametrize(("text", "expected"), [
    ("[sensors.gyro]\nnoise_density_rad_s_rthz = -1.0",
     "sensors.gyro.noise_density_rad_s_rthz: must be finite and >= 0"),
    ("[robot.chassis]\nmass_kg = 0", "robot.chassis.mass_kg: must be a finite number > 0"),
    ("[camera]\nheight_px = 10", "camera.height_px: must be >= 16"),
    ("[camera]\ncamera_xyz_m = [0, 0, 0.2]", "camera.camera_xyz_m: the camera must hang"),
    ("[camera.imperfections]\nvignetting = 1.0", "camera.imperfections.vignetting: must be < 1"),
    ("[sensors.compass]\ndeviation_amplitude_deg = 25.0",
     "sensors.compass.deviation_amplitude_deg: must be in [0, 20.0)"),
])
def test_invalid_value_names_the_key_path(text: str, expected: str) -> None:
    with pytest.raises(ValueError) as exc:
        sim_config_from_toml(text)
    assert str(exc.value).startswith(expected)


@pytest.mark.parametrize(("text", "expected"), [
    ("[sensors.gyro]\nnoise_density_rad_s_rthz = \"low\"",
     "sensors.gyro.noise_density_rad_s_rthz: expected a number, got 'low'"),
    ("[sensors.encoders]\ncounts_per_motor_rev = 2048.0",
     "sensors.encoders.counts_per_motor_rev: expected an integer, got 2048.0"),
    ("[ball]\nmass_kg = true", "ball.mass_kg: expected a number, got true"),
    ("[camera]\ncamera_xyz_m = [0.0, 4.0]", "camera.camera_xyz_m: expected an array of 3"),
    ("[camera]\ndist_coeffs = [0.1, \"x\"]", "camera.dist_coeffs[1]: expected a number"),
    ("robot = 3", "robot: expected a table, got 3"),
    ("[ball.radius_m]\nx = 1", "ball.radius_m: expected a number, got a table"),
])
def test_wrong_type_names_the_key_path(text: str, expected: str) -> None:
    with pytest.raises(ValueError) as exc:
        sim_config_from_toml(text)
    assert str(exc.value).startswith(expected)


@pytest.mark.parametrize(("text", "expected"), [
    ("[robot.chassis]\nmass = 2.0", "robot.chassis.mass: unknown key"),
    ("[sensors.lidar]\nrange_m = 5.0", "sensors.lidar: unknown section"),
    ("[field]\nlength_m = 5.0", "field: unknown section"),
    ("seed = 1", "seed: unknown key"),
])
def test_unknown_key_names_the_key_path(text: str, expected: str) -> None:
    with pytest.raises(ValueError) as exc:
        sim_config_from_toml(text)
    assert str(exc.value).startswith(expected)


def test_not_toml_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="not valid TOML"):
        sim_config_from_toml("[robot.chassis\nmass_kg = 2")


@dataclass(frozen=True)
class _Inner:
    """Inner part.

    Attributes:
        on: a switch.
    """

    on: bool = True


@dataclass(frozen=True)
class _Outer:
    """Outer part.

    Attributes:
        name: a label.
        radius_m: one value or one per wheel, m.
        counts: counts.
        inner: the inner part.
    """

    name: str = "a \"quoted\" name"
    radius_m: float | tuple[float, ...] = 0.1
    counts: tuple[int, ...] = (1, 2)
    inner: _Inner = field(default_factory=lambda: _Inner(on=False))


def test_generic_mapper_handles_bools_strings_unions_and_nested_defaults() -> None:
    obj = _Outer(radius_m=(0.1, 0.2, 1e-300), counts=())
    data = tomllib.loads(dataclass_to_toml(obj))
    assert dataclass_from_table(_Outer, data) == obj
    # A missing key inside a nested table keeps the outer default (on=False), not _Inner's.
    assert dataclass_from_table(_Outer, {"inner": {}}).inner.on is False
    assert dataclass_from_table(_Outer, {"radius_m": 1}).radius_m == 1.0
    with pytest.raises(ValueError, match=r"^part\.inner\.on: expected true or false, got 1$"):
        dataclass_from_table(_Outer, {"inner": {"on": 1}}, "part")
