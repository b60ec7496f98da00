"""``smallsize sim turn|render|config``: simulator scenarios and the simulator's TOML.

``sim config`` writes and checks the simulator's parameters (:mod:`sim2d.config`):
a team's own robot as built, its sensors, the ball and the camera; the
controller's file (``smallsize config``) holds the nominal values the robot
believes.
"""

from __future__ import annotations

import argparse
import math
import sys

from experiments.cli.common import (
    MAX_ANGLE_DEG,
    MAX_TRIALS,
    ONE_DAY_S,
    add_allow_long,
    add_force,
    address_arg,
    angle_deg,
    check_count,
    check_duration,
    check_seed_span,
    fail,
    interface_arg,
    lab_from_args,
    positive_float,
    seed,
    ttl_arg,
    write_text_output,
)


def _cmd_sim_turn(args: argparse.Namespace) -> int:
    from experiments.paper import TABLE1_AFTER_DEG, TABLE1_BEFORE_DEG
    from experiments.rotation import run_rotation_trial, summarise

    message = (check_count(args.trials, "--trials", MAX_TRIALS)
               or check_seed_span(args.seed, args.trials, "--trials"))
    if message:
        return fail("sim turn", message)
    lab = lab_from_args(args, "sim turn")
    if lab is None:
        return 2
    source = "camera + vision" if args.vision else "simulator truth"
    print(f"Rotate in place on the lab floor (as-built robots, measured by {source}), "
          f"{args.trials} trial(s) per cell, seeds from {args.seed}")
    extra = f" {'truth err':>9}" if args.vision else ""
    print(f"{'target':>7} {'mode':>8} {'mean err':>9} {'mean |err|':>10} {'std':>6}{extra}"
          f"   paper: before  after")
    for target in args.angles:
        for mode in args.modes:
            trials = [run_rotation_trial(target, mode, args.seed + k, vision=args.vision,
                                         lab=lab) for k in range(args.trials)]
            s = summarise(trials, vision=args.vision)
            before = TABLE1_BEFORE_DEG.get(int(target))
            after = TABLE1_AFTER_DEG.get(int(target))
            paper = (f"{before:14.2f} {after:6.2f}" if before is not None and after is not None
                     else "")
            truth = (f" {summarise(trials).mean_error_deg:8.2f}°" if args.vision else "")
            print(f"{target:6.0f}° {mode:>8} {s.mean_error_deg:8.2f}° {s.mean_abs_error_deg:9.2f}° "
                  f"{s.std_error_deg:5.2f}°{truth}  {paper}")
    return 0



def _cmd_sim_render(args: argparse.Namespace) -> int:
    from experiments.outputs import OutputError
    from experiments.scenes import render_scene

    if args.seconds is not None:
        message = check_duration(args.seconds, "--seconds", args.allow_long)
        if message:
            return fail("sim render", message)
    out = args.out or f"out/render-{args.scene}"
    try:
        result = render_scene(args.scene, out, seed=args.seed, seconds=args.seconds,
                              mp4=not args.no_mp4)
    except (ValueError, OSError, OutputError) as exc:
        return fail("sim render", exc)
    print(f"{result.frames} frames ({result.seconds:g} s at 60 fps) → {result.out_dir}/"
          "{video.avi, video.mp4, calibration.yaml, truth.csv}")
    return 0



def _register_sim_config(sim_sub: argparse._SubParsersAction) -> None:
    """Add ``config dump`` and ``config check`` to the ``smallsize sim`` subcommands."""
    config = sim_sub.add_parser("config", help="simulator parameters: robot as built, sensors, "
                                "ball, camera (TOML)")
    config_sub = config.add_subparsers(dest="sim_config_command", metavar="ACTION")
    dump = config_sub.add_parser("dump", help="write the default simulator parameters as "
                                 "commented TOML")
    dump.add_argument("--out", help="file to write (default: stdout; an existing file is "
                      "kept unless --force)")
    add_force(dump)
    dump.set_defaults(func=_cmd_dump)
    check = config_sub.add_parser("check", help="validate a simulator parameter file and "
                                  "summarise it")
    check.add_argument("file")
    check.set_defaults(func=_cmd_check)


def _cmd_dump(args: argparse.Namespace) -> int:
    from sim2d.config import SimConfig, sim_config_to_toml

    return write_text_output(sim_config_to_toml(SimConfig()), args.out, "sim config dump",
                             force=args.force)


