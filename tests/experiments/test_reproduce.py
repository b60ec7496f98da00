import json
import math

from experiments.cli import main
from experiments.reproduce import ReproduceConfig, format_tables, reproduce
from experiments.sweep import SweepConfig


def _small(tmp_path, jobs):
    return ReproduceConfig(seed=3, jobs=jobs, out_dir=tmp_path / f"j{jobs}", trials=1,
                           straight_s=2.0,
                           sweep=SweepConfig(k_values_per_s=(0.1, 1.0, 10.0), robots_per_k=1,
                                             seeds=1, hold_s=4.0))


def test_same_seed_same_results_whatever_jobs_and_schema(tmp_path):
    out_one = reproduce(_small(tmp_path, 1), progress=False)
    out_two = reproduce(_small(tmp_path, 2), progress=False)
    one, two = out_one.results, out_two.results
    for doc in (one, two):
        doc.pop("wall_time_s")
    assert one == two
    assert out_one.calibration == out_two.calibration
    # The sweep's worlds ran beside the calibrations: the same sweep as on its own.
    from experiments.sweep import run_k_sweep, sweep_document

    alone = sweep_document(run_k_sweep(_small(tmp_path, 1).sweep))
    beside = sweep_document(out_two.sweep)
    alone.pop("wall_time_s")
    beside.pop("wall_time_s")
    assert beside == alone and len(beside["points"]) == 3
    sweep = json.loads((tmp_path / "j1" / "sweep_k.json").read_text(encoding="utf-8"))
    assert len(sweep["points"]) == 3
    on_disk = json.loads((tmp_path / "j1" / "results.json").read_text(encoding="utf-8"))
    assert set(on_disk) == {"rotation", "straight", "slip", "vision_vs_truth", "paper", "seed",
                            "quick", "wall_time_s"}
    assert len(one["rotation"]) == 24 and len(one["straight"]) == 5 and len(one["slip"]) == 5
    assert {r["mode"] for r in one["straight"]} == {"encoder", "fusion", "kalman", "fusion_cc",
                                                    "kalman_cc"}
    for s in one["slip"]:
        assert abs(s["heading_error_after_deg"] - s["truth_heading_error_after_deg"]) < 0.3
    row = next(r for r in one["rotation"] if r["target_deg"] == 360 and r["mode"] == "encoder")
    assert set(row) == {"target_deg", "mode", "trials", "mean_error_deg", "mean_abs_error_deg",
                        "std_error_deg", "truth_mean_error_deg"}
    assert 4.0 < row["mean_error_deg"] < 20.0                     # encoder-only over-rotation
    for r in one["rotation"]:
        assert abs(r["mean_error_deg"] - r["truth_mean_error_deg"]) < 0.3   # vision ≈ truth
    assert one["vision_vs_truth"]["heading_rms_deg"] < 0.3
    assert one["paper"]["rotation_before_deg"] == [2.42, 5.63, 9.78, 12.60]
    text = format_tables(one)
    assert "Table 1" in text and "Fig. 4" in text and "slip" in text
    assert (tmp_path / "j1" / "rotation_trials.csv").read_text(encoding="utf-8").count("\n") == 25
    cal = json.loads((tmp_path / "j1" / "calibration.json").read_text(encoding="utf-8"))
    assert [r["seed"] for r in cal["robots"]] == [3]
    robot = cal["robots"][0]
    assert robot["compass_residual_rms_deg"] < 0.5 * robot["compass_raw_rms_deg"]
    assert 0.0285 < robot["wheel_radius_m"] < 0.0295       # as built: +1.5 % ± scatter
    kc = next(r for r in one["rotation"] if r["target_deg"] == 360 and r["mode"] == "encoder_kc")
    assert abs(kc["mean_error_deg"]) < abs(row["mean_error_deg"]) / 3.0
    assert "calibrated kinematics" in out_one.text()
    assert math.isfinite(one["straight"][0]["max_lateral_m"])
    for name in ("table1.png", "straight.png", "slip.png", "sweep_k.png"):
        png = (tmp_path / "j1" / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_cli_rejects_bad_jobs(capsys):
    assert main(["reproduce", "--jobs", "0"]) == 2
    assert "--jobs" in capsys.readouterr().err


def test_trials_use_the_camera_assets_made_once_or_received():
    import dataclasses
    import pickle

    from experiments import rig
    from experiments.lab import DEFAULT_LAB
    from experiments.reproduce import TrialSpec, _run, prepare_process

    assets = prepare_process(DEFAULT_LAB)
    built = rig.assets_built()
    spec = TrialSpec("rotation", 90.0, "fusion", 3)
    trial = _run(spec)
    assert rig.assets_built() == built and trial.vision_frames > 0
    # A received copy (what a Ray worker unpickles from the object store) is used as is
    # and gives the same trial, bit for bit.
    received = pickle.loads(pickle.dumps(assets, protocol=5))
    rig.adopt_camera_assets(received)
    assert rig.camera_assets(*assets.key) is received
    again = _run(spec)
    assert rig.assets_built() == built
    assert json.dumps(dataclasses.asdict(again)) == json.dumps(dataclasses.asdict(trial))
