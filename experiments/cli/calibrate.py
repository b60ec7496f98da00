"""``smallsize calibrate-kinematics``: fit r and R from a camera drive, write the robot TOML."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from experiments.cli.common import add_force, fail, seed

DEFAULT_OUT = "out/kinematics/robot.toml"


def register(sub: Any) -> None:
    """Add ``calibrate-kinematics`` to the ``smallsize`` subcommands ``sub``."""
    cal = sub.add_parser(
        "calibrate-kinematics",
        help="fit the effective wheel radius r and contact distance R from a camera-measured "
             "drive and write the robot's TOML",
        description="Drive an as-built robot for 14 s under the overhead camera (turns in "
                    "place both ways, forward/back, sideways), fit r and R by least squares "
                    "from its encoder counts against the vision poses, and write the robot "
                    "configuration with the fitted values.")
    cal.add_argument("--seed", type=seed, default=1,
                     help="the simulated robot (build, sensors), 0 <= N < 2**63 (default 1)")
    cal.add_argument("--out", default=None,
                     help=f"TOML to write (default {DEFAULT_OUT}, replaced on every run; a file "
                          "named here is not replaced without --force)")
    add_force(cal)
    cal.add_argument("--config", help="start from this robot TOML (default: nominal values)")
    cal.add_argument("--sim", metavar="SIM.toml",
                     help="simulator configuration (TOML): the robot as built, sensors, camera")
    cal.add_argument("--verify", action="store_true",
                     help="also rotate 360° encoder-only with nominal and calibrated kinematics")
    cal.add_argument("--json", action="store_true", help="print JSON")
    cal.set_defaults(func=_cmd_calibrate_kinematics)


def _mm(value_m: float) -> float:
    return round(1000.0 * value_m, 4)


def _cmd_calibrate_kinematics(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from experiments.kinematics_cal import (
        CALIBRATION_DRIVE,
        calibrate_kinematics,
        effective_kinematics,
        simulated_build,
        verify_calibration,
        write_calibration,
    )
    from experiments.lab import Lab
    from experiments.outputs import OutputError, OutputSet

    out = args.out if args.out is not None else DEFAULT_OUT
    outputs = OutputSet(inputs=(args.config, args.sim), force=args.force or args.out is None)
    try:
        lab = Lab.from_files(args.sim, args.config)
        base = lab.robot
        tmp = outputs.file(out, "--out")  # checked before the drive, renamed after it
        with outputs:
            started = time.perf_counter()
            cal = calibrate_kinematics(args.seed, base, lab=lab)
            wall_s = time.perf_counter() - started
            write_calibration(cal, tmp)
            verification = verify_calibration(cal) if args.verify else None
    except (ValueError, OSError, OutputError) as exc:
        outputs.discard()
        return fail("calibrate-kinematics", exc)
    path = Path(out)
    true_r, true_big_r = effective_kinematics(simulated_build(args.seed, cal.nominal, lab=lab))
    fit = cal.fit
    nominal_r = cal.nominal.wheel_radius_m
    nominal_big_r = float(np.mean(cal.nominal.wheel_distances_m))
    drive_s = sum(seg.seconds for seg in CALIBRATION_DRIVE)
    if args.json:
        doc: dict[str, Any] = {
            "seed": cal.seed, "out": str(path), "wall_time_s": round(wall_s, 2),
            "drive_s": drive_s, "frames": cal.frames, "frames_seen": cal.frames_seen,
            "frames_used": cal.frames_used, "windows_used": fit.windows_used,
            "windows_rejected": fit.windows_rejected,
            "wheel_radius_mm": {"nominal": _mm(nominal_r), "fitted": _mm(fit.wheel_radius_m),
                                "fitted_se": _mm(fit.wheel_radius_se_m),
                                "simulator_truth": _mm(true_r)},
            "wheel_distance_mm": {"nominal": _mm(nominal_big_r),
                                  "fitted": _mm(fit.wheel_distance_m),
                                  "fitted_se": _mm(fit.wheel_distance_se_m),
                                  "simulator_truth": _mm(true_big_r)},
            "residual_rms_mm": round(fit.residual_rms_mm, 4),
            "residual_rms_rad": fit.residual_rms_rad,
        }
        if verification is not None:
            doc["verify"] = {
                "target_deg": verification.target_deg,
                "encoder_error_nominal_deg": round(verification.nominal.truth_error_deg, 3),
                "encoder_error_calibrated_deg": round(verification.calibrated.truth_error_deg,
                                                      3),
                "improvement": (round(verification.improvement, 1)
                                if math.isfinite(verification.improvement) else None),
            }
        print(json.dumps(doc))
        return 0
    print(f"Kinematic calibration: {drive_s:g} s drive on the lab floor, robot seed {cal.seed}, "
          f"{cal.frames} camera frames at 20 Hz ({cal.frames_seen} seen, {cal.frames_used} in "
          f"{fit.windows_used} windows, {fit.windows_rejected} rejected), {wall_s:.1f} s")
    print(f"{'':20s} {'r (mm)':>18s} {'R (mm)':>18s} {'R/r':>8s}")
    rows = (("nominal", nominal_r, None, nominal_big_r, None),
            ("fitted", fit.wheel_radius_m, fit.wheel_radius_se_m, fit.wheel_distance_m,
             fit.wheel_distance_se_m),
            ("simulator truth *", true_r, None, true_big_r, None))
    for name, r, r_se, big_r, big_r_se in rows:
        r_txt = f"{1000 * r:.4f}" + (f" ± {1000 * r_se:.4f}" if r_se is not None else "")
        big_txt = f"{1000 * big_r:.4f}" + (f" ± {1000 * big_r_se:.4f}"
                                           if big_r_se is not None else "")
        print(f"  {name:18s} {r_txt:>18s} {big_txt:>18s} {big_r / r:8.5f}")
    print(f"  residual: {fit.residual_rms_mm:.3f} mm RMS of wheel travel per window "
          f"({fit.residual_rms_rad:.2e} rad)")
    print("  * the simulator's as-built effective values; a real team would not know them")
    print(f"wrote {path} (smallsize config check {path})")
    if verification is not None:
        v = verification
        ratio = f"{v.improvement:.0f}x smaller" if math.isfinite(v.improvement) else "exact"
        print(f"Encoder-only rotation by {v.target_deg:g}° (same robot, simulator truth): "
              f"nominal {v.nominal.truth_error_deg:+.2f}°, calibrated "
              f"{v.calibrated.truth_error_deg:+.2f}° ({ratio}); per-wheel scatter predicts "
              f"{v.predicted_calibrated_deg:+.2f}°")
    return 0
