"""``smallsize bench control|sim|render|vision|firmware|net|study`` (``bench match`` joins
from :mod:`.match`)."""

from __future__ import annotations

import argparse
import json
import math

from experiments.cli.common import add_force


def _cmd_bench_control(args: argparse.Namespace) -> int:
    from experiments.bench import bench_control

    result = bench_control()
    if args.json:
        print(json.dumps({"step_us": {k: round(v, 3) for k, v in result.step_us.items()}}))
        return 0
    print(f"HeadingController.step, median of repeated runs (budget {result.budget_us:.0f} µs "
          "at 140 Hz)")
    for mode, us in result.step_us.items():
        print(f"  {mode:8s} {us:8.2f} µs   {100.0 * us / result.budget_us:5.2f} % of budget")
    return 0


def _cmd_bench_sim(args: argparse.Namespace) -> int:
    from experiments.bench import bench_sim
    from experiments.cli.common import fail

    try:
        result = bench_sim(controller=args.controller)
    except ValueError as exc:
        return fail("bench sim", exc)
    fw = result.rtf_12_robots_firmware
    if args.json:
        print(json.dumps({
            "controller": result.controller,
            "rtf_single": round(result.rtf_single, 2),
            "rtf_single_python": round(result.rtf_single_python, 2),
            "rtf_12_robots": round(result.rtf_12_robots, 2),
            "rtf_12_robots_python": round(result.rtf_12_robots_python, 2),
            "rtf_12_robots_firmware": None if fw is None else round(fw, 2),
            "firmware_speedup": (None if result.firmware_speedup is None
                                 else round(result.firmware_speedup, 2)),
            "rtf_push_12_robots": round(result.rtf_push_12_robots, 2),
            "scaling": [{"robots": p.robots, "rtf": round(p.rtf, 2),
                         "pymunk_alone_rtf": round(p.reference_pymunk_rtf, 1),
                         "ratio": round(p.ratio, 4)} for p in result.scaling],
            "reference": {"pymunk_alone_rtf": round(result.reference_pymunk_rtf, 1),
                          "push_pymunk_alone_rtf": round(result.reference_push_pymunk_rtf,
                                                         1)}}))
        return 0
    print(f"Simulated seconds per wall second (median of 5 runs of 5 s; {result.controller} "
          "controllers unless named)")
    print(f"  one robot, lab floor             {result.rtf_single:7.1f} x real time "
          f"(Python controller {result.rtf_single_python:.1f})")
    print(f"  12 robots + ball, Division B     {result.rtf_12_robots_python:7.1f} x real time "
          "(Python controllers)")
    if fw is None:
        print("  12 robots, firmware controllers  (no compiled controller)")
    else:
        print(f"  12 robots, firmware controllers  {fw:7.1f} x real time "
              f"({result.firmware_speedup:.2f}x the Python controllers)")
    print(f"  12 robots pushing, 10 s          {result.rtf_push_12_robots:7.1f} x real time "
          f"(pymunk alone {result.reference_push_pymunk_rtf:.1f})")
    print(f"  reference: pymunk alone, same bodies {result.reference_pymunk_rtf:7.1f} "
          "x real time")
    print("  robots per world:  " + "  ".join(
        f"{p.robots}: {p.rtf:.1f}x ({p.ratio:.3f} of pymunk's {p.reference_pymunk_rtf:.0f}x)"
        for p in result.scaling))
    return 0



def _cmd_bench_render(args: argparse.Namespace) -> int:
    from experiments.bench import bench_render

    fps = bench_render()
    if args.json:
        print(json.dumps({"fps_render": round(fps, 1)}))
    else:
        print(f"camera renderer, 12 robots + ball at 780 × 580: {fps:.0f} frames/s")
    return 0


VISION_SIZES_PX = ((780, 580), (1024, 768), (1920, 1200))
"""Image sizes of ``bench vision``'s resolution series (the same view, finer pixels)."""
VISION_ROBOTS = (0, 12, 22)
"""Robots in view of its content series (780 × 580)."""