def _cmd_check(args: argparse.Namespace) -> int:
    from sim2d.config import load_sim_config

    try:
        cfg = load_sim_config(args.file)
    except (OSError, ValueError) as exc:
        print(f"{args.file}: {exc}", file=sys.stderr)
        return 2
    errors = cfg.robot.errors
    gyro = cfg.sensors.gyro
    cam = cfg.camera
    print(f"{args.file}: ok")
    print(f"  robot:   {cfg.robot.chassis.mass_kg:g} kg, wheel radius error "
          f"{100.0 * errors.radius_mean:+.2f} % (± {100.0 * errors.radius_std:.2f} % per wheel), "
          f"contact distance error {100.0 * errors.distance_mean:+.2f} %")
    print(f"  gyro:    noise {math.degrees(gyro.noise_density_rad_s_rthz):.4g} °/s/√Hz, "
          f"scale error σ {100.0 * gyro.scale_factor_error_std:.2f} %")
    print(f"  compass: deviation amplitude {cfg.sensors.compass.deviation_amplitude_deg:g}°")
    print(f"  camera:  {cam.width_px} × {cam.height_px} px at {cam.fps:g} fps, "
          f"{cam.camera_xyz_m[2]:g} m above the floor")
    return 0


def _cmd_sim_serve(args: argparse.Namespace) -> int:
    from pathlib import Path

    from experiments.outputs import OutputError, check_file
    from experiments.serve import ServeOptions, run_cli

    if args.duration is not None:
        message = check_duration(args.duration, "--duration", args.allow_long)
        if message:
            return fail("sim serve", message)
    ports = {"--control-port": args.control_port, "--blue-port": args.blue_port,
             "--yellow-port": args.yellow_port}
    if len(set(ports.values())) < 3:
        return fail("sim serve", "--control-port, --blue-port and --yellow-port must differ, "
                                 f"got {', '.join(f'{k} {v}' for k, v in ports.items())}")
    record = None
    if args.record is not None:
        try:
            record = check_file(args.record, option="--record", force=args.force)
        except OutputError as exc:
            return fail("sim serve", exc)
    options = ServeOptions(
        division=args.division, seed=args.seed,
        speed=None if args.max_speed else args.speed, vision=args.vision_address,
        control_port=args.control_port, blue_port=args.blue_port,
        yellow_port=args.yellow_port, referee=args.referee,
        referee_address=args.referee_address, record=Path(record) if record else None,
        duration_s=args.duration, multicast_interface=args.multicast_interface,
        ttl=args.ttl, listen_host=args.listen, mode=args.mode, controller=args.controller,
        estimates=args.estimate_address if args.estimates else None)
    return run_cli(options)


