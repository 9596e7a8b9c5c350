"""Surface tension, the paper's F_sigma in Eq. (1), imposed as the Laplace pressure jump
p_gas - p_liquid = sigma kappa across the interface, in the liquid's pressure solve:
the jump condition of the ghost-fluid method (Kang, Fedkiw & Liu 2000, J. Sci. Comput.
15:315), in the paper's two-solve frame (pressure/two_fluid.py).

A liquid particle i sees each gas particle j at p_j - J_i, J_i = sigma kappa~_i: in its
PPE row (the gas columns move to the right-hand side at that value) and in its pressure
gradient. A resting bubble is then at rest when the gas sits J above the liquid, which
is what the liquid's solve produces. The force is not a body force on u*: a continuum
surface force (sigma kappa G_i[colour] on u*, balanced-force, with the same kernel as
the pressure gradient) left a liquid particle that had strayed into the gas with the
gas's pressure, and so with the whole unbalanced sigma kappa G_i[c], which pulled it
deeper: in liquids thinner than nu = 5e-5 m^2/s such particles grew into jets that broke
a resting bubble within 0.01-0.02 s, even with the exact curvature. With the jump, a
stray particle feels no pull, and with the exact curvature a resting bubble in the
paper's thin liquid (nu = 5.75e-6) stays at rest (BENCHMARKS.md).

kappa comes from a smoothed colour (c = 1 on the gas, 0 on the liquid), in passes of
the explicit kernel at the step's start positions (re = re_laplacian):

1. Colour smoothed COLOUR_SMOOTHING times, c~_i = (c_i + sum_j c_j w) / (1 + sum_j w)
   over the fluid neighbours.
2. Normal n_i = g_i / |g_i|, g_i the MPS gradient of c~, where |g_i| l0 > 0.02: a band
   about the interface, n pointing from liquid to gas.
3. Curvature kappa_i = -(d - 1) sum_j (n_j - n_i).r_ij w / r^2 / sum_j (1 - (e_ij.n_i)^2) w
   over the band neighbours: normalised by the tangential moment of the neighbours
   present, it is 1/R on a circle (2/R on a sphere). Where that moment is below
   TANGENTIAL_SHARE_MIN of the neighbours' sum w (they lie along n_i: no tangential
   extent to measure a curvature over), kappa_i is undefined and i takes no part in the
   smoothing, which gives it its band neighbours' mean. Why: in a coarse 2D rise (R = 6
   l0, a column 63 l0 wide) a line of gas particles formed on the bubble's axis, 0.6 l0
   apart; one of them had a share of 2e-7 and kappa = 9.5e8 1/m (1/R = 293), the
   smoothing spread it to the liquid above as a jump of 4.6e5 Pa, and the next step
   threw the liquid out at 483 m/s (the next four on the axis: 0.006-0.041, kappa up to
   387/R). The bound, a tenth of isotropic neighbours' 0.5 (2D), sits below what
   resolved interfaces have: the coarse 57:1 rise (1000 steps) least 0.199, Hysing's
   case 1 at R = 10 l0 (600 steps) 0.259, the outer fringe of the merging bubbles'
   band ~0.098 (BENCHMARKS.md).
4. kappa~: the |g| w - weighted mean of kappa over the band, ``curvature_smoothing``
   times (a numerics setting).

The lattice's staircase is the curvature's noise: on a lattice circle of R = 15 l0 the
jump the liquid band sees, over sigma / R, is 0.88 +- 0.24 unsmoothed, 0.995 +- 0.014
(0.965-1.021) with 8 passes, 1.002 +- 0.003 with 16. 8 is the default: 16 also smooths
away the restoring force of shorter interface waves, and a rising bubble in the paper's
thin liquid broke at t = 0.081 s with 16, at 0.145 s with 8, after a 0.16-0.18 m/s
plateau (BENCHMARKS.md, "rising bubbles"); the resting bubble there stays at rest with
both.
Built only when the scene has two fluids and one of them has sigma > 0.
"""

import taichi as ti

from ..operators import weight
from ..particles import Kind
from ..runtime import REAL

NORMAL_THRESHOLD = 0.02    # |grad c~| l0 below which a particle has no normal
TANGENTIAL_SHARE_MIN = 0.05  # sum (1 - (e.n)^2) w / sum w below which kappa_i is undefined
COLOUR_SMOOTHING = 2       # Shepard passes over the colour


