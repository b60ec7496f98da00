"""Studies (experiments/study.py, ``smallsize study``): the grid, the keys checked through
the TOML mappings, the tidy table, the 95 % intervals, and the same table on 1 and 2
workers."""

from __future__ import annotations

import csv
import json
import math

import pytest

from experiments import study
from experiments.cli import main
from experiments.execution import Backend

SPEC = """
title = "gyro scale error"
kind = "rotation"
modes = ["encoder", "fusion"]
seeds = 3
seed = 5
target_deg = 180

[sim]
sensors.gyro.scale_factor_error_std = [0.0, 0.02]

[robot]
"estimator.complementary_gain_per_s" = [1.5]
"""


def cli(capsys, argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_grid_order_and_cells_carry_the_values():
    spec = study.spec_from_toml(SPEC)
    assert [k.column for k in spec.keys] == ["sim.sensors.gyro.scale_factor_error_std",
                                             "robot.estimator.complementary_gain_per_s"]
    assert spec.cells == [(0.0, 1.5), (0.02, 1.5)]
    todo = study.tasks(spec)
    assert len(todo) == 2 * 2 * 3
    assert todo[0] == study.StudyTask(0, "encoder", 5, 180.0)
    assert todo[3] == study.StudyTask(0, "fusion", 5, 180.0)
    assert todo[-1] == study.StudyTask(1, "fusion", 7, 180.0)
    labs = study.build_labs(spec)
    assert labs[1].sim.sensors.gyro.scale_factor_error_std == 0.02
    assert labs[0].sim.sensors.gyro.scale_factor_error_std == 0.0
    assert all(lab.robot.estimator.complementary_gain_per_s == 1.5 for lab in labs)


@pytest.mark.parametrize("text, message", [
    ('[sim]\nsensors.gyro.scale_factr = [0.1]\n',
     "[sim] sensors.gyro.scale_factr: unknown key"),
    ('[robot]\nestimator.nope = [1.0]\n', "[robot] [estimator]: unknown key(s) nope"),
    ('[sim]\nsensors.gyro.scale_factor_error_std = [-1.0]\n',
     "[sim] sensors.gyro.scale_factor_error_std: must be finite and >= 0"),
    ('[sim]\nsensors.gyro.scale_factor_error_std = 0.1\n',
     "sim.sensors.gyro.scale_factor_error_std: must be a list of values"),
    ('modes = ["gyro"]\n', "modes: must be a list of"),
    ('kind = "match"\n[sim]\ncamera.height_m = [3.0]\n',
     "sim.camera.height_m: a match does not use the lab camera"),
    ('sedes = 3\n', "sedes: unknown key(s)"),
])
def test_a_bad_spec_is_one_line_naming_the_key(text, message):
    with pytest.raises(study.StudyError) as info:
        study.spec_from_toml(text)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_confidence_interval_is_student_t():
    e = study.estimate([1.0, 2.0, 3.0, 4.0, math.nan])
    assert e.n == 4
    assert e.mean == pytest.approx(2.5)
    # t(0.975, 3) = 3.182446; s = 1.290994; half = 3.182446 · s / 2 = 2.054269
    assert e.ci95_low == pytest.approx(2.5 - 2.054269, abs=1e-5)
    assert e.ci95_high == pytest.approx(2.5 + 2.054269, abs=1e-5)
    assert math.isnan(study.estimate([3.0]).ci95_low)
    assert study.estimate([]).n == 0


def test_same_table_on_one_and_two_workers_and_the_gyro_error_reaches_fusion():
    spec = study.spec_from_toml(SPEC)
    one = study.run_study(spec, Backend("local", 1))
    two = study.run_study(spec, Backend("local", 2))
    assert study.table_csv(one) == study.table_csv(two)
    rows = list(csv.DictReader(study.table_csv(one).splitlines()))
    assert len(rows) == 12
    by = {(r["mode"], r["sim.sensors.gyro.scale_factor_error_std"], r["seed"]): r for r in rows}
    # The encoder-only estimator does not read the gyro: identical with and without error.
    for seed in ("5", "6", "7"):
        assert by[("encoder", "0.0", seed)]["truth_error_deg"] == \
            by[("encoder", "0.02", seed)]["truth_error_deg"]
    # Fusion does: a 2 % scale-factor error changes its turns.
    assert any(by[("fusion", "0.0", s)]["truth_error_deg"]
               != by[("fusion", "0.02", s)]["truth_error_deg"] for s in ("5", "6", "7"))
    doc = study.summary_document(one)
    assert len(doc["cells"]) == 4
    cell = doc["cells"][0]
    assert cell["cell"] == {"mode": "encoder", "target_deg": 180.0,
                            "sim.sensors.gyro.scale_factor_error_std": 0.0,
                            "robot.estimator.complementary_gain_per_s": 1.5}
    m = cell["metrics"]["truth_error_deg"]
    assert m["n"] == 3
    values = [float(by[("encoder", "0.0", s)]["truth_error_deg"]) for s in ("5", "6", "7")]
    assert m["mean"] == pytest.approx(sum(values) / 3, abs=1e-8)
    assert m["ci95_low"] < m["mean"] < m["ci95_high"]


def test_cli_writes_the_table_and_refuses_to_overwrite_without_force(capsys, tmp_path):
    spec_path = tmp_path / "spec.toml"
    spec_path.write_text('kind = "rotation"\nmodes = ["fusion"]\nseeds = 2\n'
                         'target_deg = [90, 180]\n', encoding="utf-8")
    out = tmp_path / "out"
    code, _stdout, err = cli(capsys, ["study", spec_path, "--out", out, "--no-progress",
                                     "--jobs", "1"])
    assert code == 0, err
    rows = list(csv.DictReader((out / "study.csv").read_text().splitlines()))
    assert [(r["target_deg"], r["seed"]) for r in rows] == [("90.0", "1"), ("90.0", "2"),
                                                           ("180.0", "1"), ("180.0", "2")]
    doc = json.loads((out / "summary.json").read_text())
    assert doc["tasks"] == 4 and len(doc["cells"]) == 2
    assert "| mode | target_deg |" in (out / "summary.md").read_text()
    before = (out / "study.csv").read_bytes()
    code, _stdout, err = cli(capsys, ["study", spec_path, "--out", out, "--no-progress"])
    assert code == 2
    assert err == f"smallsize study: --out: {out / 'study.csv'} exists; pass --force to " \
                  "replace it\n"
    assert (out / "study.csv").read_bytes() == before
    code, _stdout, err = cli(capsys, ["study", spec_path, "--out", out, "--no-progress",
                                     "--force", "--jobs", "2"])
    assert code == 0
    assert (out / "study.csv").read_bytes() == before  # same table on two workers
    assert sorted(p.name for p in out.iterdir()) == ["study.csv", "summary.json",
                                                     "summary.md"]


def test_match_study_rows_have_both_sides(capsys, tmp_path):
    spec = study.spec_from_toml('kind = "match"\nmodes = ["encoder"]\nseeds = 1\n'
                                'duration_s = 4\n')
    result = study.run_study(spec)
    rows = list(csv.DictReader(study.table_csv(result).splitlines()))
    assert len(rows) == 1
    assert rows[0]["mode"] == "encoder" and rows[0]["seed"] == "1"
    assert set(study.MATCH_METRICS) <= set(rows[0])
    assert float(rows[0]["blue_goals"]) >= 0


MATCH_GRID = ('kind = "match"\nmodes = ["fusion"]\nseeds = 1\nduration_s = 2\n[sim]\n'
              'sensors.gyro.scale_factor_error_std = [0.005, 0.2]\n'
              '[robot]\nestimator.complementary_gain_per_s = [0.8]\n')


def test_a_match_is_built_from_each_cells_configuration():
    from experiments.match import MatchConfig, _Match

    spec = study.spec_from_toml(MATCH_GRID)
    labs = study.build_labs(spec)
    assert [lab.sim.sensors.gyro.scale_factor_error_std for lab in labs] == [0.005, 0.2]
    for lab in labs:
        world = _Match(MatchConfig(duration_s=2.0, robots_per_team=2, sim=lab.sim,
                                   controller=lab.robot)).world
        assert world.sensor_suite == lab.sim.sensors
        for key in world.robots():
            assert world.robot_spec(*key) == lab.sim.robot
            assert world.robot_controller(*key).config.complementary_gain_per_s == 0.8


@pytest.mark.claims
def test_a_match_study_cell_plays_its_configuration():
    # A gyro scale error of 20 % changes the fused robots' turns, so the match; the
    # default value's cell is the plain match of that seed.
    from experiments.match import MatchConfig, run_match, without_wall_time

    labs = study.build_labs(study.spec_from_toml(MATCH_GRID))

    def doc(**lab):
        return without_wall_time(run_match(MatchConfig(duration_s=2.0, seed=1,
                                                       robots_per_team=2, **lab)).to_json())

    default = doc()
    assert doc(sim=labs[0].sim) == default
    assert doc(sim=labs[1].sim) != default
