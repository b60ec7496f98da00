import json
import math

import numpy as np
import pytest

from experiments.cli import main
from experiments.sweep import SweepConfig, run_k_sweep, sweep_document, sweep_sensors
from experiments.sweep_theory import (
    FusionErrorModel,
    noise_error_rad,
    noise_optimal_k_per_s,
    run_error_budget,
    steady_state_error_rad,
)
from robot_ctrl import EstimatorConfig, RobotParams, SensorSample, make_estimator


@pytest.fixture(scope="module")
def quick():
    return run_k_sweep(SweepConfig.quick(seed=1))


def _model() -> FusionErrorModel:
    return FusionErrorModel.from_sensors(sweep_sensors(), EstimatorConfig())


def _best(result) -> int:
    return int(np.argmin([p.measured_rms_deg for p in result.points]))


def test_measured_error_has_an_interior_minimum(quick):
    errors = [p.measured_rms_deg for p in quick.points]
    best = _best(quick)
    assert 0 < best < len(errors) - 1
    assert errors[0] > 5.0 * errors[best]            # gyro drift side (≈ 1.7° vs 0.1°)
    assert errors[-1] > 2.0 * errors[best]           # compass noise side (≈ 0.34° vs 0.1°)
    assert 1.0 < quick.best_measured.k_per_s < 10.0  # above K* ≈ 0.8: the bias offset b/K


def test_measured_matches_theory_near_the_optimum(quick):
    # Tolerance: 3 standard errors of the measured RMS (from the spread of the robots' mean
    # squares; each robot is one draw of the gyro's turn-on bias and of the direction of its
    # motor-current field), plus 5 % for what the open-loop model leaves out (the current
    # field's feedback through the heading loop, scale errors).
    best = _best(quick)
    for p in quick.points[best - 1:best + 2]:
        tolerance = 3.0 * p.standard_error_deg + 0.05 * p.theory_deg
        assert abs(p.measured_rms_deg - p.theory_deg) <= tolerance, p
    at_best = quick.points[best]
    assert 3.0 * at_best.standard_error_deg + 0.05 * at_best.theory_deg < 0.3 * at_best.theory_deg
    # Where compass noise dominates (K ≈ 10 /s) the two agree far closer than that.
    ten = min(quick.points, key=lambda p: abs(math.log(p.k_per_s / 10.0)))
    assert ten.measured_rms_deg == pytest.approx(ten.theory_deg, rel=0.1)


def test_landmarks_come_from_the_sensor_parameters(quick):
    sensors = sweep_sensors()
    gyro, compass = sensors.gyro, sensors.compass
    cfg = EstimatorConfig()
    w_g = cfg.encoder_rate_noise_rad_s ** 2 / (cfg.gyro_noise_rad_s ** 2
                                               + cfg.encoder_rate_noise_rad_s ** 2)
    k_star = (w_g * gyro.noise_density_rad_s_rthz / compass.heading_noise_std_rad
              / math.sqrt(compass.sample_period_s))
    assert quick.k_star_per_s == pytest.approx(k_star, rel=1e-12)
    assert quick.k_star_per_s == pytest.approx(0.82, abs=0.02)
    assert quick.default_k_per_s == cfg.complementary_gain_per_s == 1.0
    assert compass.deviation_amplitude_deg == 0.0 and gyro.turn_on_bias_std_rad_s > 0.0
    # K* minimises the noise terms; the bias offset pushes the full optimum above it.
    grid = np.logspace(-1.0, 1.0, 2001)
    noise = [noise_error_rad(float(k), quick.model) for k in grid]
    assert grid[int(np.argmin(noise))] == pytest.approx(k_star, rel=0.01)
    assert 3.0 < quick.k_best_steady_per_s < 4.5