@ti.data_oriented
class SurfaceTension:
    name = "surface_tension"

    def __init__(self, particles, neighbors, lattice, fluids, coupling, curvature_smoothing):
        self.p, self.nb, self.lat, self.coupling = particles, neighbors, lattice, coupling
        self.gas, self.liquid = coupling.gas, coupling.liquid
        self.sigma = fluids[self.liquid].surface_tension or fluids[self.gas].surface_tension
        self.re = lattice.re_lap
        self.coefficient = particles.dim / lattice.n0_lap
        cap, dim = particles.capacity, particles.dim
        self.gradient_norm = ti.field(REAL, cap)     # |g_i|, 0 off the band
        self.normal = ti.Vector.field(dim, REAL, cap)
        self.curvature = ti.field(REAL, cap)         # before smoothing
        self.smoothing_weight = ti.field(REAL, cap)  # |g_i| where kappa_i is defined, else 0
        # Each smoothing pass reads the last pass's field: chains through two fields.
        colour = [None] + [ti.field(REAL, cap) for _ in range(min(COLOUR_SMOOTHING, 2))]
        colour_chain = [colour[0]] + [colour[1 + k % 2] for k in range(COLOUR_SMOOTHING)]
        kappa = [self.curvature] + [ti.field(REAL, cap) for _ in range(2)]
        kappa_chain = [kappa[0]] + [kappa[1 + k % 2] for k in range(curvature_smoothing)]
        self.smooth_colour, self.smoothed_curvature = colour_chain[-1], kappa_chain[-1]
        self.passes = (
            *[self._colour_pass(a, b) for a, b in zip(colour_chain[:-1], colour_chain[1:], strict=True)],
            self._normal_pass, self._curvature_pass,
            *[self._smoothing_pass(a, b) for a, b in zip(kappa_chain[:-1], kappa_chain[1:], strict=True)],
            self._jump_pass)
        coupling.enable_jump()

    @staticmethod
    def wanted(scene) -> bool:
        fluids = scene.fluids
        return len(fluids) == 2 and any(f.surface_tension > 0.0 for f in fluids)

    @ti.func
    def _colour(self, j):
        return ti.cast(self.coupling.is_gas(j), REAL)   # a lone gas particle acts as liquid

    # -- pass 1: smoothed colour -------------------------------------------------------
    def _colour_pass(self, source, target):
        """A Shepard pass from ``source`` (None: the sharp colour) into ``target``."""
        sharp = source is None
        source = target if sharp else source

        @ti.func
        def value(j):
            v = 0.0
            if ti.static(sharp):
                v = self._colour(j)
            else:
                v = source[j]
            return v

        @ti.func
        def pair(i, j, rij, r, acc: ti.template()):
            if self.p.kind[j] == Kind.FLUID:
                w = weight(r, self.re)
                acc[0] += value(j) * w
                acc[1] += w

        @ti.func
        def run(i):
            if self.p.kind[i] == Kind.FLUID:
                acc = ti.Vector.zero(REAL, 2)
                self.nb.for_each(i, self.re, pair, acc)
                target[i] = (value(i) + acc[0]) / (1.0 + acc[1])

        return run

    # -- pass 2: normals ---------------------------------------------------------------
    @ti.func
    def _normal_pair(self, i, j, rij, r, acc: ti.template()):
        if self.p.kind[j] == Kind.FLUID:
            acc += (self.smooth_colour[j] - self.smooth_colour[i]) * weight(r, self.re) \
                / (r * r) * rij

    @ti.func
    def _normal_pass(self, i):
        g = ti.Vector.zero(REAL, self.p.dim)
        if self.p.kind[i] == Kind.FLUID:
            self.nb.for_each(i, self.re, self._normal_pair, g)
            g *= self.coefficient
        norm = g.norm()
        if norm * self.lat.spacing > NORMAL_THRESHOLD:
            self.normal[i] = g / norm
            self.gradient_norm[i] = norm
        else:
            self.normal[i] = ti.Vector.zero(REAL, self.p.dim)
            self.gradient_norm[i] = 0.0

    # -- pass 3: curvature -------------------------------------------------------------
    @ti.func
    def _curvature_pair(self, i, j, rij, r, acc: ti.template()):
        if self.gradient_norm[j] > 0.0:
            w = weight(r, self.re)
            e = rij / r
            acc[0] += (self.normal[j] - self.normal[i]).dot(rij) * w / (r * r)
            acc[1] += (1.0 - e.dot(self.normal[i]) ** 2) * w
            acc[2] += w

    @ti.func
    def _curvature_pass(self, i):
        kappa, smoothing_weight = 0.0, 0.0
        if self.gradient_norm[i] > 0.0:
            acc = ti.Vector.zero(REAL, 3)
            self.nb.for_each(i, self.re, self._curvature_pair, acc)
            if acc[1] > TANGENTIAL_SHARE_MIN * acc[2]:
                kappa = -(self.p.dim - 1) * acc[0] / acc[1]
                smoothing_weight = self.gradient_norm[i]
        self.curvature[i] = kappa
        self.smoothing_weight[i] = smoothing_weight

    # -- pass 4: smoothing over the band -------------------------------------------------
    def _smoothing_pass(self, source, target):
        @ti.func
        def pair(i, j, rij, r, acc: ti.template()):
            w = weight(r, self.re) * self.smoothing_weight[j]
            acc[0] += source[j] * w
            acc[1] += w

        @ti.func
        def run(i):
            kappa = 0.0
            if self.gradient_norm[i] > 0.0:
                own = self.smoothing_weight[i]    # i's own curvature, with weight |g_i|
                acc = ti.Vector([own * source[i], own])
                self.nb.for_each(i, self.re, pair, acc)
                if acc[1] > 0.0:
                    kappa = acc[0] / acc[1]
            target[i] = kappa

        return run

    # -- the jump ----------------------------------------------------------------------
    @ti.func
    def _jump_pass(self, i):
        jump = 0.0
        if not self.coupling.is_gas(i) and self.p.kind[i] == Kind.FLUID and self.gradient_norm[i] > 0.0:
            jump = self.sigma * self.smoothed_curvature[i]
        self.coupling.jump[i] = jump
