"""Simulator TOML: physical limits for every key, checks across keys, random values."""

import json
import math
from dataclasses import fields, is_dataclass

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sim2d.config import (
    MAX_FRAME_BYTES,
    SIM_LIMITS,
    SimConfig,
    check_sim_config,
    sim_config_from_toml,
    sim_config_to_toml,
)


def _leaf_paths(obj, path=""):
    out = {}
    for f in fields(obj):
        value = getattr(obj, f.name)
        key = f"{path}.{f.name}" if path else f.name
        if is_dataclass(value):
            out.update(_leaf_paths(value, key))
        else:
            out[key] = value
    return out


LEAVES = _leaf_paths(SimConfig())
NUMERIC = {k: v for k, v in LEAVES.items()
           if isinstance(v, (int, float, tuple)) and not isinstance(v, bool)
           and all(isinstance(x, (int, float)) for x in (v if isinstance(v, tuple) else (v,)))}


def _toml(path: str, value: str) -> str:
    section, key = path.rsplit(".", 1)
    return f"[{section}]\n{key} = {value}\n"


def test_every_numeric_key_has_a_documented_limit():
    missing = sorted(set(NUMERIC) - set(SIM_LIMITS))
    assert not missing, f"add a row to sim2d.config.SIM_LIMITS for {missing}"
    assert all(limit.reason for limit in SIM_LIMITS.values())


def test_the_defaults_and_the_dump_are_within_the_limits():
    check_sim_config(SimConfig())
    text = sim_config_to_toml(SimConfig())
    assert "# allowed: 0.5 ≤ mass_kg ≤ 10 (SSL robots weigh" in text
    assert all(len(line) <= 100 for line in text.splitlines())


# ------------------------------------------------------------------ the probe's cases


def test_a_100000_by_100000_camera_is_refused_naming_the_key():
    with pytest.raises(ValueError, match=r"^camera\.width_px: must be within 16 ≤ width_px ≤ 4096"):
        sim_config_from_toml("[camera]\nwidth_px = 100000\nheight_px = 100000\n")


def test_a_frame_over_the_byte_limit_is_refused_though_each_side_is_allowed():
    with pytest.raises(ValueError, match=r"^camera\.width_px, camera\.height_px: a 4096 × 4096 "
                       r"BGR frame is 50\.3 MB, more than the 15\.0 MB limit"):
        sim_config_from_toml("[camera]\nwidth_px = 4096\nheight_px = 4096\nfocal_px = 3000.0\n")
    assert MAX_FRAME_BYTES == 3 * 2448 * 2048
    sim_config_from_toml("[camera]\nwidth_px = 2448\nheight_px = 2048\nfocal_px = 1800.0\n")


