"""Accuracy against wall time, one knob at a time; same as ``taichi-mps study CASE``.

    python benchmarks/accuracy_vs_time.py hydrostatic|poiseuille|dam_break|laplace|scaling [--knobs ...]
"""

import sys

from taichi_mps.cli import main

if __name__ == "__main__":
    sys.exit(main(["study", *sys.argv[1:]]))
