"""Controller TOML: physical limits for every key, the wheel geometry, random values."""

import json
import math
from dataclasses import fields

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robot_ctrl import ControllerConfig, ControllerGains, OmniKinematics, RobotParams
from robot_ctrl.config_file import config_from_toml, config_to_toml
from robot_ctrl.kinematics import condition_number
from robot_ctrl.limits import LIMITS, MAX_CONDITION_NUMBER, check_config, describe_limits

SECTIONS = {"robot": RobotParams, "estimator": type(ControllerConfig().estimator),
            "gains": ControllerGains}


def test_every_key_has_a_documented_limit():
    for section, cls in SECTIONS.items():
        names = {f.name for f in fields(cls)}
        assert names == set(LIMITS[section]), (section, names ^ set(LIMITS[section]))
    assert all(limit.reason for limits in LIMITS.values() for limit in limits.values())
    table = describe_limits()
    assert "| [robot].wheel_angles_deg |" in table and "| [gains].wheel_feedforward |" in table


def test_defaults_and_their_dump_pass():
    check_config(ControllerConfig())
    assert config_from_toml(config_to_toml(ControllerConfig())) == ControllerConfig()


# ------------------------------------------------------------------ the probe's cases


def test_wheel_angles_all_zero_are_refused_at_load_time_with_the_reason():
    with pytest.raises(ValueError, match=r"^\[robot\]\.wheel_angles_deg: the wheels cannot "
                       r"produce every body velocity .* DᵀD is singular"):
        config_from_toml("[robot]\nwheel_angles_deg = [0, 0, 0, 0]\n")
    with pytest.raises(ValueError, match=r"^wheel_angles_deg: .*singular"):
        RobotParams(wheel_angles_deg=(0.0, 0.0, 0.0, 0.0))  # in code as well
    assert math.isinf(condition_number((0, 0, 0, 0), 0.08))
    assert math.isinf(condition_number((0, 180, 0, 180), 0.08))  # vx only: no vy


def test_duplicate_wheel_angles_are_refused_as_overlapping_wheels():
    with pytest.raises(ValueError, match=r"^\[robot\]\.wheel_angles_deg: wheels 0 and 1 \(at 60° "
                       r"and 60°\) touch the floor 0 mm apart, less than one wheel diameter"):
        config_from_toml("[robot]\nwheel_angles_deg = [60, 60, 225, 300]\n")


def test_an_ill_conditioned_geometry_is_refused_with_its_condition_number():
    assert condition_number((0, 45, 90), 0.08) == pytest.approx(11.99, abs=0.01)
    with pytest.raises(ValueError, match=r"^\[robot\]\.wheel_angles_deg: the wheel geometry is "
                       r"ill-conditioned: eq\. 1's D has condition number 12"):
        config_from_toml("[robot]\nwheel_angles_deg = [0, 45, 90]\n")
    config_from_toml("[robot]\nwheel_angles_deg = [30, 150, 270]\n")  # 3 wheels at 120°: 1.41
    assert condition_number((60, 135, 225, 300), 0.08) == pytest.approx(1.6845, abs=1e-4)
    assert condition_number((30, 150, 270), 0.08) == pytest.approx(math.sqrt(2))
    assert MAX_CONDITION_NUMBER == 10.0


def test_kinematics_refuses_non_finite_angles():
    with pytest.raises(ValueError, match="wheel_angles_deg: must be finite"):
        OmniKinematics((60.0, math.nan, 225.0, 300.0), 0.08)


def test_an_integral_band_of_zero_is_refused_before_the_pid_would():
    with pytest.raises(ValueError, match=r"^\[gains\]\.heading_integral_band_rad: must be a finite "
                       r"number > 0"):
        config_from_toml("[gains]\nheading_integral_band_rad = 0.0\n")


