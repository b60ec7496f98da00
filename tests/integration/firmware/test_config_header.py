"""rc_config.h: every derived constant from the Python reference, as exact hex floats."""

from __future__ import annotations

import math
import re
import subprocess

import pytest

from robot_ctrl import ControllerConfig, HeadingController, load_config
from robot_ctrl.c import COMPILE_FLAGS, SOURCE_DIR, source_paths
from robot_ctrl.c.config import (
    INT_FIELDS,
    c_real,
    firmware_constants,
    render_config_header,
    write_config_header,
)
from sim2d.firmware import fill_params, find_compiler
from tests.integration.firmware.conftest import NO_COMPILER
from tests.integration.firmware.stimulus import CONFIGS


def _flat(constants) -> list[float]:
    """The rc_real constants in header order (the int32 fields left out)."""
    values: list[float] = []
    for fields in constants.values():
        for key, v in fields.items():
            if key in INT_FIELDS:
                continue
            if isinstance(v, tuple) and v and isinstance(v[0], tuple):
                values += [x for row in v for x in row]
            elif isinstance(v, tuple):
                values += list(v)
            else:
                values.append(float(v))
    return values


def test_hex_literals_carry_every_constant_exactly():
    """Each rc_real field is written as its double's exact hex literal, and the
    literals read back (float.fromhex) are exactly the constants."""
    for config in CONFIGS.values():
        text = render_config_header(config)
        constants = firmware_constants(config)
        body = text[text.index("#define RC_CONFIG_INIT"):]
        literals = [float.fromhex(h) for h in re.findall(r"RC_HEX\(([-0-9a-fx.p+]+)\)", body)]
        assert literals == _flat(constants)
        for fields in constants.values():
            for key, value in fields.items():
                if isinstance(value, float):
                    assert f".{key} = {c_real(value)}," in text, key


def test_constants_are_the_reference_objects_values():
    config = CONFIGS["custom3"]
    c = firmware_constants(config)
    ref = HeadingController("kalman", config.robot, config.estimator, 1 / 140, config.gains)
    assert c["kin"]["d"] == ref.kinematics.D and c["kin"]["d_pinv"] == ref.kinematics.D_pinv
    assert c["kin"]["wheel_count"] == 3
    assert c["kalman"]["q_theta"] == ref.estimator._q_theta
    assert c["drive"]["ki_dt_v_per_m"] == ref._ki_dt_v_per_m
    assert c["check"]["compass_correction"] == 1
    assert c["check"]["compass_deviation"] == config.estimator.compass_deviation
    assert math.isclose(c["fusion"]["weight_gyro"] + c["fusion"]["weight_encoder"], 1.0)


def test_literals_for_special_values():
    assert c_real(math.inf) == "((RC_REAL)INFINITY)"
    assert c_real(-0.0) == "RC_HEX(-0x0.0p+0)"
    with pytest.raises(ValueError, match="NaN"):
        c_real(math.nan)


def test_header_from_a_robot_toml(tmp_path):
    toml = tmp_path / "robot7.toml"
    toml.write_text("[robot]\nwheel_angles_deg = [60.0, 180.0, 300.0]\n"
                    "[estimator]\ncompass_deviation = [0.01, 0.0, 0.02, 0.0, -0.01]\n",
                    encoding="utf-8")
    config = load_config(toml)
    out = write_config_header(config, tmp_path / "rc_config.h", source=toml.name)
    text = out.read_text(encoding="utf-8")
    assert "#define RC_CONFIG_WHEEL_COUNT 3" in text and "robot7.toml" in text
    assert ".compass_correction = 1," in text
    assert "wheel_angles_deg = [60.0, 180.0, 300.0]" in text  # the source, as a comment


def test_compiled_header_equals_the_constants_bytewise(rc_double, rc_float):
    """RC_CONFIG_INIT, compiled, is the struct the binding fills from the same constants."""
    constants = firmware_constants(ControllerConfig())
    for built in (rc_double, rc_float):
        ffi, lib = built.ffi, built.lib
        from_header = ffi.new("rc_params *")
        lib.rc_config_params(from_header)
        filled = fill_params(built, constants)
        assert bytes(ffi.buffer(from_header)) == bytes(ffi.buffer(filled)), built.precision


@pytest.mark.parametrize("precision", ["float32", "double"])
def test_firmware_compiles_warning_free_with_the_header(tmp_path, precision):
    """The sources and a program using RC_CONFIG_INIT, with the firmware flags and -pedantic;
    the float32 objects call only single-precision libm functions."""
    cc = find_compiler()
    if cc is None:
        pytest.skip(NO_COMPILER)
    write_config_header(CONFIGS["custom3"], tmp_path / "rc_config.h")
    main = tmp_path / "main.c"
    main.write_text('#include "rc_config.h"\nint main(void)\n{\n'
                    "    static const rc_params p = RC_CONFIG_INIT;\n    rc_state s;\n"
                    "    rc_sample in = {0};\n    rc_output out;\n"
                    "    if (rc_init(&s, &p, RC_MODE_KALMAN) != RC_OK) return 1;\n"
                    "    rc_step(&s, &p, &in, 0, &out);\n    return 0;\n}\n", encoding="utf-8")
    defines = ["-DRC_DOUBLE"] if precision == "double" else []
    objects = []
    for src in (*source_paths(), main):
        obj = tmp_path / (src.stem + ".o")
        done = subprocess.run([cc, *COMPILE_FLAGS, "-pedantic", "-O2", *defines, "-I",
                               str(tmp_path), "-I", str(SOURCE_DIR), "-c", str(src), "-o",
                               str(obj)], capture_output=True, text=True, check=False)
        assert done.returncode == 0 and done.stderr == "", done.stderr
        objects.append(str(obj))
    exe = tmp_path / "rc_main"
    done = subprocess.run([cc, *objects, "-lm", "-o", str(exe)], capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert subprocess.run([str(exe)], check=False).returncode == 0
    nm = subprocess.run(["nm", "-u", *objects[:-1]], capture_output=True, text=True, check=False)
    if nm.returncode == 0 and precision == "float32":
        undefined = {line.split()[-1] for line in nm.stdout.splitlines() if " U " in line}
        doubles = undefined & {"fmod", "sqrt", "cos", "sin", "pow", "hypot", "fabs", "frexp",
                               "ldexp"}
        assert not doubles, f"the float32 step calls double routines: {sorted(doubles)}"
