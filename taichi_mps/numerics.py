"""Numerical settings of a simulation: one home, a default, a unit and a range each.

Effective radii are in units of the spacing l0. n0 and lambda are computed from the
ideal lattice of the scene's spacing (operators.lattice_*), never hard-coded.

re_gradient defaults to 3.1 l0, the Laplacian's radius, rather than Koshizuka's 2.1: with
2.1 a row-alternating (odd-even) particle mode, which the number density does not see
to first order, grows from the floor and the free surface of a resting column; the
wider, consistent stencil cuts the kinetic energy of that noise by 5-10x and the
hydrostatic pressure error from 3.8% to 1.1% at l0 = 0.01 m (BENCHMARKS.md).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass

from . import operators

SOURCE_TERMS = ("standard", "mixed", "divergence")
SOLVERS = ("cg", "jacobi", "direct")
GRADIENTS = ("min", "difference")
GAS_SOURCE_WEIGHTS = ("wendland", "mps")
# The shifting the two-fluid scenes and stress cases take (effects/shifting.py; why:
# scenes/bubble_rise.py, scenes/hysing_bubble.py).
TWO_FLUID_SHIFTING = {"shifting": 2.0, "shifting_pairing": 0.2}


@dataclass
class Numerics:
    """Tunable numerics. Change them with ``Simulation(scene, dt, **numerics)`` or
    ``--set name=value`` on the command line."""

    re_number_density: float = 2.1   # l0; number density, free surface, PPE source
    re_gradient: float = 3.1         # l0; pressure gradient, Eq. (6); see below
    re_laplacian: float = 3.1        # l0; viscosity and PPE Laplacian, Eq. (1)
    free_surface: bool | None = None  # detect a free surface (p = 0 where n* < beta n0);
    #                                  None: on, unless one fluid fills its tank to the lid
    #                                  (none can form; a low n there is a gap); False for a pipe
    surface_beta: float = 0.97       # free surface where n* < beta n0 ...
    surface_asymmetry: float = 0.0   # > 0: ... and, above the n* of a flat surface's first
    #                                  row, |sum w e_ij| >= this x its flat-surface value
    #                                  (0.5: the arrangement test, pressure/poisson.py)
    source_term: str = "mixed"       # "mixed" Eq. (3) | "standard" Eq. (4) | "divergence";
    #                                  why Eq. (3): pressure/source.py
    relaxation: float = 0.2          # Eq. (4) source scaled by it (Koshizuka's textbook code)
    compressibility: float = 0.45e-9 # 1/Pa, kappa: adds kappa p / dt^2 to the PPE (water)
    mixed_beta: float = 0.6          # Eq. (3) beta
    mixed_gamma: float = 0.003       # Eq. (3) gamma: the share of n* - n0 restored per step
    mixed_relaxation_time: float = 0.0  # s; > 0: Eq. (3)'s gamma = (2 - beta) dt / this, a
    #                                     rate in time instead of a share per step (source.py)
    divergence_gamma: float = 0.0    # density correction of the "divergence" source
    solver: str = "cg"               # "cg" (Jacobi-preconditioned CG) | "jacobi" | "direct"
    #                                  (scipy sparse LU each step: a slow reference)
    tolerance: float = 1e-4          # PPE relative residual ||b - Ax|| / ||b|| (see BENCHMARKS.md)
    max_iterations: int = 3000       # PPE iteration cap; reaching it unconverged stops the run
    jacobi_relaxation: float = 0.8   # weighted-Jacobi omega
    gradient: str = "min"            # "min": p_j - min(p) (Koshizuka); "difference": p_j - p_i
    gradient_correction: bool = False  # corrective matrix on Eq. (6)'s p_j - p_i part and
    #                                    the free surface half a spacing out; one fluid only
    #                                    (pressure/gradient.py, pressure/poisson.py)
    clip_negative_pressure: bool = True  # Koshizuka & Oka: p < 0 set to 0 after the solve
    collision_distance: float = 0.9  # l0; 0 switches the collision model off; why 0.9:
    #                                  effects/collision.py
    restitution: float = 0.2         # collision model's coefficient of restitution
    shifting: float = 0.0            # particle shifting coefficient A; 0 switches it off
    #                                  (effects/shifting.py; 2 is Skillen et al.'s value)
    shifting_pairing: float = 0.0    # R of Lind et al.'s anti-pairing factor in shifting
    #                                  (0: off; 0.2: theirs; on in the two-fluid scenes)
    courant_limit: float = 0.4       # the run stops when max|u| dt / l0 exceeds it
    adaptive_courant: float = 0.0    # > 0: each step's dt = min(the scene's dt, this x l0 /
    #                                  max|u| of the last step); 0: the scene's dt throughout
    viscous_limit: float = 0.2       # dt must satisfy dt <= viscous_limit l0^2 / nu_max
    neighbor_skin: float = 0.4       # l0; Verlet-list margin, rebuilt when a particle moves skin/2
    curvature_smoothing: int = 8     # passes over the interface curvature (surface_tension.py)
    re_interface_source: float = 3.1  # l0; two fluids: the radius of the n* and n^k in the
    #                                  PPE source of liquid rows with gas within re_laplacian
    #                                  (pressure/two_fluid.py); re_number_density: as elsewhere
    gas_source_weight: str = "wendland"  # two fluids: the weight the gas rows' PPE source
    #                                      reads n with, "wendland" (a bell) | "mps" (re/r - 1,
    #                                      as everywhere else); pressure/two_fluid.py says why

    RANGES = {
        "re_number_density": (1.5, 4.5),
        "re_gradient": (1.5, 4.5),
        "re_laplacian": (1.5, 4.5),
        "surface_beta": (0.5, 1.0),
        "surface_asymmetry": (0.0, 1.0),
        "relaxation": (0.01, 1.0),
        "compressibility": (0.0, 1e-3),
        "mixed_beta": (0.0, 1.0),
        "mixed_gamma": (0.0, 1.0),
        "mixed_relaxation_time": (0.0, 100.0),
        "divergence_gamma": (0.0, 1.0),
        "tolerance": (1e-14, 0.5),
        "max_iterations": (1, 10_000_000),
        "jacobi_relaxation": (0.05, 1.0),
        "collision_distance": (0.0, 0.95),
        "restitution": (0.0, 1.0),
        "shifting": (0.0, 10.0),
        "shifting_pairing": (0.0, 1.0),
        "courant_limit": (1e-3, 1.0),
        "adaptive_courant": (0.0, 1.0),
        "viscous_limit": (1e-3, 1.0),
        "neighbor_skin": (0.0, 2.0),
        "curvature_smoothing": (0, 64),
        "re_interface_source": (1.5, 4.5),
    }
    CHOICES = {"source_term": SOURCE_TERMS, "solver": SOLVERS, "gradient": GRADIENTS,
               "gas_source_weight": GAS_SOURCE_WEIGHTS}

    def check(self) -> Numerics:
        for name, (lo, hi) in self.RANGES.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Real) or not (lo <= v <= hi):
                raise ValueError(f"numerics {name} must be a number in [{lo}, {hi}], got {v!r}")
        for name in ("max_iterations", "curvature_smoothing"):
            v = getattr(self, name)
            if float(v) != int(v):
                raise ValueError(f"numerics {name} must be a whole number, got {v!r}")
            setattr(self, name, int(v))
        for name, allowed in self.CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"numerics {name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.adaptive_courant >= self.courant_limit:
            raise ValueError(f"numerics adaptive_courant must be below courant_limit = "
                             f"{self.courant_limit}, got {self.adaptive_courant!r}")
        for name in ("clip_negative_pressure", "free_surface", "gradient_correction"):
            v = getattr(self, name)
            if not (isinstance(v, bool) or (name == "free_surface" and v is None)):
                raise ValueError(f"numerics {name} must be True or False"
                                 + (" or None (automatic)" if name == "free_surface" else "")
                                 + f", got {v!r}")
        return self

    @classmethod
    def names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    def replace(self, **changes) -> Numerics:
        unknown = sorted(set(changes) - set(self.names()))
        if unknown:
            raise ValueError(f"unknown numerics setting(s) {unknown}; known: {self.names()}")
        return dataclasses.replace(self, **changes).check()

    @property
    def re_max(self) -> float:
        return max(self.re_number_density, self.re_gradient, self.re_laplacian)


@dataclass(frozen=True)
class LatticeConstants:
    """n0 and lambda of the ideal lattice, for each effective radius (in metres)."""

    spacing: float
    re_n: float
    re_grad: float
    re_lap: float
    n0: float          # number density (re_n)
    n0_flat: float     # n* of the first row of a flat free surface (re_n)
    asymmetry_flat: float  # its |sum_j w e_ij| (re_n, e_ij the unit vector to j)
    n0_grad: float     # at re_grad, the normaliser of Eq. (6)
    n0_lap: float      # at re_lap
    re_iface: float    # the interface rows' source radius (re_interface_source)
    n0_iface: float    # at re_iface
    n0_wendland: float  # the Wendland weight's lattice sum at re_n (the gas's source)
    lam: float         # lambda at re_lap [m^2]

    @classmethod
    def of(cls, dim: int, spacing: float, num: Numerics) -> LatticeConstants:
        return cls(
            spacing=spacing,
            re_n=num.re_number_density * spacing,
            re_grad=num.re_gradient * spacing,
            re_lap=num.re_laplacian * spacing,
            n0=operators.lattice_number_density(dim, num.re_number_density),
            n0_flat=operators.flat_surface_density(dim, num.re_number_density),
            asymmetry_flat=operators.flat_surface_asymmetry(dim, num.re_number_density),
            n0_grad=operators.lattice_number_density(dim, num.re_gradient),
            n0_lap=operators.lattice_number_density(dim, num.re_laplacian),
            re_iface=num.re_interface_source * spacing,
            n0_iface=operators.lattice_number_density(dim, num.re_interface_source),
            n0_wendland=operators.lattice_wendland_density(dim, num.re_number_density),
            lam=operators.lattice_lambda(dim, num.re_laplacian, spacing),
        )


def check_time_step(dt: float, spacing: float, max_viscosity: float, num: Numerics) -> None:
    if isinstance(dt, bool) or not (isinstance(dt, numbers.Real) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a finite number > 0 s, got {dt!r}")
    if max_viscosity > 0:
        limit = num.viscous_limit * spacing**2 / max_viscosity
        if dt > limit:
            raise ValueError(
                f"dt = {dt:g} s exceeds the viscous limit {num.viscous_limit} l0^2/nu = {limit:.3g} s"
                f" (l0 = {spacing:g} m, nu = {max_viscosity:g} m^2/s)"
            )
    tau = num.mixed_relaxation_time
    if num.source_term == "mixed" and tau > 0 and (2.0 - num.mixed_beta) * dt / tau > num.mixed_beta:
        raise ValueError(
            f"dt = {dt:g} s with mixed_relaxation_time = {tau:g} s gives Eq. (3) a gamma = "
            f"(2 - beta) dt / tau above beta = {num.mixed_beta}: mixed_relaxation_time must be "
            f"at least {(2.0 - num.mixed_beta) * dt / num.mixed_beta:.3g} s at this dt"
        )


def check_capillary_time_step(dt: float, spacing: float, fluids) -> None:
    """Brackbill et al.'s capillary limit dt < sqrt((rho_1 + rho_2) l0^3 / (4 pi sigma))."""
    sigma = max(f.surface_tension for f in fluids)
    limit = math.sqrt(sum(f.density for f in fluids) * spacing**3 / (4.0 * math.pi * sigma))
    if dt > limit:
        raise ValueError(
            f"dt = {dt:g} s exceeds the capillary limit sqrt((rho_l + rho_g) l0^3 / (4 pi sigma)) "
            f"= {limit:.3g} s (l0 = {spacing:g} m, sigma = {sigma:g} N/m)"
        )
