"""Dam-break throughput at three resolutions; same as ``taichi-mps bench``."""

import sys

from taichi_mps.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
