"""PPE source terms: the right-hand side S_i of  -(1/rho) lap(p)_i = S_i.

Standard, Eq. (4) (Koshizuka & Oka 1996):

    S_i = alpha (n*_i - n0) / (n0 dt^2)

with the relaxation alpha = numerics.relaxation (0.2 by default, as in the sample code
of Koshizuka's textbook, the paper's ref. (3)): the full correction (alpha = 1) every
step makes the pressure of a resting column oscillate and grow; alpha = 0.2 spreads
it over a few steps.

Mixed, Eq. (3) (the paper's for the rising bubble; beta = 0.6, gamma = 0.003), the
library's default since 2026-12-25 (Eq. (4) before). Eq. (4) restores a share of the
density error every step, so an error made in one step comes back as a velocity ~ share x
(n* - n0)/n0 x l0 / dt: particle pairs 0.5 l0 apart at the start were kicked apart at
~7 m/s (58 M g l0 of energy), and the largest particle pressure of a tank filled to
the lid sat 8.5% above rho g H (the mean over 2.5-5 s; std 3.7%). Eq. (3) corrects the
density mostly through its rate, which a resting start does not have: the same pairs
part gently, and the tank's largest pressure is 0.99 rho g H (std 2.1%) (BENCHMARKS.md,
"The library's default source"). Each scene
script still names its own (the dam break Eq. (4), as Koshizuka & Oka; the pipe the
divergence form below); the default is what a scene that names none gets.

Eq. (3):

    S_i = [(1-beta)(n^{k+1} - 2n^k + n^{k-1}) + (beta-gamma)(n* - n^k) + gamma(n* - n0)]
          / (n0 dt^2)

Eq. (3) holds the unknown n^{k+1}. We treat it implicitly, the way Eq. (4) itself is
derived: the pressure correction u' = -(dt/rho) grad p changes the number density by
n^{k+1} - n* = -n0 dt div(u') = n0 (dt^2/rho) lap p, so the first term splits into
(1-beta)(n* - 2n^k + n^{k-1}) plus (1-beta) times the left-hand side. Moving that to the
left gives

    -(2 - beta)/rho lap(p) = [(1-beta)(n* - 2n^k + n^{k-1}) + (beta-gamma)(n* - n^k)
                              + gamma(n* - n0)] / (n0 dt^2),

i.e. S_i is the bracket divided by (2 - beta). Setting n^{k+1} = n0 instead (the
target state) would make a resting compressed particle pull its neighbours in (its
net coefficient on n - n0 is gamma + beta - 1 < 0), an instability; the implicit
form keeps a weak restoring term gamma (n* - n0) and is stable (the recurrence's
roots for a resting particle are 0.997 and 0.287).

With steps of changing length (numerics.adaptive_courant) the first term is what it
stands for, (1-beta) dt^2 / dt_k times the change of the density's rate over the step,
(n^{k+1} - n^k)/dt_k - (n^k - n^{k-1})/dt_{k-1}: n^k - n^{k-1} is scaled by dt_k / dt_{k-1}
(exactly Eq. (3) at a fixed step). The n^k of the last two steps taken are kept by the
step's parity, so a step taken again (an adaptive step that broke the Courant limit)
reads the same n^{k-1}.

gamma is a share per step, so the rate at which it restores n0, gamma / ((2 - beta) dt),
grows as dt shrinks, and with it the velocity it leaves, ~ gamma (n* - n0)/n0 l0 / dt.
With numerics.mixed_relaxation_time = tau > 0, gamma = (2 - beta) dt / tau instead: the
density error decays over the time tau whatever the step. Why: in the coarse ellipsoidal
rise (l0 = 4e-4 m) the fixed gamma = 0.003 shed 20 gas particles at dt = 1e-4 s, 95 at
2e-5 s and 199 at 1e-5 s, where the bubble broke up; with gamma scaled to the same tau
(46.7 ms), the rise velocity stayed within 2% from dt = 1e-4 to 1e-5 s (BENCHMARKS.md).

With two fluids, the liquid rows at the gas read n* and n^k at re_interface_source
(3.1 l0) instead of re_number_density (``reading`` 1), and the gas rows read them with
the Wendland weight (``reading`` 2), each normalised to n0 on the lattice
(pressure/two_fluid.py says why). A row that changes reading between two steps has no
n^{k-1} of its reading, and takes n^{k-1} = n^k for that step, as on the first step.

n^k is the number density at the start of the step. Since r* = r^k + dt u* exactly,
each pair's r^k_ij is recovered from r*_ij as r*_ij - dt (u*_j - u*_i), so n^k comes
out of the same neighbour pass as n* at no extra loop.
"""

