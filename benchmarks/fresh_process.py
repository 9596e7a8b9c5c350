"""Run a benchmark's measurement in a fresh Python process: each process gets its own
ti.init (arch, threads, compile settings) and its own kernel compilation. The child is
the same script called with ``--worker ...``; it prints its result as JSON on its last
line of stdout."""

from __future__ import annotations

import json
import subprocess
import sys


def run_worker(script: str, args: list[str], env: dict | None = None):
    """``python script --worker *args`` in a new process; its last stdout line, parsed."""
    out = subprocess.run([sys.executable, script, "--worker", *args], env=env,
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])