def test_run_theory_is_exact_for_the_estimator():
    # Open-loop Monte Carlo of the fusion estimator itself (encoders reading zero, gyro
    # with noise and a turn-on bias, compass with noise every 7th period) against the
    # covariance recursion. 80 runs per K: SE of the RMS ≈ 2–8 %.
    model = _model()
    ks, steps, first, runs = (0.3, 3.0, 30.0), 1050, 140, 80
    rng = np.random.default_rng(11)
    s2 = model.gyro_noise_density_rad_s_rthz / math.sqrt(model.control_period_s)
    budgets = run_error_budget(ks, model, steps, first, (0.0,) * len(ks))
    for k, budget in zip(ks, budgets, strict=True):
        mean_squares = []
        for _ in range(runs):
            est = make_estimator("fusion", RobotParams(),
                                 EstimatorConfig(complementary_gain_per_s=k),
                                 model.control_period_s)
            bias = rng.normal(0.0, model.gyro_bias_std_rad_s)
            gyro = bias + s2 * rng.standard_normal(steps)
            compass = model.compass_noise_rad * rng.standard_normal(steps)
            err = [est.update(SensorSample((0.0,) * 4, float(gyro[j]),
                                           float(compass[j]) if j % 7 == 0 else None))
                   for j in range(steps)]
            mean_squares.append(np.mean(np.square(err[first:])))
        ms = np.array(mean_squares)
        rms = math.sqrt(ms.mean())
        se = ms.std(ddof=1) / math.sqrt(runs) / (2.0 * rms)
        assert rms == pytest.approx(budget.total_rad, abs=3.0 * se + 0.01 * rms), k


def test_long_window_theory_tends_to_the_steady_state_formula():
    # K/fc small and the window long against 1/K: DESIGN.md §4's continuous formula.
    model = _model()
    steps, first = 140 * 60, 140 * 20
    for k in (0.5, 1.0, 2.0):
        budget = run_error_budget((k,), model, steps, first, (0.0,))[0]
        assert budget.total_rad == pytest.approx(
            steady_state_error_rad(k, model, mean_time_s=40.0), rel=0.03)


def test_cli_writes_json_and_png_and_is_deterministic(quick, tmp_path, capsys):
    out = tmp_path / "sweep"
    assert main(["sweep", "k", "--quick", "--out", str(out), "--seed", "1", "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    on_disk = json.loads((out / "sweep_k.json").read_text(encoding="utf-8"))
    expected_keys = {"experiment", "scenario", "config", "model", "default_k_per_s",
                     "k_star_per_s", "k_best_steady_per_s", "k_best_measured_per_s",
                     "theory_curve", "points", "wall_time_s"}
    assert set(on_disk) == set(printed) == expected_keys
    assert len(on_disk["points"]) == 7
    assert set(on_disk["points"][0]) == {
        "k_per_s", "robots", "measured_rms_deg", "seed_rms_deg", "seed_std_deg",
        "standard_error_deg", "theory_deg", "noise_deg", "drift_deg", "current_deg",
        "steady_theory_deg", "standing_current_a"}
    png = (out / "sweep_k.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    # Same seed, same numbers (bit for bit), whatever process ran it.
    doc = json.loads(json.dumps(sweep_document(quick)))
    for d in (doc, on_disk):
        d.pop("wall_time_s")
    assert on_disk == doc


def test_table_output(quick, tmp_path, capsys):
    assert main(["sweep", "k", "--quick", "--seeds", "1", "--k-values", "5",
                 "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "measured" in text and "theory" in text and "K* = 0.82" in text
    assert "   5.000 " in text and "sweep_k.png" in text
    assert (tmp_path / "sweep_k.json").is_file() and (tmp_path / "sweep_k.png").is_file()


@pytest.mark.parametrize(("argv", "message"), [
    (["--k-values", "0", "1"], "k_values_per_s"),
    (["--k-values", "-0.5"], "> 0"),
    (["--k-values", "50"], "40"),
    (["--k-values", "1", "1"], "distinct"),
    (["--k-values", *[str(k) for k in range(1, 18)]], "32 robots"),
    (["--seeds", "0"], "seeds"),
])
def test_cli_rejects_bad_input(argv, message, tmp_path, capsys):
    assert main(["sweep", "k", "--quick", "--out", str(tmp_path), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("smallsize sweep k:") and message in err
    assert not (tmp_path / "sweep_k.json").exists()


def test_config_validation():
    assert SweepConfig(k_values_per_s=(3.0, 0.1)).k_values_per_s == (0.1, 3.0)
    for bad in ({"k_values_per_s": ()}, {"k_values_per_s": (float("nan"),)},
                {"robots_per_k": 0}, {"hold_s": 2.5, "discard_s": 2.0}, {"seed": -1}):
        with pytest.raises(ValueError):
            SweepConfig(**bad)
    assert noise_optimal_k_per_s(_model()) == pytest.approx(0.82, abs=0.02)
