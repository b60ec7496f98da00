"""PNG figures of `smallsize reproduce` (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from experiments.paper import TABLE1_TARGETS_DEG
from experiments.rotation import RotationTrial
from experiments.slip import SlipTrial
from experiments.straight import StraightTrial

_COLORS = {"encoder": "tab:red", "fusion": "tab:blue", "kalman": "tab:green",
           "fusion_cc": "tab:cyan", "kalman_cc": "tab:olive"}


def _modes(items: list) -> list[str]:
    """Modes in first-seen order."""
    return list(dict.fromkeys(items))


def table1_figure(doc: dict, path: Path) -> None:
    """Table 1 as bars: mean camera-measured error ± std per angle and mode, the paper's
    before/after as markers."""
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    by = {(r["target_deg"], r["mode"]): r for r in doc["rotation"]}
    modes = _modes([r["mode"] for r in doc["rotation"]])
    x = np.arange(len(TABLE1_TARGETS_DEG))
    width = 0.8 / len(modes)
    for k, mode in enumerate(modes):
        means = [by[(t, mode)]["mean_error_deg"] for t in TABLE1_TARGETS_DEG]
        stds = [by[(t, mode)]["std_error_deg"] for t in TABLE1_TARGETS_DEG]
        ax.bar(x + (k - (len(modes) - 1) / 2) * width, means, width, yerr=stds, capsize=2,
               label=mode, color=_COLORS.get(mode, "0.5"))
    ax.plot(x - 0.4 + width / 2, doc["paper"]["rotation_before_deg"], "kv",
            label="paper, before")
    ax.plot(x, doc["paper"]["rotation_after_deg"], "k^", label="paper, after")
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xticks(x, [f"{t}°" for t in TABLE1_TARGETS_DEG])
    ax.set_xlabel("commanded turn (counter-clockwise)")
    ax.set_ylabel("mean heading error, degrees")
    ax.set_title("Experiment 1 (Table 1): measured by the overhead camera")
    ax.legend(fontsize=8, ncols=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def straight_figure(trials: list[StraightTrial], path: Path) -> None:
    """Like the paper's Fig. 4: heading error and lateral displacement against time."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    for s in trials:
        t = np.array(s.t_s)
        color = _COLORS.get(s.mode, "0.5")
        a1.plot(t, s.vision_heading_deg, color=color, lw=0.8, label=s.mode)
        a2.plot(t, 100.0 * np.array(s.vision_lateral_m), color=color, lw=1.0, label=s.mode)
    a1.axhspan(-2.0, 2.0, color="0.9", label="paper: fused < 2°")
    a2.axhline(5.0, color="0.5", ls="--", lw=0.8, label="paper: fused < 5 cm")
    a1.set_ylabel("heading error, deg")
    a2.set_ylabel("lateral displacement, cm")
    a2.set_xlabel("time, s (forward 0.05 m/s)")
    a1.set_title("Experiment 2 (Fig. 4): straight run, measured by the camera")
    a1.legend(fontsize=8, ncols=4)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def slip_figure(trials: list[SlipTrial], path: Path) -> None:
    """Heading error after the dash-and-push event, each trial a dot, per mode."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    modes = _modes([t.mode for t in trials])
    for k, mode in enumerate(modes):
        errs = [t.heading_error_after_deg for t in trials if t.mode == mode]
        ax.scatter(np.full(len(errs), k) + np.linspace(-0.15, 0.15, max(1, len(errs))), errs,
                   color=_COLORS.get(mode, "0.5"), s=18)
        if errs:
            ax.hlines(np.mean(np.abs(errs)), k - 0.3, k + 0.3, color="k", lw=1.5)
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xticks(range(len(modes)), modes)
    ax.set_ylabel("heading error after the event, deg")
    ax.set_title("Experiment 3: slip (bar: mean |error|)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_figures(doc: dict, results: list, out_dir: Path) -> list[Path]:
    """All figures of a reproduce run; returns their paths."""
    paths = [out_dir / "table1.png", out_dir / "straight.png", out_dir / "slip.png"]
    table1_figure(doc, paths[0])
    straight_figure([r for r in results if isinstance(r, StraightTrial)], paths[1])
    slip_figure([r for r in results if isinstance(r, SlipTrial)], paths[2])
    assert all(isinstance(r, (RotationTrial, StraightTrial, SlipTrial)) for r in results)
    return paths
