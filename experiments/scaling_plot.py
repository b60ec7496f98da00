"""``smallsize bench plot``: the scaling figure of BENCHMARKS.md from the benches' JSON.

Four panels, each a series beside its same-run reference, so the figure compares across
machines:

* simulator real-time factor against robots per world (``bench sim --json``'s
  ``scaling``), with pymunk stepping the same bodies alone;
* vision frames/s against image size and against robots in view (``bench vision
  --json``'s ``series``), with one ``cvtColor`` pass of the same frames;
* match real-time factor for 6 v 6 and 11 v 11 (``bench match --json``'s ``series``),
  with the simulator alone on the same world;
* tournament wall time against workers (``bench study --json``), with the ideal
  ``T(1) / n``.

Every input is optional; a panel without its input says so. The figure is written
through :mod:`experiments.outputs` by the caller.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path


class PlotInputError(ValueError):
    """A bench JSON file that is missing, unreadable or not of the expected shape."""


@dataclass(frozen=True)
class BenchDocs:
    """The parsed ``--json`` documents of the benches (None where not given)."""

    sim: dict | None = None
    vision: dict | None = None
    match: dict | None = None
    study: dict | None = None


def load_doc(path: str | Path, key: str) -> dict:
    """The JSON document at ``path``, which must hold ``key`` (the series it is read for)."""
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PlotInputError(f"{path}: {exc}") from exc
    if not isinstance(doc, dict) or key not in doc:
        raise PlotInputError(f"{path}: not the JSON of the right bench (no {key!r})")
    return doc


def _no_data(ax, what: str) -> None:
    ax.text(0.5, 0.5, f"no {what} given", ha="center", va="center", transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def _sim_panel(ax, doc: dict | None) -> None:
    if doc is None:
        _no_data(ax, "bench sim --json")
        return
    pts = sorted(doc["scaling"], key=lambda p: p["robots"])
    robots = [p["robots"] for p in pts]
    ax.plot(robots, [p["rtf"] for p in pts], "o-", label="simulator (robots, sensors, "
            "controllers)")
    ax.plot(robots, [p["pymunk_alone_rtf"] for p in pts], "s--", label="pymunk alone, "
            "same bodies")
    ax.set_yscale("log")
    ax.set_xlabel("robots per world")
    ax.set_ylabel("× real time")
    ax.set_title("simulator")
    ax.legend(fontsize=7)


def _vision_panel(ax, doc: dict | None) -> None:
    if doc is None:
        _no_data(ax, "bench vision --json")
        return
    series = doc["series"]
    labels = [c["label"] for c in series]
    x = range(len(series))
    ax.bar([i - 0.2 for i in x], [c["fps"] for c in series], 0.4, label="pipeline")
    ax.bar([i + 0.2 for i in x], [c["fps_cvtcolor"] for c in series], 0.4,
           label="one cvtColor pass")
    ax.set_xticks(list(x))
    ax.set_xticklabels([lb.replace(", ", "\n") for lb in labels], fontsize=6)
    ax.set_yscale("log")
    ax.set_ylabel("frames / s (one core)")
    ax.set_title("vision")
    ax.legend(fontsize=7)


def _match_panel(ax, doc: dict | None) -> None:
    if doc is None:
        _no_data(ax, "bench match --json")
        return
    series = doc["series"]
    labels = [f"{p['robots_per_team']} v {p['robots_per_team']}" for p in series]
    x = range(len(series))
    ax.bar([i - 0.2 for i in x], [p["rtf_match_wall"] for p in series], 0.4,
           label="match (physics, controllers, AIs, referee)")
    ax.bar([i + 0.2 for i in x], [p["simulator_alone_rtf"] for p in series], 0.4,
           label="simulator alone, same world")
    ax.set_xticks(list(x))
    ax.set_xticklabels(labels)
    ax.set_ylabel("× real time")
    ax.set_title("match")
    ax.legend(fontsize=7)


def _study_panel(ax, doc: dict | None) -> None:
    if doc is None:
        _no_data(ax, "bench study --json")
        return
    t1 = doc["local_jobs1_s"]
    ax.plot([1, 2], [t1, doc["local_jobs2_s"]], "o-", label="local processes")
    ax.plot([2], [doc["ray_2cpu_s"]], "^", label="Ray, 2 CPUs")
    ax.plot([1, 2], [t1, t1 / 2.0], "k:", label="ideal T(1) / n")
    ax.set_xticks([1, 2])
    ax.set_xlabel("workers")
    ax.set_ylabel("wall time, s")
    ax.set_title(f"tournament, {doc['matches']} × {doc['duration_s']:g} s")
    ax.legend(fontsize=7)


def scaling_figure(docs: BenchDocs, out_png: str | Path, machine: str = "") -> None:
    """Draw the four panels into ``out_png`` (a path the caller has made safe to write)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5))
    _sim_panel(axes[0][0], docs.sim)
    _vision_panel(axes[0][1], docs.vision)
    _match_panel(axes[1][0], docs.match)
    _study_panel(axes[1][1], docs.study)
    if machine:
        fig.suptitle(machine, fontsize=9)
    fig.tight_layout()
    fig.savefig(str(out_png), dpi=110, format="png")
    plt.close(fig)
