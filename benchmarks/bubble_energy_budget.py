"""Where a rising bubble's buoyancy power goes, stage by stage of the paper's step.

Runs scenes/bubble_rise.py and, every ``--sample-steps`` steps, reads the fluid's
kinetic energy KE = sum m |u|^2 / 2 before and after each stage of the step; a stage's
power is its change of KE over dt. Gravity's part of the explicit stage is sum m g . u
(u: the mean of before and after), so the rest of it is the viscous term's power (the
surface tension is a jump in the PPE, so its power is part of the pressure correction's,
with the projection's own loss). The collisions and the shifting are the rest of the
step. The stages' powers swing from step to step; the slopes of KE and of the potential
energy over the window do not.

Beside the viscous term's power stands the dissipation of the liquid's velocity field
itself, 2 mu sum e:e V, and the part of it within 3 l0 of the gas
(validation_bubbles.liquid_dissipation). In steady rise the buoyancy power is
(rho_l - rho_g) g A U, A the gas's area: at terminal velocity the sinks share it.

At the end: the liquid's KE near the bubble (within 2 a of its centre, a its
half-width), in its wake (below that, within a of its axis) and elsewhere, each beside
that of potential flow past the ellipse of the bubble's area and aspect ratio (lab
frame; its total is the added mass's rho_l pi a^2 U^2 / 2), and the dissipation of that
potential flow read at the same particles by the same fit.

    python benchmarks/bubble_energy_budget.py [--case ellipsoidal] [--spacing 4e-4]
        [--dt 1e-4] [--until 0.1] [--window 0.05] [--sample-steps 10] [--set KEY=VALUE]
"""

from __future__ import annotations

import argparse
import ast
import time

import numpy as np

from taichi_mps import correlations, runtime
from taichi_mps import validation_bubbles as vb
from taichi_mps.particles import Kind


def _energies(sim, gravity) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The fluid's KE and potential energy, its velocities and masses (memory order)."""
    s = sim.particles.to_numpy()
    fluid = s["kind"] == Kind.FLUID
    rho = np.array([f.density for f in sim.scene.fluids])
    mass = np.where(fluid, rho[s["fluid"]] * sim.spacing**sim.dim, 0.0)
    u = s["velocity"]
    return (0.5 * float((mass * (u * u).sum(axis=1)).sum()),
            -float((mass * (s["position"] @ gravity)).sum()), u, mass)


def run(case, spacing, dt, until, sample_steps, settings=None):
    _, sim = vb._simulation("bubble_rise.py", {"case": case, "spacing": spacing, "dt": dt,
                                               **(settings or {})})
    liquid, gas = sim.scene.fluids
    gravity = np.array(sim.scene.gravity, dtype=float)
    power: dict[str, float] = {}   # this step's, by stage; stages that change no KE left out
    sampling = False
    launch = sim._launch

    def measured_launch(name, fn, *args):
        if not sampling:
            return launch(name, fn, *args)
        ke0, _, u0, mass = _energies(sim, gravity)
        result = launch(name, fn, *args)
        ke1, _, u1, _ = _energies(sim, gravity)
        change = (ke1 - ke0) / dt
        if name == sim.explicit.name:
            power["gravity"] = float((mass * ((0.5 * (u0 + u1)) @ gravity)).sum())
            power["viscous"] = change - power["gravity"]
        elif change != 0.0 or name in power:
            power[name] = change
        return result

    sim._launch = measured_launch
    rows, t0 = [], time.time()
    for k in range(int(round(until / dt))):
        sampling = k % sample_steps == 0
        if sampling:
            s = sim.state()
            is_gas, main = vb.largest_piece(s, sim.spacing)
            area = vb.gas_volume(s, sim.spacing)
            rise = float(s["velocity"][np.flatnonzero(is_gas)[main], 1].mean())
            half_width = np.sqrt(area / (np.pi * vb.aspect_ratio(s, sim.spacing)))
            u_liquid = s["velocity"][(s["kind"] == Kind.FLUID) & (s["fluid"] == 0)]
            ke_before, potential_energy, _, _ = _energies(sim, gravity)
            field, near_gas = vb.liquid_dissipation(s, sim.spacing, liquid.dynamic_viscosity)
            rows.append({"t": sim.time, "U": rise, "KE": ke_before, "PE": potential_energy,
                         "KE liquid": 0.5 * liquid.density * sim.spacing**sim.dim
                         * float((u_liquid**2).sum()),
                         "KE potential": 0.5 * liquid.density * np.pi * half_width**2 * rise**2,
                         "buoyancy": (liquid.density - gas.density) * abs(gravity[1]) * area * rise,
                         "field": field, "field_near_gas": near_gas})
        sim.step()
        if sampling:
            rows[-1]["dKE/dt"] = (_energies(sim, gravity)[0] - ke_before) / dt
            rows[-1].update(power)
    return rows, list(power), time.time() - t0, sim


