import math

import pytest

from robot_ctrl import (
    ControllerConfig,
    ControllerGains,
    EstimatorConfig,
    RobotParams,
    config_from_toml,
    config_to_toml,
    load_config,
)


def test_toml_round_trip_defaults_and_custom(tmp_path):
    custom = ControllerConfig(
        robot=RobotParams(wheel_angles_deg=(58.5, 136.0, 224.0, 301.2),
                          wheel_distance_m=(0.0795, 0.0802, 0.08, 0.0811),
                          compass_offset_rad=-0.3, encoder_counts_per_rev=4096),
        estimator=EstimatorConfig(complementary_gain_per_s=0.75, compass_reacquire_count=9,
                                  compass_deviation=(0.001, 0.03, -0.01, 0.002, 0.0)),
        gains=ControllerGains(heading_kp_per_s=4.5))
    for cfg in (ControllerConfig(), custom):
        path = tmp_path / "robot.toml"
        path.write_text(config_to_toml(cfg), encoding="utf-8")
        assert load_config(path) == cfg


def test_partial_toml_keeps_defaults():
    cfg = config_from_toml("[estimator]\ncomplementary_gain_per_s = 2.0\n")
    assert cfg.estimator.complementary_gain_per_s == 2.0
    assert cfg.robot == RobotParams()


@pytest.mark.parametrize(("text", "match"), [
    ("[robot]\nwheel_radius_m = -0.01\n", "wheel_radius_m"),
    ("[robot]\nwheel_radus_m = 0.03\n", "wheel_radus_m"),
    ("[motors]\nx = 1\n", "motors"),
    ("[robot]\nwheel_distance_m = [0.08, 0.08]\n", "wheel_distance_m"),
    ("[gains]\nheading_kp_per_s = \"fast\"\n", "heading_kp_per_s"),
    ("[estimator]\ncompass_noise_rad = nan\n", "compass_noise_rad"),
])
def test_bad_toml_names_the_key(text, match):
    with pytest.raises(ValueError, match=match):
        config_from_toml(text)


def test_derived_values():
    p = RobotParams()
    assert p.wheel_distances_m == (0.08,) * 4
    assert p.volts_per_mps == pytest.approx(0.0255 * 3 / 0.0285)
    assert EstimatorConfig().gyro_noise_rad_s == pytest.approx(
        math.radians(0.05) * math.sqrt(140))