def _vision_case(width_px: int, height_px: int, robots: int) -> object:
    """A :class:`vision.bench.SeriesCase`: the lab camera (focal length scaled with the
    width, so every size sees the same field) and ``robots`` robots on a grid, both
    teams, a ball; four frames of one seed."""
    from sim2d import Field
    from sim2d.camera import BallView, CameraParams, FrameRenderer, RobotView
    from vision.bench import SeriesCase

    params = CameraParams(width_px=width_px, height_px=height_px,
                          focal_px=560.0 * width_px / 780.0)
    renderer = FrameRenderer(params.calibration(), Field.lab(), seed=3)
    spots = [(-2.1 + 0.84 * i, -1.15 + 0.77 * j) for j in range(4) for i in range(6)]
    views = [RobotView("blue" if k % 2 else "yellow", k % 16, x + 0.05 * math.sin(k), y,
                       0.9 * k) for k, (x, y) in enumerate(spots[:robots])]
    frames = tuple(renderer.render(views, [BallView(0.35, -0.1)]) for _ in range(4))
    label = f"{width_px}x{height_px}, {robots} robots"
    return SeriesCase(label, frames, renderer.calibration, robots)


def _cmd_bench_vision(args: argparse.Namespace) -> int:
    from experiments.bench import benchmark_scene
    from vision.bench import bench_series, bench_vision

    renderer, robots, balls = benchmark_scene()
    frames = [renderer.render(robots, balls) for _ in range(8)]
    result = bench_vision(frames, renderer.calibration, None)
    cases = [_vision_case(w, h, 12) for w, h in VISION_SIZES_PX]
    cases += [_vision_case(780, 580, n) for n in VISION_ROBOTS if n != 12]
    series = bench_series(cases)
    if args.json:
        doc: dict[str, object] = {k: round(float(v), 2) for k, v in result.items()}
        doc["series"] = [{k: round(v, 2) if isinstance(v, float) else v for k, v in c.items()}
                         for c in series]
        print(json.dumps(doc))
        return 0
    print("vision pipeline, 12 robots + ball at 780 × 580, one core")
    print(f"  undistort points: {result['fps_points']:7.0f} frames/s")
    print(f"  undistort frame:  {result['fps_frame']:7.0f} frames/s")
    print(f"  cost / one cvtColor pass: {result['ratio_to_cvtcolor']:.1f}x")
    print("scaling (undistort points, one core; reference: one cvtColor of the same frames)")
    for c in series:
        print(f"  {c['label']:26s} {c['fps']:7.0f} frames/s   cvtColor {c['fps_cvtcolor']:7.0f}"
              f" /s   {c['ratio_to_cvtcolor']:5.1f}x")
    return 0



def _cmd_bench_firmware(args: argparse.Namespace) -> int:
    from experiments.cli.common import fail

    try:
        import unicorn  # noqa: F401
    except ImportError:
        return fail("bench firmware", "unicorn is not installed: pip install 'unicorn>=2.1'")
    from experiments.firmware_bench import bench_firmware
    from experiments.firmware_target import MISSING_TOOLCHAIN, ToolchainError, find_toolchain

    if find_toolchain() is None:
        return fail("bench firmware", MISSING_TOOLCHAIN)
    if not 1.0 <= args.seconds <= 600.0:
        return fail("bench firmware", f"--seconds: must be in [1, 600], got {args.seconds:g}")
    try:
        result = bench_firmware(seconds=args.seconds, seed=args.seed)
    except (ToolchainError, RuntimeError) as exc:
        return fail("bench firmware", exc)
    report = result.as_json()
    if args.json:
        print(json.dumps(report))
        return 0
    print(f"float32 rc_step on an emulated Cortex-M4, {result.steps_per_mode} steps per mode")
    for mode, cost in result.modes.items():
        print(f"  {mode:8s} instructions median {cost.instructions_median:6.0f} max "
              f"{cost.instructions_max:5d}   cycles (estimate) median {cost.cycles_median:6.0f}"
              f" max {cost.cycles_max:5d}   bit-identical to the host: {cost.bit_identical}")
    print(f"  text {result.text_bytes} B (librc.a), {result.elf_text_bytes} B (bench ELF); "
          f"state {result.state_bytes} B; stack {result.stack_bytes} B")
    print("host, µs per step: FirmwareController "
          + ", ".join(f"{k} {v:.2f}" for k, v in result.host_step_us.items())
          + "; bare cffi call " + ", ".join(f"{k} {v:.2f}" for k, v in result.host_call_us.items())
          + f"; rc_step_batch of 12, per robot {result.host_batch_us_per_robot:.3f}")
    print("reference: " + ", ".join(f"{k} {v}" for k, v in result.reference.items()))
    return 0


