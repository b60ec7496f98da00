"""``smallsize firmware config``: the header is written once, whole, and bad input is refused."""

import re

from experiments.cli import main
from robot_ctrl import config_to_toml
from robot_ctrl.c.config import render_config_header


def test_writes_the_header_the_reference_renders(tmp_path, capsys):
    out = tmp_path / "rc_config.h"
    assert main(["firmware", "config", "--out", str(out)]) == 0
    text = out.read_text(encoding="utf-8")
    assert text == render_config_header(None, 1.0 / 140.0, "the default configuration")
    assert "RC_CONFIG_INIT" in text
    assert re.search(r"0x1\.[0-9a-f]+p[-+]?\d+", text)      # exact hex floats
    assert "55 constants, 4 wheels" in capsys.readouterr().out


def test_refuses_to_replace_a_header_without_force_and_names_the_flag(tmp_path, capsys):
    out = tmp_path / "rc_config.h"
    out.write_text("/* edited by hand */\n", encoding="utf-8")
    assert main(["firmware", "config", "--out", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_text(encoding="utf-8") == "/* edited by hand */\n"
    assert main(["firmware", "config", "--out", str(out), "--force"]) == 0
    assert "RC_CONFIG_INIT" in out.read_text(encoding="utf-8")


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot]\nwheel_angles_deg = [0, 0, 0, 0]\n", encoding="utf-8")
    out = tmp_path / "rc_config.h"
    assert main(["firmware", "config", str(bad), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "wheel_angles_deg" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    assert main(["firmware", "config", "--out", str(out), "--rate-hz", "0.5"]) == 2
    assert "--rate-hz" in capsys.readouterr().err
    toml = tmp_path / "robot.toml"
    toml.write_text(config_to_toml(__import__("robot_ctrl").ControllerConfig()), "utf-8")
    assert main(["firmware", "config", str(toml), "--out", str(toml), "--force"]) == 2
    assert toml.read_text("utf-8").startswith("#") or "[robot]" in toml.read_text("utf-8")
