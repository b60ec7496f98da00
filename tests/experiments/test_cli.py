import json
import math

import pytest

from experiments.cli import main
from robot_ctrl import ControllerConfig, load_config


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.startswith("smallsize ")


def test_bench_control_json(capsys):
    assert main(["bench", "control", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["step_us"]) == {"encoder", "fusion", "kalman"}
    # What the bench reports, not how fast (benches measure, tests do not time): a
    # finite, positive cost per step for each mode.
    assert all(isinstance(v, float) and math.isfinite(v) and v > 0
               for v in data["step_us"].values())


def test_config_dump_and_check(tmp_path, capsys):
    path = tmp_path / "robot.toml"
    assert main(["config", "dump", "--out", str(path)]) == 0
    assert load_config(path) == ControllerConfig()
    assert main(["config", "check", str(path)]) == 0
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nwheel_radius_m = 0\n", encoding="utf-8")
    assert main(["config", "check", str(bad)]) == 2
    assert "wheel_radius_m" in capsys.readouterr().err