def _cmd_bench_net(args: argparse.Namespace) -> int:
    from experiments.net_bench import bench_net
    from experiments.vision_net_bench import bench_vision_serve

    report = bench_net().as_json()
    report["vision"] = bench_vision_serve(frames=120, robots=12, tracked=True, seed=0)
    if args.json:
        print(json.dumps(report))
        return 0
    sim = report["simulator"]
    print("sim serve on loopback, Division B 6 v 6")
    print(f"  detection packets (12 robots + ball): {sim['detection_packets_per_s']:9.0f} /s")
    print(f"  RobotControl datagrams (6 robots):    {sim['commands_per_s']:9.0f} /s "
          f"({sim['robot_commands_per_s']:.0f} robot commands /s)")
    print(f"  --max-speed: {sim['rtf_serve_max_speed']:.1f}x real time, with the referee "
          f"{sim['rtf_serve_max_speed_referee']:.1f}x; reference: the World alone "
          f"{sim['reference']['rtf_world_alone']:.1f}x")
    vis = report["vision"]
    print(f"vision serve, {vis['robots']} robots, tracked, lab camera 780 x 580, unicast")
    print(f"  t_sent - t_capture: median {vis['latency_median_ms']:.2f} ms, p99 "
          f"{vis['latency_p99_ms']:.2f} ms; beyond the pipeline's own time: median "
          f"{vis['beyond_pipeline_median_ms']:.3f} ms, p99 {vis['beyond_pipeline_p99_ms']:.3f} ms"
          f" (target <= 2 ms); reference: the pipeline alone {vis['pipeline_median_ms']:.2f} ms")
    return 0


def _cmd_bench_study(args: argparse.Namespace) -> int:
    from experiments.cli.common import fail
    from experiments.execution import BackendError, import_ray
    from experiments.study_bench import format_study_bench, measure_study

    if not 1 <= args.matches <= 100 or not 1.0 <= args.duration <= 3600.0:
        return fail("bench study", "--matches: 1-100 and --duration: 1-3600 s")
    try:
        import_ray()
        bench = measure_study(args.matches, args.duration)
    except BackendError as exc:
        return fail("bench study", exc)
    if args.json:
        print(json.dumps(bench.to_json()))
    else:
        print(format_study_bench(bench))
    return 0 if bench.identical else 1


def _cmd_bench_plot(args: argparse.Namespace) -> int:
    from experiments.cli.common import fail
    from experiments.outputs import OutputError, OutputSet
    from experiments.scaling_plot import BenchDocs, PlotInputError, load_doc, scaling_figure

    given = {"sim": (args.sim, "scaling"), "vision": (args.vision, "series"),
             "match": (args.match, "series"), "study": (args.study, "local_jobs1_s")}
    if all(path is None for path, _ in given.values()):
        return fail("bench plot", "give at least one of --sim, --vision, --match, --study")
    try:
        docs = BenchDocs(**{name: None if path is None else load_doc(path, key)
                            for name, (path, key) in given.items()})
    except PlotInputError as exc:
        return fail("bench plot", exc)
    outputs = OutputSet(inputs=tuple(p for p, _ in given.values() if p), force=args.force)
    try:
        tmp = outputs.file(args.out, "--out")
    except OutputError as exc:
        return fail("bench plot", exc)
    with outputs:
        scaling_figure(docs, tmp, machine=args.title or "")
    print(f"wrote {args.out}")
    return 0