@pytest.mark.parametrize(("text", "expected"), [
    ("[robot]\nwheel_angles_deg = [60, 135]\n", "[robot].wheel_angles_deg: needs at least 3"),
    ("[robot]\nwheel_angles_deg = [0, 40, 80, 120, 160, 200, 240, 280, 320]\n",
     "[robot].wheel_angles_deg: needs 3 to 8 wheels, got 9"),
    ("[robot]\nwheel_angles_deg = 60\n", "[robot].wheel_angles_deg: expected an array"),
    ("[robot]\nwheel_angles_deg = [60, \"x\", 225]\n",
     "[robot].wheel_angles_deg[1]: expected a number, got 'x'"),
    ("[robot]\nwheel_radius_m = 0.5\n", "[robot].wheel_radius_m: must be within 0.005 < "),
    ("[robot]\nwheel_distance_m = 8.0\n", "[robot].wheel_distance_m: must be within 0.02 ≤ "),
    ("[robot]\nwheel_distance_m = [0.08, 0.08, 0.08, -0.08]\n",
     "[robot].wheel_distance_m: must be a finite number > 0"),
    ("[robot]\nencoder_counts_per_rev = 99999999999\n",
     "[robot].encoder_counts_per_rev: must be within 1 ≤ encoder_counts_per_rev ≤ 1048576"),
    ("[robot]\nsupply_voltage_v = 1480\n", "[robot].supply_voltage_v: must be within 0 < "),
    ("[robot]\nmax_accel_mps2 = 1e300\n", "[robot].max_accel_mps2: must be within"),
    ("[robot]\ncompass_offset_rad = 1e300\n", "[robot].compass_offset_rad: must be within"),
    ("[estimator]\ngyro_noise_rad_s = -0.01\n",
     "[estimator].gyro_noise_rad_s: must be a finite number > 0"),
    ("[estimator]\ncomplementary_gain_per_s = 50.0\n",
     "[estimator].complementary_gain_per_s: must be within 0 ≤ complementary_gain_per_s ≤ 20"),
    ("[estimator]\ncompass_reacquire_count = 0\n", "[estimator].compass_reacquire_count: must"),
    ("[gains]\nheading_kp_per_s = 1e6\n", "[gains].heading_kp_per_s: must be within 0 ≤ "),
    ("[gains]\nwheel_feedforward = 3.0\n", "[gains].wheel_feedforward: must be within"),
    ("[gains]\nheading_kd = nan\n", "[gains].heading_kd: must be a finite number >= 0"),
    ("[robot]\ngear_ratio = 123456789012345678901234567890\n", "[robot].gear_ratio: must be"),
    ("[robot]\ngear_ratio = 1" + "0" * 400 + "\n", "[robot].gear_ratio: the integer"),
    ("robot = 3\n", "[robot]: expected a table, got 3"),
    ("[robot\n", "not valid TOML"),
])
def test_bad_values_are_refused_naming_the_key(text, expected):
    with pytest.raises(ValueError) as exc:
        config_from_toml(text)
    assert str(exc.value).startswith(expected), str(exc.value)


# ------------------------------------------------------------------ random values

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"


SCALARS = st.one_of(st.floats(), st.integers(-(2**70), 2**70), st.booleans(),
                    st.sampled_from(["", "1.0"]),
                    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, 0.0, -1.0, 0, 360]))
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=6),
                   st.lists(st.floats(-400, 400), min_size=3, max_size=8),  # wheel angles
                   st.dictionaries(st.sampled_from(["a"]), SCALARS, max_size=1))
KEYS = st.sampled_from([(section, key) for section in LIMITS for key in LIMITS[section]]
                       + [("robot", "wheel_radus_m"), ("motors", "x")])
CONFIGS = settings(derandomize=True, max_examples=400, deadline=None, database=None,
                   suppress_health_check=[HealthCheck.too_slow])


@CONFIGS
@given(entries=st.lists(st.tuples(KEYS, VALUES), min_size=1, max_size=4))
def test_random_toml_values_load_or_raise_value_error(entries):
    tables: dict[str, dict[str, str]] = {}
    for (section, key), value in entries:
        tables.setdefault(section, {})[key] = _toml_value(value)
    text = "".join(f"[{s}]\n" + "".join(f"{k} = {v}\n" for k, v in kv.items())
                   for s, kv in tables.items())
    try:
        cfg = config_from_toml(text)
    except ValueError:
        return
    for section in SECTIONS:
        part = getattr(cfg, section)
        for f in fields(part):
            value = getattr(part, f.name)
            for v in value if isinstance(value, tuple) else (value,):
                assert math.isfinite(v), (section, f.name)
    check_config(cfg)
    OmniKinematics.from_params(cfg.robot)  # the controller can be built


@CONFIGS
@given(key=KEYS, value=st.floats() | st.integers(-(2**64), 2**64))
def test_random_numbers_for_every_key_raise_value_errors_that_name_it(key, value):
    section, name = key
    try:
        config_from_toml(f"[{section}]\n{name} = {_toml_value(value)}\n")
    except ValueError as exc:
        assert name in str(exc) or section in str(exc)