def _register_sim_serve(sim_sub: argparse._SubParsersAction) -> None:
    """Add ``serve`` (the SSL simulation protocol) to the ``smallsize sim`` subcommands."""
    from experiments.cli.common import bounded_int

    port = bounded_int(1, 65535)
    serve = sim_sub.add_parser(
        "serve", help="run the simulator as an SSL simulator: simulation protocol, vision "
                      "and referee over UDP (docs/protocols.md)")
    serve.add_argument("--division", choices=["B", "A"], default="B",
                       help="B: 9 × 6 m, 6 robots a team (default); A: 12 × 9 m, 11")
    serve.add_argument("--seed", type=seed, default=0, help="seed (default 0)")
    pace = serve.add_mutually_exclusive_group()
    pace.add_argument("--speed", type=positive_float, default=1.0,
                      help="simulated seconds per wall second (default 1)")
    pace.add_argument("--max-speed", action="store_true", help="as fast as possible")
    serve.add_argument("--vision-address", type=address_arg, default="224.5.23.2:10020",
                       help="where detections and geometry go (default 224.5.23.2:10020; "
                            "a unicast 127.0.0.1:PORT works too)")
    serve.add_argument("--control-port", type=port, default=10300,
                       help="SimulatorCommand port (default 10300)")
    serve.add_argument("--blue-port", type=port, default=10301,
                       help="blue RobotControl port (default 10301)")
    serve.add_argument("--yellow-port", type=port, default=10302,
                       help="yellow RobotControl port (default 10302)")
    serve.add_argument("--listen", default="127.0.0.1", metavar="HOST",
                       help="address the three ports are bound to (default 127.0.0.1: this "
                            "host only; 0.0.0.0 for teams on other machines)")
    serve.add_argument("--referee", action=argparse.BooleanOptionalAction, default=True,
                       help="run our automatic referee and publish Referee messages "
                            "(default: on)")
    serve.add_argument("--referee-address", type=address_arg, default="224.5.23.1:10003",
                       help="where the referee messages go (default 224.5.23.1:10003)")
    serve.add_argument("--estimates", action=argparse.BooleanOptionalAction, default=True,
                       help="publish each robot's true and believed heading every frame "
                            "(HeadingEstimates, for smallsize view; default: on)")
    serve.add_argument("--estimate-address", type=address_arg, default="224.5.23.2:10040",
                       help="where the heading estimates go (default 224.5.23.2:10040)")
    serve.add_argument("--record", metavar="FILE.log",
                       help="write every published packet to this SSL log file (.log.gz: "
                            "compressed); kept when interrupted")
    add_force(serve)
    serve.add_argument("--duration", type=positive_float, default=None, metavar="S",
                       help="stop after S simulated seconds (default: run until Ctrl-C)")
    add_allow_long(serve, "--duration")
    serve.add_argument("--mode", choices=["encoder", "fusion", "kalman"], default="fusion",
                       help="every robot's onboard heading estimator (default fusion)")
    serve.add_argument("--controller", choices=["python", "firmware"], default="python",
                       help="the robots' controller: robot_ctrl's Python (default) or its "
                            "C99 firmware (needs a C compiler; the same robots bit for bit)")
    serve.add_argument("--multicast-interface", type=interface_arg, default="127.0.0.1",
                       metavar="IP",
                       help="interface multicast leaves through (default 127.0.0.1)")
    serve.add_argument("--ttl", type=ttl_arg, default=0,
                       help="multicast time-to-live (default 0: this host only; 1: the "
                            "local network)")
    serve.set_defaults(func=_cmd_sim_serve)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sim`` (``config``, ``turn``, ``render``, ``serve``) to the ``smallsize``
    subcommands."""

    simp = sub.add_parser("sim", help="simulator scenarios")
    sim_sub = simp.add_subparsers(dest="sim_command", metavar="SCENARIO")
    _register_sim_config(sim_sub)
    _register_sim_serve(sim_sub)
    turn = sim_sub.add_parser("turn", help="rotate in place and report the heading error "
                              "per estimator (the paper's Table 1, from simulator truth)")
    turn.add_argument("--angles", type=angle_deg, nargs="+", default=[90, 180, 270, 360],
                      help="turns, degrees, counter-clockwise positive (each within "
                           f"±{MAX_ANGLE_DEG:g}: at most ten turns either way)")
    turn.add_argument("--modes", nargs="+", default=["encoder", "fusion", "kalman"],
                      choices=["encoder", "fusion", "kalman"])
    turn.add_argument("--trials", type=int, default=3,
                      help=f"trials per angle and mode (1-{MAX_TRIALS}, default 3)")
    turn.add_argument("--seed", type=seed, default=0,
                      help="seed of the first trial (0 <= seed, seed + trials - 1 < 2**63; "
                           "default 0)")
    turn.add_argument("--vision", action="store_true",
                      help="measure through the overhead camera and vision (truth beside it)")
    turn.add_argument("--sim", metavar="SIM.toml", help="simulator configuration (TOML)")
    turn.add_argument("--robot", metavar="ROBOT.toml", help="controller configuration (TOML)")
    turn.add_argument("--design", metavar="ROBOT.toml",
                      help="geometry the robot was built to (default: --robot's)")
    turn.set_defaults(func=_cmd_sim_turn)
    from experiments.scene_catalog import SCENE_CATALOG

    render = sim_sub.add_parser(
        "render", help="render a scripted scene: video + calibration + truth",
        description="Scenes: " + "; ".join(
            f"{name}: {description}" for name, (description, _) in SCENE_CATALOG.items()))
    render.add_argument("scene", choices=sorted(SCENE_CATALOG))
    render.add_argument("--out", help="output folder (default out/render-SCENE); its four "
                        "files are replaced together once all are complete")
    render.add_argument("--seed", type=seed, default=1, help="seed, 0 <= N < 2**63 (default 1)")
    render.add_argument("--seconds", type=positive_float, default=None,
                        help=f"length, s (> 0, at most {ONE_DAY_S:g} without --allow-long; "
                             "default: the scene's)")
    add_allow_long(render, "--seconds")
    render.add_argument("--no-mp4", action="store_true", help="skip the viewing copy")
    render.set_defaults(func=_cmd_sim_render)