def register(sub: argparse._SubParsersAction) -> argparse._SubParsersAction:
    """Add ``bench`` to the ``smallsize`` subcommands; returns its group (other modules
    add their targets to it)."""
    bench = sub.add_parser("bench", help="performance benchmarks")
    bench_sub = bench.add_subparsers(dest="bench_command", metavar="TARGET")
    control = bench_sub.add_parser("control", help="cost of one HeadingController.step per mode")
    control.add_argument("--json", action="store_true", help="print JSON")
    control.set_defaults(func=_cmd_bench_control)
    sim = bench_sub.add_parser("sim", help="simulator real-time factors")
    sim.add_argument("--json", action="store_true", help="print JSON")
    sim.add_argument("--controller", choices=("firmware", "python"), default=None,
                     help="the robots' controllers in the headline figures (default "
                          "firmware when its compiled controller loads, else python)")
    sim.set_defaults(func=_cmd_bench_sim)
    rend = bench_sub.add_parser("render", help="camera renderer frames per second")
    rend.add_argument("--json", action="store_true", help="print JSON")
    rend.set_defaults(func=_cmd_bench_render)
    vis = bench_sub.add_parser("vision", help="vision pipeline frames per second")
    vis.add_argument("--json", action="store_true", help="print JSON")
    vis.set_defaults(func=_cmd_bench_vision)
    fw = bench_sub.add_parser("firmware", help="the float32 C step on an emulated Cortex-M4 "
                              "and on the host (needs arm-none-eabi-gcc and unicorn)")
    fw.add_argument("--json", action="store_true", help="print JSON")
    fw.add_argument("--seconds", type=float, default=60.0,
                    help="simulated seconds of stimulus per mode (default 60)")
    fw.add_argument("--seed", type=int, default=1, help="stimulus seed (default 1)")
    fw.set_defaults(func=_cmd_bench_firmware)
    net = bench_sub.add_parser("net", help="what sim serve sustains on loopback: detection "
                               "packets/s, commands/s, real-time factor at --max-speed")
    net.add_argument("--json", action="store_true", help="print JSON")
    net.set_defaults(func=_cmd_bench_net)
    study = bench_sub.add_parser("study", help="the execution backends on this machine: a "
                                 "tournament on 1 and 2 processes and on Ray (2 CPUs), Ray's "
                                 "overhead per task (needs the cluster extra)")
    study.add_argument("--json", action="store_true", help="print JSON")
    study.add_argument("--matches", type=int, default=8, help="matches (default 8)")
    study.add_argument("--duration", type=float, default=60.0,
                       help="length of each match, s (default 60)")
    study.set_defaults(func=_cmd_bench_study)
    plot = bench_sub.add_parser("plot", help="the scaling figure of BENCHMARKS.md from the "
                                "benches' --json outputs (each panel beside its reference)")
    for flag, bench_name in (("--sim", "sim"), ("--vision", "vision"), ("--match", "match"),
                             ("--study", "study")):
        plot.add_argument(flag, metavar="FILE.json",
                          help=f"the output of smallsize bench {bench_name} --json")
    plot.add_argument("--out", required=True, metavar="OUT.png", help="the figure (PNG)")
    plot.add_argument("--title", help="a line above the panels (e.g. the machine)")
    add_force(plot)
    plot.set_defaults(func=_cmd_bench_plot)
    return bench_sub
