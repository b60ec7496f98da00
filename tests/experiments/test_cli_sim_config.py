"""``smallsize sim config dump|check`` from the command line."""

from experiments.cli import main
from sim2d.config import SimConfig, load_sim_config, sim_config_from_toml


def test_cli_dump_and_check(tmp_path, capsys) -> None:
    out = tmp_path / "sim" / "robot_sim.toml"
    assert main(["sim", "config", "dump", "--out", str(out)]) == 0
    assert load_sim_config(out) == SimConfig()
    capsys.readouterr()
    assert main(["sim", "config", "check", str(out)]) == 0
    report = capsys.readouterr().out
    for expected in ("2.5 kg", "+1.50 %", "0.05 °/s/√Hz", "deviation amplitude 2°",
                     "780 × 580 px at 60 fps", "4 m above"):
        assert expected in report
    assert main(["sim", "config", "dump"]) == 0
    assert sim_config_from_toml(capsys.readouterr().out) == SimConfig()
    bad = tmp_path / "bad.toml"
    bad.write_text("[sensors.gyro]\nnoise_ut = 0.1\n", encoding="utf-8")
    assert main(["sim", "config", "check", str(bad)]) == 2
    assert "sensors.gyro.noise_ut: unknown key" in capsys.readouterr().err
