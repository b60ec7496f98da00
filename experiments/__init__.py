"""The harness that wires the other packages, and the ``smallsize`` command line.

The only package that imports all the others (DESIGN.md §8): lab
experiments, calibrations and measurements on ``sim2d`` robots running
``robot_ctrl``; simulated matches (``match``, ``tournament``, ``formation``,
``placement``, statistics from the simulator's truth in ``match_stats``,
``replay`` logs and videos) in which the ``strategy`` team AI plays on
observations from simulator-backed world models (``worlds``: truth + noise +
latency, or rendered camera frames through ``vision``), configured with the
simulated robot's shape and clock; benchmarks (``bench``, ``match_bench``);
and ``cli/``, one argparse module per command group.
"""

__version__ = "0.1.0"
