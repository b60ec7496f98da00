"""The scripted scenes' names, descriptions and default lengths — without the simulator.

``smallsize --help`` and every command's argument parser list the scenes; this module
lets them do so without importing :mod:`experiments.scenes` (which imports the
simulator and numba). :mod:`experiments.scenes` pairs each entry with its builder and
refuses to import if the two disagree.
"""

from __future__ import annotations

SCENE_CATALOG: dict[str, tuple[str, float]] = {
    "demo": ("four robots moving and turning, a rolling ball", 4.0),
    "corners": ("nine robots at the corners, edges and centre, turning once", 4.0),
    "sixteen": ("all sixteen pattern IDs, each turning once", 4.0),
    "rotation": ("one robot turning 360° in place (Experiment 1)", 4.0),
    "straight": ("one robot driving forward at 0.05 m/s (Experiment 2)", 10.0),
    "empty": ("the empty lab floor", 1.0),
    "turns": ("blue 3 standing, then turning 90° four times (cumulative 90–360°), "
              "two distractors", 10.2),
    "drift": ("blue 0, encoder only, driving forward at 0.4 m/s (a short, fast "
              "Experiment 2)", 4.0),
}
"""Scene name → (one line for ``--help``, default length in s)."""