def kinetic_by_region(state: dict, spacing: float, rho_liquid: float) -> tuple[dict, dict]:
    """{region: (the liquid's KE, potential flow's)} near the bubble (within 2 a of its
    centre), in its wake (below that, within a of its axis) and elsewhere, potential flow
    past the ellipse of the bubble's area and E (lab frame); the state with the liquid
    moving in that potential flow (at rest inside the ellipse); the bubble's U, E, a."""
    is_gas, main = vb.largest_piece(state, spacing)
    gas = np.flatnonzero(is_gas)[main]
    centre = state["position"][gas].mean(axis=0)
    rise = float(state["velocity"][gas, 1].mean())
    aspect = vb.aspect_ratio(state, spacing)
    a = np.sqrt(vb.gas_volume(state, spacing) / (np.pi * aspect))
    liquid = (state["kind"] == Kind.FLUID) & (state["fluid"] == 0)
    x = state["position"][liquid] - centre
    potential = correlations.ellipse_potential_flow(x, a, aspect * a, rise) + [0.0, rise]
    outside = (x[:, 0] / a) ** 2 + (x[:, 1] / (aspect * a)) ** 2 > 1.0
    potential[~outside] = 0.0
    near = np.hypot(*x.T) < 2.0 * a
    wake = ~near & (x[:, 1] < 0.0) & (np.abs(x[:, 0]) < a)
    regions = {"near": near, "wake": wake, "elsewhere": ~near & ~wake}
    m = 0.5 * rho_liquid * spacing ** state["position"].shape[1]
    u = state["velocity"][liquid]
    kinetic = {name: (m * float((u[k] ** 2).sum()), m * float((potential[k] ** 2).sum()))
               for name, k in regions.items()}
    flow = state["velocity"].copy()
    flow[liquid] = potential
    return kinetic, {**state, "velocity": flow}, {"U": rise, "E": aspect, "a": a}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--case", default="ellipsoidal")
    p.add_argument("--spacing", type=float, default=4e-4)
    p.add_argument("--dt", type=float, default=1e-4)
    p.add_argument("--until", type=float, default=0.1)
    p.add_argument("--window", type=float, default=0.05, help="the last WINDOW s are averaged")
    p.add_argument("--sample-steps", type=int, default=10)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a scene parameter, e.g. depth=0.144 (a tank three times as deep)")
    a = p.parse_args(argv)
    settings = {k: ast.literal_eval(v) for k, v in (item.split("=", 1) for item in a.set)}
    runtime.init(arch="cpu")
    rows, names, wall, sim = run(a.case, a.spacing, a.dt, a.until, a.sample_steps, settings)
    cols = ["t", "U", "KE liquid", "KE potential", "buoyancy", "dKE/dt", *names, "field",
            "field_near_gas"]
    print(f"{a.case}, l0 = {a.spacing:g} m, dt = {a.dt:g} s, {len(sim.state()['kind'])} "
          f"particles, {wall:.0f} s; powers in W/m (2D: per unit depth)")
    print("  ".join(f"{c[:12]:>12s}" for c in cols))
    for r in rows[:: max(1, len(rows) // 20)]:
        print("  ".join(f"{r.get(c, np.nan):12.4g}" for c in cols))
    t = np.array([r["t"] for r in rows])
    last = t >= t[-1] - a.window
    mean = {c: float(np.mean([rows[i].get(c, np.nan) for i in np.flatnonzero(last)])) for c in cols}
    print(f"\nmean over t = {t[last][0]:.3f}-{t[-1]:.3f} s (U {mean['U']:.4g} m/s):")
    for c in cols[4:]:
        print(f"  {c:28s} {mean[c]:12.4g}   / buoyancy {mean[c] / mean['buoyancy']:8.3f}")
    slopes = {c: np.polyfit(t[last], [rows[i][c] for i in np.flatnonzero(last)], 1)[0]
              for c in ("KE", "PE")}
    for name, value in (("-dPE/dt (slope)", -slopes["PE"]), ("dKE/dt (slope)", slopes["KE"])):
        print(f"  {name:28s} {value:12.4g}   / buoyancy {value / mean['buoyancy']:8.3f}")
    print(f"  the viscous term's loss / the field's dissipation: {-mean['viscous'] / mean['field']:.3f}")
    ratio = [r["KE liquid"] / r["KE potential"] for r in rows if r["KE potential"] > 0]
    print(f"  the liquid's KE / potential flow's: {ratio[len(ratio) // 2]:.3f} at mid-run, "
          f"{np.mean(ratio[-max(1, len(ratio) // 10):]):.3f} over the last tenth")
    liquid = sim.scene.fluids[0]
    state = sim.state()
    kinetic, potential, shape = kinetic_by_region(state, sim.spacing, liquid.density)
    print(f"at t = {sim.time:.3f} s (U = {shape['U']:.4g} m/s, E = {shape['E']:.3f}, "
          f"a = {shape['a']:.4g} m), the liquid's KE [J/m] (potential flow's):")
    for name, (ke, ke_potential) in kinetic.items():
        print(f"  {name:10s} {ke:10.4g} ({ke_potential:10.4g})")
    field = vb.liquid_dissipation(state, sim.spacing, liquid.dynamic_viscosity)
    ideal = vb.liquid_dissipation(potential, sim.spacing, liquid.dynamic_viscosity)
    mu_u2 = liquid.dynamic_viscosity * shape["U"] ** 2
    print(f"  the field's dissipation {field[0]:.4g} W/m = {field[0] / mu_u2:.1f} mu U^2 "
          f"({field[1]:.4g} within 3 l0 of the gas); potential flow's at the same particles "
          f"{ideal[0]:.4g} ({ideal[1]:.4g}; next to the gas it is not potential flow's: the "
          "liquid inside the ellipse is at rest)")


if __name__ == "__main__":
    main()
