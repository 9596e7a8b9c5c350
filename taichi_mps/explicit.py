"""Stage (a) of the paper's algorithm: explicit terms and prediction, Eq. (1)-(2).

    u*_i = u_i + dt * sum(active effects' accelerations)      (1)
    r*_i = r_i + dt * u*_i                                    (2)

One kernel: the effects' preparatory passes (``effect.passes``: per-particle fields a
later pass reads from the neighbours, e.g. ghost velocities or interface normals), a
parallel loop that evaluates the active effects (compiled in with ``ti.static``, so
absent effects cost nothing) and a light loop that moves the particles and keeps a copy
of the last good state for failure reports.
"""

import taichi as ti

from .particles import Kind
from .runtime import REAL, serial_light_loops


@ti.data_oriented
class ExplicitStage:
    def __init__(self, particles, neighbors, effects):
        self.p, self.nb, self.effects = particles, neighbors, list(effects)
        # effects with an acceleration; the others (surface tension) only run passes
        self.forces = [e for e in self.effects if hasattr(e, "acceleration")]
        self.passes = max([len(getattr(e, "passes", ())) for e in self.effects], default=0)
        cap, dim = particles.capacity, particles.dim
        self.velocity_star = ti.Vector.field(dim, REAL, cap)
        self.backup_position = ti.Vector.field(dim, REAL, cap)
        self.backup_velocity = ti.Vector.field(dim, REAL, cap)
        self.backup_pressure = ti.field(REAL, cap)
        self.name = "explicit(" + "+".join(e.name for e in self.effects) + ")"

    @ti.kernel
    def run(self, dt: REAL):
        p = self.p
        for k in ti.static(range(self.passes)):
            for i in range(p.count[None]):
                for e in ti.static([e for e in self.effects if len(getattr(e, "passes", ())) > k]):
                    e.passes[k](i)
        if ti.static(len(self.forces) > 0):
            for i in range(p.count[None]):
                if p.kind[i] == Kind.FLUID:
                    a = ti.Vector.zero(REAL, p.dim)
                    for e in ti.static(self.forces):
                        a += e.acceleration(i)
                    self.velocity_star[i] = p.velocity[i] + dt * a
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(p.count[None]):
            self.backup_position[i] = p.position[i]
            self.backup_velocity[i] = p.velocity[i]
            self.backup_pressure[i] = p.pressure[i]
            # An inlet/outlet image (MIRROR) moves with its particle's velocity, so the
            # PPE sees the pair at the spacing the lattice continues (inflow_outflow.py).
            if p.kind[i] == Kind.FLUID or p.kind[i] == Kind.MIRROR:
                if ti.static(len(self.forces) > 0):
                    if p.kind[i] == Kind.FLUID:
                        p.velocity[i] = self.velocity_star[i]
                p.position[i] += dt * p.velocity[i]
                self.nb.track_displacement(i)

    @ti.kernel
    def restore(self):
        """Back to the state this step started from (an adaptive step taken again)."""
        for i in range(self.p.count[None]):
            self.p.position[i] = self.backup_position[i]
            self.p.velocity[i] = self.backup_velocity[i]
            self.p.pressure[i] = self.backup_pressure[i]

    def last_good_state(self) -> dict:
        n = self.p.count[None]
        return {
            "position": self.backup_position.to_numpy()[:n],
            "velocity": self.backup_velocity.to_numpy()[:n],
            "pressure": self.backup_pressure.to_numpy()[:n],
            "kind": self.p.kind.to_numpy()[:n],
            "fluid": self.p.fluid.to_numpy()[:n],
        }