import taichi as ti

from ..runtime import REAL


class _Source:
    def begin_step(self, step: int, dt: float, dt_previous: float):
        """Before a step's assembly: the step's number and dt, and the last step's dt."""


@ti.data_oriented
class StandardSource(_Source):
    name = "standard"
    needs_start_density = False
    needs_divergence = False

    def __init__(self, particles, lattice, numerics, readings=False):
        self.n0 = lattice.n0
        self.relaxation = numerics.relaxation

    @ti.func
    def value(self, i, n_star, n_start, div_sum, dt, reading):
        return self.relaxation * (n_star - self.n0) / (self.n0 * dt * dt)


@ti.data_oriented
class MixedSource(_Source):
    name = "mixed"
    needs_start_density = True
    needs_divergence = False

    def __init__(self, particles, lattice, numerics, readings=False):
        self.n0 = lattice.n0
        self.beta, self.gamma = numerics.mixed_beta, numerics.mixed_gamma
        self.relaxation_time = numerics.mixed_relaxation_time   # 0: gamma per step
        # the start-of-step density n^k of the last two steps, by the step's parity (< 0
        # before the first), and the reading each was taken in (readings: some rows read n
        # otherwise, 0: the MPS weight at re_number_density, 1: at re_interface_source, 2:
        # the Wendland bell)
        self.start_density = ti.field(REAL, (2, particles.capacity))
        self.start_density.fill(-1.0)
        self.readings = readings
        if readings:
            self.start_reading = ti.field(ti.i8, (2, particles.capacity))
        self.slot = ti.field(ti.i32, ())        # this step's parity
        self.step_ratio = ti.field(REAL, ())    # dt_k / dt_{k-1}
        self.step_ratio[None] = 1.0
        self._clock = (0, 1.0)

    def begin_step(self, step: int, dt: float, dt_previous: float):
        clock = (step % 2, dt / dt_previous)
        if clock[0] != self._clock[0]:
            self.slot[None] = clock[0]
        if clock[1] != self._clock[1]:
            self.step_ratio[None] = clock[1]
        self._clock = clock

    @ti.func
    def value(self, i, n_star, n_start, div_sum, dt, reading):
        now = self.slot[None]
        n_prev = self.start_density[1 - now, i]
        if ti.static(self.readings):
            if self.start_reading[1 - now, i] != reading:
                n_prev = -1.0
            self.start_reading[now, i] = ti.cast(reading, ti.i8)
        if n_prev < 0.0:
            n_prev = n_start
        self.start_density[now, i] = n_start
        b, g, r = self.beta, self.gamma, self.step_ratio[None]
        if ti.static(self.relaxation_time > 0.0):
            g = (2.0 - b) * dt / self.relaxation_time
        # (1 - r)(n^k - n^{k-1}) is exactly 0 at a fixed step
        s = (
            (1.0 - b) * (n_star - 2.0 * n_start + n_prev + (1.0 - r) * (n_start - n_prev))
            + (b - g) * (n_star - n_start)
            + g * (n_star - self.n0)
        )
        return s / ((2.0 - b) * self.n0 * dt * dt)


@ti.data_oriented
class DivergenceSource(_Source):
    """Velocity divergence plus a weak density correction (Tanaka & Masunaga 2010):

        S_i = -div(u*)_i / dt + gamma_d (n*_i - n0) / (n0 dt^2),
        div(u)_i = d/n0 sum_j (u_j - u_i).r_ij w(r_ij) / r_ij^2   (re_gradient),

    gamma_d = numerics.divergence_gamma. For confined flows far from a free surface (a
    pipe): any term in (n* - n0)/dt^2 acts through a Poisson problem as long as the
    domain, so the few-1e-4 mean density shift of a sheared particle lattice becomes
    tens of kPa there; the divergence form does not see it."""

    name = "divergence"
    needs_start_density = False
    needs_divergence = True

    def __init__(self, particles, lattice, numerics, readings=False):
        self.n0 = lattice.n0
        self.gamma = numerics.divergence_gamma
        self.div_coefficient = particles.dim / lattice.n0_grad

    @ti.func
    def value(self, i, n_star, n_start, div_sum, dt, reading):
        div = self.div_coefficient * div_sum
        return -div / dt + self.gamma * (n_star - self.n0) / (self.n0 * dt * dt)


SOURCES = {c.name: c for c in (StandardSource, MixedSource, DivergenceSource)}
