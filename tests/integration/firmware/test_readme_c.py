"""The C example of the README's "Firmware" section compiles, links and runs as written
(with the three callbacks it leaves to the team filled in)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

import robot_ctrl.c as rc_c
from robot_ctrl.c.config import write_config_header
from sim2d.firmware import find_compiler

README = Path(__file__).resolve().parents[3] / "README.md"

BOARD = "static int my_board;\n"
CALLBACKS = """
static int periods;
static void read_sensors(void *ctx, rc_sample *in)
{
    int i;
    (void)ctx;
    for (i = 0; i < params.kin.wheel_count; i++) {
        in->wheel_mps[i] = RC_LIT(0.0);
    }
    in->gyro_rad_s = RC_LIT(0.0);
    in->has_wheels = 1;
    in->has_gyro = 1;
    in->has_compass = 0;
}
static int latest_command(void *ctx, rc_command *out)
{
    (void)ctx;
    out->vx_mps = RC_LIT(0.0);
    out->vy_mps = RC_LIT(0.5);
    out->heading_rad = RC_LIT(1.0);
    out->heading_unwrapped = 0;
    return periods++ < 10;   /* ten commands, then the radio goes quiet */
}
static void write_voltages(void *ctx, const rc_real *v, int32_t n) { (void)ctx; (void)v; (void)n; }
int main(void)
{
    int i;
    control_init();
    for (i = 0; i < 100; i++) {
        control_tick();
    }
    /* 10 commanded periods, 35 of timeout, then 55 watchdog stops */
    return (robot.steps == 100 && robot.watchdog_stops == 55) ? 0 : 1;
}
"""


def test_the_readme_firmware_example_builds_and_runs(tmp_path):
    if find_compiler() is None:
        pytest.skip("no C compiler")
    blocks = re.findall(r"```c\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert len(blocks) == 1
    write_config_header(None, tmp_path / "rc_config.h")
    (tmp_path / "main.c").write_text(BOARD + blocks[0] + CALLBACKS, encoding="utf-8")
    exe = tmp_path / "example"
    build = subprocess.run(
        [find_compiler(), *rc_c.COMPILE_FLAGS, "-I", str(rc_c.SOURCE_DIR), "-I", str(tmp_path),
         str(tmp_path / "main.c"), *map(str, rc_c.source_paths()), "-lm", "-o", str(exe)],
        capture_output=True, text=True, check=False)
    assert build.returncode == 0, build.stderr
    assert subprocess.run([str(exe)], check=False).returncode == 0
