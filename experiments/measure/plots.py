"""Figures of a measurement: the heading against time, the straight run (matplotlib, Agg)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from experiments.measure.measurement import Measurement
from experiments.measure.straight import StraightRun
from experiments.measure.track import PoseTrack


def plot_heading(track: PoseTrack, m: Measurement, path: Path,
                 targets_rad: Sequence[float] | None = None) -> None:
    """Heading against time (relative to still segment 0, or to the initial heading of a
    straight run), still segments shaded, targets dashed."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if m.segments:
        ref, label = m.segments[0].pose.theta_rad, "heading from still segment 0, deg"
    elif m.straight is not None:
        ref, label = m.straight.initial_heading_rad, "heading from the initial heading, deg"
    else:
        ref, label = float(track.theta_rad[0]), "heading from the first frame, deg"
    fig, ax = plt.subplots(figsize=(8.0, 4.2))
    ax.plot(track.t_s, np.degrees(track.theta_rad - ref), lw=1.0, color="tab:blue",
            label="vision")
    for s in m.segments:
        ax.axvspan(s.start_s, s.end_s, color="tab:green", alpha=0.15, lw=0)
        ax.annotate(f"{math.degrees(s.heading_rad):.2f}°", (0.5 * (s.start_s + s.end_s),
                    math.degrees(s.heading_rad)), textcoords="offset points", xytext=(0, 6),
                    ha="center", fontsize=8)
    if m.turns is not None and targets_rad:
        base = 0.0
        for k, target in enumerate(targets_rad):
            level = target if m.turns.relative_to == "first" else base + target
            base = level
            ax.axhline(math.degrees(level), color="0.5", ls="--", lw=0.7,
                       label="targets" if k == 0 else None)
    ax.margins(y=0.1)
    ax.set_xlabel("time, s")
    ax.set_ylabel(label)
    ax.set_title("Heading (still segments shaded)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_straight(track: PoseTrack, run: StraightRun, path: Path) -> None:
    """Like the paper's Fig. 4: the trajectory with its best-fit line, the lateral
    deviation and the heading error against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a0, a1, a2) = plt.subplots(3, 1, figsize=(8.0, 8.0))
    a0.plot(track.x_m, track.y_m, lw=1.0, color="tab:blue", label="track")
    ux, uy = math.cos(run.line_direction_rad), math.sin(run.line_direction_rad)
    half = 0.55 * run.length_m
    a0.plot([run.line_x_m - half * ux, run.line_x_m + half * ux],
            [run.line_y_m - half * uy, run.line_y_m + half * uy], "k--", lw=0.8,
            label="best-fit line")
    a0.set_aspect("equal", adjustable="datalim")
    a0.set_xlabel("x, m")
    a0.set_ylabel("y, m")
    a0.legend(fontsize=8)
    a0.set_title("Straight run")
    a1.plot(track.t_s, 1000.0 * run.lateral_m, color="tab:blue", lw=1.0,
            label="from best-fit line")
    a1.plot(track.t_s, 1000.0 * run.start_lateral_m, color="tab:orange", lw=0.8,
            label="from start line")
    a1.set_ylabel("lateral deviation, mm")
    a1.legend(fontsize=8)
    a2.plot(track.t_s, np.degrees(run.heading_error_rad), color="tab:red", lw=1.0)
    a2.set_ylabel("heading error, deg")
    a2.set_xlabel("time, s")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
