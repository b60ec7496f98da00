"""Experiments, benchmarks and the ``smallsize`` command line: wires the other packages."""

__version__ = "0.1.0"