@pytest.mark.parametrize(("path", "value", "expected"), [
    ("robot.chassis.mass_kg", "0", "robot.chassis.mass_kg: must be a finite number > 0"),
    ("robot.chassis.mass_kg", "250.0", "robot.chassis.mass_kg: must be within 0.5 ≤ mass_kg ≤ 10"),
    ("robot.chassis.radius_m", "-0.09", "robot.chassis.radius_m: must be a finite number > 0"),
    ("robot.chassis.yaw_inertia_kgm2", "0.5",
     "robot.chassis.yaw_inertia_kgm2, robot.chassis.mass_kg, robot.chassis.radius_m: "
     "yaw_inertia_kgm2 must be within 0.1·m·r² = 0.00202 and m·r² = 0.0202"),
    ("robot.chassis.elasticity", "1.5", "robot.chassis.elasticity: must be within 0 ≤ elasticity"),
    ("robot.drive.mu_drive", "50", "robot.drive.mu_drive: must be within 0 < mu_drive ≤ 2"),
    ("robot.drive.mu_drive", "0.0", "robot.drive.mu_drive: must be a finite number > 0"),
    ("robot.drive.mu_lateral", "0.9", "robot.drive.mu_lateral, robot.drive.mu_drive: mu_lateral "
     "must be at most mu_drive = 0.8"),
    ("robot.drive.coulomb_nm", "0.9", "robot.drive.coulomb_nm, robot.drive.gear_ratio, "
     "robot.drive.torque_constant_nm_per_a, robot.drive.current_limit_a: coulomb_nm must be "
     "below the motor's stall torque"),
    ("robot.drive.torque_constant_nm_per_a", "1.0",  # wheels oscillate: NaN in the simulator
     "robot.drive.rotor_inertia_kgm2, robot.drive.wheel_inertia_kgm2, robot.drive.gear_ratio, "
     "robot.drive.torque_constant_nm_per_a, robot.drive.resistance_ohm, robot.drive.viscous_nms: "
     "the motor's mechanical time constant"),
    ("robot.errors.angle_std_deg", "90.0", "robot.errors.angle_std_deg: must be within 0 ≤"),
    ("sensors.gyro.noise_density_rad_s_rthz", "-1e-3",
     "sensors.gyro.noise_density_rad_s_rthz: must be finite and >= 0"),
    ("sensors.gyro.sample_period_s", "0.01",
     "sensors.gyro.sample_period_s: must be 6 ticks of 840 Hz = 6/840 s"),
    ("sensors.compass.sample_period_s", "0.1",
     "sensors.compass.sample_period_s: must be 42 ticks of 840 Hz"),
    ("sensors.compass.noise_ut", "-0.1", "sensors.compass.noise_ut: must be finite and >= 0"),
    ("sensors.compass.north_angle_rad", "1e300", "sensors.compass.north_angle_rad: must be within"),
    ("sensors.encoders.counts_per_motor_rev", "99999999999999999999",
     "sensors.encoders.counts_per_motor_rev: must be within 1 ≤ counts_per_motor_rev ≤ 1048576"),
    ("camera.period_ticks", "0", "camera.period_ticks: must be >= 1"),
    ("camera.period_ticks", "100000", "camera.period_ticks: must be within 1 ≤ period_ticks ≤ 840"),
    ("camera.focal_px", "1.0", "camera.focal_px, camera.width_px: focal_px gives a horizontal "
     "field of view of 180°"),
    ("camera.tilt_rad", "2.0", "camera.tilt_rad: must be within"),
    ("camera.camera_xyz_m", "[nan, 0.0, 4.0]", "camera.camera_xyz_m: must be within"),
    ("camera.dist_coeffs", "[]", "camera.dist_coeffs: needs exactly 5 coefficients"),
    ("camera.dist_coeffs", "[-3.0, 0.0, 0.0, 0.0, 0.0]",
     "camera.dist_coeffs, camera.focal_px, camera.width_px, camera.height_px, "
     "camera.principal_offset_px: dist_coeffs: the radial distortion folds back"),
    ("camera.principal_offset_px", "[500.0, 0.0]", "camera.principal_offset_px, camera.width_px, "
     "camera.height_px: principal_offset_px must put the"),
    ("camera.imperfections.noise_std_dn", "-2.0",
     "camera.imperfections.noise_std_dn: must be finite and >= 0"),
    ("camera.imperfections.noise_bank_frames", "1000000000",
     "camera.imperfections.noise_bank_frames: must be within 1 ≤ noise_bank_frames ≤ 64"),
    ("camera.imperfections.light_spots", "100000", "camera.imperfections.light_spots: must be"),
    ("ball.elasticity", "5.0", "ball.elasticity: must be within [0, 1]"),
    ("ball.radius_m", "1.0", "ball.radius_m: must be within [0.01, 0.05] m"),
    ("ball.mass_kg", "inf", "ball.mass_kg: must be a finite number > 0"),
])
def test_physically_absurd_values_are_refused_naming_the_key(path, value, expected):
    with pytest.raises(ValueError) as exc:
        sim_config_from_toml(_toml(path, value))
    assert str(exc.value).startswith(expected), str(exc.value)


# ------------------------------------------------------------------ random values

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)  # nan, inf, -inf are TOML too
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"


SCALARS = st.one_of(st.floats(), st.integers(-(2**70), 2**70), st.booleans(),
                    st.sampled_from(["", "low", "1.0"]),
                    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, 0.0, -1.0]))
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=6),
                   st.dictionaries(st.sampled_from(["a", "x_m"]), SCALARS, max_size=2))
KEYS = st.sampled_from([*sorted(LEAVES), "robot.chassis.mass", "sensors.lidar.range_m",
                        "camera.imperfections.x"])
CONFIGS = settings(derandomize=True, max_examples=300, deadline=None, database=None,
                   suppress_health_check=[HealthCheck.too_slow])


def _assert_sound(cfg: SimConfig) -> None:
    for key, value in _leaf_paths(cfg).items():
        for v in value if isinstance(value, tuple) else (value,):
            if isinstance(v, float) and key != "sensors.gyro.saturation_rad_s":
                assert math.isfinite(v), key


@CONFIGS
@given(entries=st.lists(st.tuples(KEYS, VALUES), min_size=1, max_size=3))
def test_random_toml_values_load_or_raise_value_error(entries):
    tables: dict[str, dict[str, str]] = {}
    for path, value in entries:
        section, key = path.rsplit(".", 1)
        tables.setdefault(section, {})[key] = _toml_value(value)
    text = "".join(f"[{s}]\n" + "".join(f"{k} = {v}\n" for k, v in kv.items())
                   for s, kv in tables.items())
    try:
        cfg = sim_config_from_toml(text)
    except ValueError as exc:
        assert str(exc)  # a message; the type is all the property asks
        return
    _assert_sound(cfg)
    check_sim_config(cfg)


@CONFIGS
@given(path=st.sampled_from(sorted(NUMERIC)), value=st.floats() | st.integers(-(2**64), 2**64))
def test_random_numbers_for_every_numeric_key_load_or_raise_value_error(path, value):
    default = NUMERIC[path]
    text = _toml(path, _toml_value([value] * len(default) if isinstance(default, tuple)
                                   else value))
    try:
        cfg = sim_config_from_toml(text)
    except ValueError as exc:
        assert path.rsplit(".", 1)[-1] in str(exc) or "config" in str(exc)
        return
    _assert_sound(cfg)
