"""Cost against problem size (issue 5): ``taichi-mps study scaling``.

The dam break of ``taichi-mps bench`` at several resolutions (bench.measure: 20 warm-up
steps, then timed steps from rest): wall milliseconds per step and PPE iterations per
step against the particle count, with the power-law exponents fitted by least squares
in log-log. Writes ``scaling.csv``, ``scaling.md`` and ``scaling.png`` to ``out``.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

DEFAULT_RESOLUTIONS = (8, 12, 17, 25, 36, 52, 75)   # column widths: ~0.5k to ~15k particles


def fit_power_law(x, y) -> tuple[float, float]:
    """(exponent b, prefactor a) of y = a x^b, least squares on log y against log x."""
    b, log_a = np.polyfit(np.log(np.asarray(x, float)), np.log(np.asarray(y, float)), 1)
    return float(b), float(np.exp(log_a))


def run_scaling(resolutions=DEFAULT_RESOLUTIONS, steps: int = 150, out="docs", command: str = "") -> dict:
    from .bench import measure
    from .study import _machine

    if len(resolutions) < 2:
        raise ValueError(f"resolutions needs at least 2 values, got {list(resolutions)}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    rows = []
    for n in resolutions:
        r = measure(n, steps)
        rows.append({"resolution": n, "particles": r["particles"], "fluid": r["fluid"],
                     "ms_per_step": 1e3 / r["steps_per_s"], "ppe_iterations": r["ppe_iterations"],
                     "ppe_share": r["stages"].get("ppe.cg", 0.0)})
        print(f"  a/l0 = {n}: {r['particles']} particles, {rows[-1]['ms_per_step']:.2f} ms/step, "
              f"{r['ppe_iterations']:.1f} PPE it/step", flush=True)
    n = [r["particles"] for r in rows]
    fits = {"ms_per_step": fit_power_law(n, [r["ms_per_step"] for r in rows]),
            "ppe_iterations": fit_power_law(n, [r["ppe_iterations"] for r in rows])}
    # Small sizes are dominated by the ~1 ms of kernel launches a step (BENCHMARKS.md): the
    # largest four sizes give the exponent the work itself grows with.
    large = rows[-4:]
    large_fit = fit_power_law([r["particles"] for r in large], [r["ms_per_step"] for r in large])
    with open(out / "scaling.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    lines = ["# Cost against problem size (dam break)", "",
             f"Command: `{command or 'taichi-mps study scaling'}` ({started}, {_machine()}); "
             f"{steps} timed steps after 20 warm-up steps from rest, PPE Jacobi-CG at 1e-4, dt "
             "from Courant 0.2 at the Ritter speed (so it shrinks with l0).", "",
             "| a/l0 | particles | fluid | ms/step | PPE it/step | CG share of the step |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['resolution']} | {r['particles']} | {r['fluid']} | {r['ms_per_step']:.2f} | "
              f"{r['ppe_iterations']:.1f} | {100 * r['ppe_share']:.0f}% |" for r in rows]
    lines += ["", f"Fitted: ms/step ~ N^{fits['ms_per_step'][0]:.2f}, PPE it/step ~ "
              f"N^{fits['ppe_iterations'][0]:.2f} (N = particles, {n[0]}-{n[-1]}); over the "
              f"largest four sizes ({large[0]['particles']}-{n[-1]}) ms/step ~ N^{large_fit[0]:.2f}."]
    (out / "scaling.md").write_text("\n".join(lines) + "\n")
    _plot(out / "scaling.png", n, rows, fits)
    print("\n".join(lines[4:]))
    return {"rows": rows, "fits": fits, "large_fit": large_fit}


def _plot(path, n, rows, fits) -> None:
    from .validation import _plt

    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
    nn = np.geomspace(min(n), max(n), 50)
    for a, key, label in ((ax[0], "ms_per_step", "wall ms per step"),
                          (ax[1], "ppe_iterations", "PPE iterations per step")):
        b, c = fits[key]
        a.plot(n, [r[key] for r in rows], "o")
        a.plot(nn, c * nn**b, "k--", lw=1, label=f"fit ~ N^{b:.2f}")
        a.set(xscale="log", yscale="log", xlabel="particles", ylabel=label)
        a.legend()
    fig.suptitle("Dam break: cost against particle count (2-core CPU)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
