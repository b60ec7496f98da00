"""``smallsize bench control|sim|render|vision`` (``bench match`` joins from :mod:`.match`)."""

from __future__ import annotations

import argparse
import json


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

    result = bench_sim()
    if args.json:
        print(json.dumps({"rtf_single": round(result.rtf_single, 2),
                          "rtf_12_robots": round(result.rtf_12_robots, 2)}))
        return 0
    print("Simulated seconds per wall second (median of 5 runs of 5 s)")
    print(f"  one robot, lab floor             {result.rtf_single:7.1f} x real time")
    print(f"  12 robots + ball, Division B     {result.rtf_12_robots:7.1f} x real time")
    return 0



def _cmd_bench_render(args: argparse.Namespace) -> int:
    from experiments.bench import bench_render

    fps = bench_render()
    if args.json:
        print(json.dumps({"fps_render": round(fps, 1)}))
    else:
        print(f"camera renderer, 12 robots + ball at 780 × 580: {fps:.0f} frames/s")
    return 0


def _cmd_bench_vision(args: argparse.Namespace) -> int:
    from experiments.bench import benchmark_scene
    from vision.bench import bench_vision

    renderer, robots, balls = benchmark_scene()
    frames = [renderer.render(robots, balls) for _ in range(8)]
    result = bench_vision(frames, renderer.calibration, None)
    if args.json:
        print(json.dumps({k: round(float(v), 2) for k, v in result.items()}))
        return 0
    print("vision pipeline, 12 robots + ball at 780 × 580, one core")
    print(f"  undistort points: {result['fps_points']:7.0f} frames/s")
    print(f"  undistort frame:  {result['fps_frame']:7.0f} frames/s")
    print(f"  cost / one cvtColor pass: {result['ratio_to_cvtcolor']:.1f}x")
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
    sim.set_defaults(func=_cmd_bench_sim)
    rend = bench_sub.add_parser("render", help="camera renderer frames per second")
    rend.add_argument("--json", action="store_true", help="print JSON")
    rend.set_defaults(func=_cmd_bench_render)
    vis = bench_sub.add_parser("vision", help="vision pipeline frames per second")
    vis.add_argument("--json", action="store_true", help="print JSON")
    vis.set_defaults(func=_cmd_bench_vision)
    return bench_sub
