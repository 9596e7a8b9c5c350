"""Two-fluid model for a large gas-liquid density ratio (the paper's Sec. 2.1 (b), 2.2).

Two pressure solves per step, gas first, then liquid, on the one assembled system
(pressure/poisson.py assembles every row once; :meth:`TwoFluidCoupling.select` picks the
unknowns of each solve):

1. **Gas solve.** Unknowns: the gas particles, with the gas's density and
   compressibility in their rows. For the gas the liquid acts like a wall, and a wall
   like a wall: both count in the number density, and neither's pressure enters the
   gas's Laplacian or pressure gradient (the paper's sums over N_xi, its own fluid).
2. **Liquid solve.** Unknowns: the liquid and the walls, plus one per piece of
   gas (a bubble), its pressure *level* L_k: the gas particles are Dirichlet columns of
   the liquid rows at p_gas-solve + L_k. L_k is fixed by the piece's volume: its row says
   that the pressure flux the liquid rows receive from the piece balances its compression
   (the sum of its gas rows' sources, scaled to the liquid's density). The rows are the
   symmetric counterpart of the coupling columns, so the augmented system stays
   symmetric positive definite and the same CG solves it (pressure/solvers.py).

Choices the paper leaves open, and what is done here (each measured on a 1.5 mm bubble,
l0 = 1e-4 m, rho 71.25 / 1.25, sigma = 0.01 N/m, dt = 1e-5 s; notes in BENCHMARKS.md):

- *Which fluid is the gas*: the lighter of the two fluids of the scene.
- *The gas's pressure level.* An enclosed bubble has no Dirichlet row in the gas solve,
  so the gas solve alone fixes its pressure only up to a constant. Taking the constant
  from the compressibility term with air's bulk modulus (1.4 x 101325 Pa) did not hold:
  the Laplace jump needs a compression of 5e-5, far below the number-density noise,
  and the pressure swung by 100 Pa. Hence the volume constraint above. Gas particles
  never take the free-surface condition (inside a bubble a low number density is a
  gap in the gas, not a surface; with it the level jumped by sigma/R every few steps).
- *How the liquid feels the gas.* The interface liquid particles are solved with the
  liquid; a liquid-gas pair enters the liquid's Laplacian and pressure gradient with the
  factor 2 rho_l / (rho_l + rho_g), the density-weighted pressure between the pair (Hu &
  Adams 2006), while the gas's sums leave the liquid out. (The paper's literal reading,
  liquid interface particles taking the gas's pressure as free-surface particles,
  left them constrained only by the weak gas solve: they were driven into the gas.)
  This is the "excess momentum on the gas" the paper's Sec. 2.2 removes: the gas never
  sees the liquid's pressure, the liquid sees the gas's. In the gradient the factor
  weighs the pressure difference p_j - p_i only, not the min form's repulsion p_i - p^_i
  (below), which acts on every neighbour alike (pressure/gradient.py): weighted by it,
  the gas side's repulsion was twice the liquid side's and pushed the first liquid row
  off the gas, a force neither solve sees.
- *Eq. (8)*: in the pressure gradient, w(r) = (1 - r/re)^m_i, m_i = min(n~_i / n_bar, 1),
  n~_i the number density of i over its own fluid and the walls, n_bar the value of n~
  for a particle in the first row of a flat interface on the initial lattice (computed,
  not chosen). The gradient is normalised by d / n0(m_i), n0(m) the lattice sum of
  (1 - r/re)^m, so it stays exact for a linear pressure field in the bulk. (As written,
  Eq. (8) gives w >= 1 - r/re for m < 1: a particle with many foreign neighbours spreads
  its weight over farther neighbours of its own fluid.)
- *The liquid as a wall for the gas*, in the gas's pressure gradient too: a liquid
  neighbour of a gas particle is a wall site that carries the gas particle's own
  pressure (zero normal gradient, the same condition as in the gas's PPE), and with
  Koshizuka's p_j - min p form (numerics.gradient = "min", for both fluids, the minimum
  over the neighbours each sum counts) it holds the gas off the liquid as a wall
  holds a fluid. With Eq. (6)'s p_j - p_i, or the min form without the wall sites, the
  gas at the interface disordered and a 3 mm buoyant bubble in the ellipsoidal case's
  thin liquid (l0 = 1e-4 m) broke at t = 0.012-0.021 s; with both it lasted to 0.041 s.
  The negative-pressure clip is off (solvers.py). A wall is the same wall site to a gas
  particle, so the walls and the liquid hold the gas alike. With the walls' own
  pressure, a wall below the gas's pressure was the min form's p^: the liquid's wall
  sites then pushed the gas into the wall harder than the wall pushed back. In the
  stress case bubble_near_wall (R = 15 l0, 2 l0 from the wall) a gas particle crept
  into the first wall row at 0.12-0.18 m/s, within 0.3 Pa of the wall rows round it,
  and past it at step 1459; with walls as wall sites it stays out over the 3000 steps
  (BENCHMARKS.md).
- *Walls in the PPE*: to the gas, zero normal gradient, as in its pressure gradient
  (the wall site above). A gas row leaves its wall columns out, as it leaves the liquid
  out. A wall row is a row of the liquid solve and leaves its gas columns out, which
  keeps the matrix symmetric. Until the eleventh session the walls within re_laplacian
  of gas were rows of the gas solve. Their rows held liquid columns too, so a wall across
  a liquid film from the gas came out at the liquid's pressure level, and the gas rows
  took it into their Laplacian. In the stress case bubble_near_wall (2 l0 of liquid
  between bubble and wall) that put the rim's gas 0.01-0.35 Pa below the bubble's
  (8.2-9.9 Pa), so the bubble pushed the rim out through the film. The first particle
  left at step 650; by step 3000 there were 5 pieces. Now the bubble stays one piece
  over the 3000 steps (BENCHMARKS.md).
- *Interface liquid particles* (gas within re_laplacian) are no free-surface particles:
  a low n* there is a gap in the gas, and p = 0 imposed there drew the liquid into the
  top of a rising bubble as a jet. Except where the side they lack neighbours on faces
  away from the gas: the top of a film over a bubble (pressure/poisson.py,
  ``_film_surface``).
- *The liquid's source at the gas*: a liquid row with gas within re_laplacian reads the
  n* and n^k of its PPE source at numerics.re_interface_source = 3.1 l0 (normalised by
  that lattice's n0), not at re_number_density = 2.1 l0; every other use of n (the free
  surface, Eq. (8)'s n~, the pieces) keeps 2.1 l0. Why: such a row counts the gas's
  particles too, and a lattice of gas sliding past it changes an n counted at 2.1 l0 by
  1.2-1.7% of n0 per spacing the bubble rises. The liquid's solve cannot remove that
  rate (the gas moves by its own solve), and Eq. (3)'s rate terms turn it into a
  pressure of order rate / dt, which rang the bubble's level at small steps. Counted at
  3.1 l0, over more rows of the gas, it changes less. (Leaving the gas out of the
  liquid's rate terms instead let the level ring more; reading the gas rows at 3.1 l0
  too, or every row, shed more gas or swelled the liquid; BENCHMARKS.md, "What grows
  at small steps".)
- *The gas's source*: a gas row reads the n* and n^k of its PPE source with Wendland's
  C2 bell, (1 - q)^4 (1 + 4q), q = r / re_n, normalised by its lattice sum
  (numerics.gas_source_weight; "mps" reads them with re/r - 1 as the liquid does). Why:
  re/r - 1 grows without bound as r falls, so a gas that disorders at a fixed volume
  reads a higher n, and a PPE that holds n at n0 lets the volume grow. In the stress
  case bubbles_merging the merged gas's Voronoi cells grew 2.5% while its n stayed
  within 0.1% of n0; over the same particles the bell read -2.35%, near the -2.41% a
  weight that followed the cells would (benchmarks/gas_arrangement.py). That holds for
  the gas's own arrangement, whose pairs the collisions keep beyond ~0.8 l0, not for
  any disorder: on a lattice jittered by 0.1 l0 at a fixed density (close pairs
  included) the bell reads +4.5%, re/r - 1 +3.5%. With the bell the three two-fluid
  stress cases keep their gas within 1.2% instead of 2.4-3.0%, and Hysing's case 1
  within 1.1% instead of 4.2% (BENCHMARKS.md, "The gas's source read with a bell").
  The liquid keeps re/r - 1: a bell as every row's source weight broke the resting column (the seventeenth
  session, with collisions at 0.5 l0), whose particles the singular weight's
  over-reading of close pairs keeps apart; the gas has no column to hold, and the
  collisions at 0.9 l0 keep its pairs apart.
- *Viscosity across the interface*: harmonic mean of the dynamic viscosities
  (effects/viscosity.py).
- *Surface tension* (effects/surface_tension.py): the Laplace jump sigma kappa, imposed
  where the liquid meets the gas: a liquid particle sees the gas's pressure less its
  sigma kappa_i, in its PPE row and its pressure gradient (:meth:`seen_pressure`).
- *Pieces*: the gas is labelled into pieces every step, before the gas solve
  (union-find, serial): gas particles within re_n of each other (the gas around a
  particle, as the lone test below counts it) are one piece. Each piece has its own
  level and its own gas solve: the gas solve's links between two pieces are cut, and in the
  pressure gradient a gas particle of another piece is a wall site to a gas particle,
  as the liquid between them is. Why: with the pieces as the blocks of the gas solve's
  matrix (rows within re_laplacian), a pocket of 4 gas particles 3.07 l0 from its bubble
  was tied to it by one link of w = 0.009 against its row's diagonal of 3.35: one piece,
  one level, but its own compression set its gas pressure (-173 Pa against -18 Pa in the
  bubble), and through the min-form p^ of the bubble's rim particle that pocket pushed
  the rim from 0.5 to 10.8 m/s in one step (the 1000:1 rise, BENCHMARKS.md). (Before
  that, with one level for all the gas, a pocket 3.1-6 l0 from its bubble broke the
  coarse ellipsoidal case as it pinched off, and two resting bubbles of R = 1.5 and
  0.75 mm (10 and 5 l0) blew up within 160 steps: the small one's pressure came from the
  gas's compression alone; with a level per piece both hold sigma/R,
  tests/test_surface_tension.py.) A liquid row couples to LEVEL_SLOTS = 4 pieces at most; a
  fifth is joined to the fourth. Joining two pieces is wrong in the same way (the
  joined piece's gas pressure is its own compression's, on the other's level), and
  with 2 slots it broke the coarse 57:1 rise (l0 = 4e-4 m, dt = 1e-4 s): at t = 0.1822
  s a single gas particle, its gas neighbours gone lone, was labelled with the bubble's
  piece 14 l0 from the bubble's centroid (the one rule that joins gas farther apart
  than re_n is this one), and it went from -110 Pa to 1867 Pa in one step (the fluid
  round it had been at 3-7 Pa the step before) and threw its neighbours to 2.47 m/s. With 4
  slots the same run (deterministic) goes its whole 0.2 s, and so do the shifted runs
  that had stopped at 0.1356 and 0.1013 s (BENCHMARKS.md).
- *Lone gas*: a gas particle with less gas within re_n than one neighbour at l0 gives
  (sum w < w(l0), at the last assembly: alone, or at the end of a one-particle chain),
  or in a cluster of fewer than 2^dim gas particles that are not lone by that sum (within
  re_n of each other; 2^dim is the fewest lattice sites the smallest bubble a scene
  builds, R = 1.5 l0, holds), is no bubble the resolution can carry. (While lone
  particles counted in the cluster, a particle whose gas neighbours were all lone stayed
  gas with no gas to solve with: no row in either solve, its pressure frozen at -22.7 Pa
  while the liquid closed on it; the paper-resolution ellipsoidal rise stopped on it at
  t = 0.14 s, BENCHMARKS.md.) Its gas row has little or no gas
  to hold its pressure against, the liquid being a wall to it: left alone it was a p = 0
  hole inside the liquid, which collapsed into it (a still tank: n = 2.2 n0,
  tests/test_two_phase.py), or its own compression set its pressure (the 81:1 rise
  stopped on a particle with one gas neighbour at 4820 Pa against -18 Pa round it, 36
  m/s; three gas particles in a still tank sat at 45 Pa in liquid at 2.2 Pa), or its
  level rang (a piece of two in the stress case bubble_near_wall: 17, -5, 32, -54, 115,
  -327, 589, -1449, 3125 Pa over 9 steps, the liquid thrown to 5.6 m/s). A real bubble
  that small (r ~ l0 / 2 = 0.125 mm in the ellipsoidal case's liquid) is carried by the
  liquid: its Stokes slip, 2/9 (rho_l - rho_g) g r^2 / mu_l, is 6 mm/s against the 0.17
  m/s of the rising bubble. So it *acts as liquid* in the coupling (``phase``): it is a
  liquid row of the liquid solve, with the liquid's density there and in its pressure
  gradient, its neighbours see it as liquid, and the surface tension's colour leaves it
  out. It keeps its fluid, mass and viscosity, and is gas again when gas comes within
  re_n (it rejoins a bubble it meets).
- *The start*: the particles start at rest at the pressure of a resting column
  (:func:`resting_pressure`), not at p = 0. The compressibility term acts on the change
  of pressure, so a gas that starts at 0 must first compress until it carries the column
  above it: under Hysing's 1.5 kPa column with air's modulus the whole liquid fell (the
  floor at 351 Pa against rho g H = 1911 Pa at t = 0.02 s) and bounced on the bubble
  (3278 Pa at t = 0.18 s; BENCHMARKS.md).
- *Limits*: at most MAX_PIECES levels (further pieces share the last one); a bubble
  reaching a free surface is not vented.
"""


import numpy as np
import taichi as ti

from ..operators import flat_surface_density, lattice_offsets
from ..particles import Kind
from ..runtime import REAL, serial_light_loops

AIR_BULK_MODULUS = 1.4 * 101325.0   # Pa: adiabatic bulk modulus of air at 1 atm

GAS_SOLVE, LIQUID_SOLVE = 0, 1
MAX_PIECES = 256  # pressure levels; further pieces share the last one
LEVEL_SLOTS = 4   # the pieces one liquid row can couple to (a further one joins the last)


def resting_pressure(position, kind, fluid, gas: int, densities, gravity,
                     spacing: float) -> np.ndarray:
    """The pressure of the scene at rest, from the weight of the fluid above each particle
    in its column (columns one spacing wide, across gravity): each particle adds rho l0
    |g|, gas under liquid counting as liquid (a bubble does not lighten the column below
    it: at rest the pressure under a bubble is the liquid's at that depth); a piece of
    gas (particles closer than 1.5 l0) takes that pressure at its centroid plus its own
    hydrostatic part; a wall particle, its nearest fluid particle's plus the liquid's
    hydrostatic step between them. The Laplace jump is left to the first solve (sigma / R
    over air's modulus is ~1e-3 of a bubble's volume). Dummies carry no pressure (0)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    g = np.asarray(gravity, float)
    pressure = np.zeros(len(position))
    fluid_index = np.flatnonzero(kind == Kind.FLUID)
    if not np.any(g) or len(fluid_index) == 0:
        return pressure
    rho_gas, rho_liquid = densities[gas], densities[1 - gas]
    weight = float(np.linalg.norm(g))
    down = g / weight
    height = -position @ down
    across = (position - np.outer(position @ down, down))[fluid_index]   # across gravity
    # columns: lattice offsets from the lowest coordinates (whole spacings on a lattice)
    _, column = np.unique(np.round((across - across.min(axis=0)) / spacing).astype(np.int64),
                          axis=0, return_inverse=True)
    column = column.ravel()
    # down each column from its top: the weight above, half of each particle's own
    order = np.lexsort((-height[fluid_index], column))
    starts = np.flatnonzero(np.r_[True, np.diff(column[order]) != 0])
    is_gas = fluid[fluid_index] == gas
    rho = np.zeros(len(position))            # the density each particle weighs with
    for lo, hi in zip(starts, np.r_[starts[1:], len(order)], strict=True):
        run = order[lo:hi]
        under_liquid = np.maximum.accumulate(~is_gas[run])   # liquid at or above
        rho_run = np.where(is_gas[run] & ~under_liquid, rho_gas, rho_liquid)
        rho[fluid_index[run]] = rho_run
        pressure[fluid_index[run]] = weight * spacing * (np.cumsum(rho_run) - 0.5 * rho_run)
    gas_index = fluid_index[is_gas]
    if len(gas_index):
        pairs = cKDTree(position[gas_index]).query_pairs(1.5 * spacing, output_type="ndarray")
        n = len(gas_index)
        graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        labels = connected_components(graph, directed=False)[1]
        for k in range(labels.max() + 1):
            members = gas_index[labels == k]
            centre = position[members].mean(axis=0)
            middle = members[np.argmin(np.linalg.norm(position[members] - centre, axis=1))]
            h_c = float(-centre @ down)
            level = pressure[middle] + rho[middle] * weight * (height[middle] - h_c)
            pressure[members] = level + rho_gas * weight * (h_c - height[members])
    is_wall = kind == Kind.WALL
    if np.any(is_wall):
        _, nearest = cKDTree(position[fluid_index]).query(position[is_wall])
        nearest = fluid_index[nearest]
        step = rho_liquid * weight * (height[nearest] - height[is_wall])
        pressure[is_wall] = np.maximum(pressure[nearest] + step, 0.0)
    return pressure


def gradient_normaliser_table(dim: int, re: float) -> list[tuple[float, int]]:
    """(1 - |o|/re, multiplicity) over the lattice offsets o within re, grouped by
    distance: n0(m) = sum multiplicity * base^m."""
    r = np.round(np.linalg.norm(lattice_offsets(dim, re), axis=1), 9)
    values, counts = np.unique(r, return_counts=True)
    return [(float(1.0 - v / re), int(c)) for v, c in zip(values, counts, strict=True)]


@ti.data_oriented
class TwoFluidCoupling:
    name = "two_fluid"

    def __init__(self, particles, neighbors, lattice, numerics, fluids):
        if len(fluids) != 2:
            raise ValueError(f"the two-fluid model needs exactly 2 fluids, got {len(fluids)}")
        self.p, self.nb = particles, neighbors
        gas = min(range(2), key=lambda k: fluids[k].density)
        self.gas, self.liquid = gas, 1 - gas
        self.gas_density = fluids[gas].density
        self.liquid_density = fluids[self.liquid].density
        modulus = fluids[gas].bulk_modulus or AIR_BULK_MODULUS
        self.gas_compressibility = 1.0 / modulus
        liquid_modulus = fluids[self.liquid].bulk_modulus
        self.liquid_compressibility = (1.0 / liquid_modulus if liquid_modulus
                                       else numerics.compressibility)
        dim = particles.dim
        self.n_bar = flat_surface_density(dim, numerics.re_number_density)
        self.lone_below = numerics.re_number_density - 1.0   # w(l0): one neighbour at l0
        self.fewest_gas = 2 ** dim   # a cluster of fewer gas particles acts as liquid
        self.normaliser = gradient_normaliser_table(dim, numerics.re_gradient)
        self.re_grad = lattice.re_grad
        self.re_lap = lattice.re_lap
        self.re_n = lattice.re_n
        cap = particles.capacity
        self.same_fluid_density = ti.field(REAL, cap)   # n~_i
        # lone gas particles (see "lone gas" in the docstring): the fluid each particle
        # acts as in the coupling, from the gas around it at the last assembly
        self.phase = ti.field(ti.i8, cap)
        self.phase.copy_from(particles.fluid)           # each its own, until the first look
        self.gas_around = ti.field(REAL, cap)           # sum w over gas particles, re_n
        self.gas_around.fill(1e300)                      # none is lone before a first look
        self.cluster_size = ti.field(ti.i32, cap)       # gas particles in i's cluster (roots)
        self.solve_of = ti.field(ti.i8, cap)            # GAS_SOLVE / LIQUID_SOLVE
        self.touches_gas = ti.field(ti.i8, cap)         # gas within re_laplacian
        self.candidate = ti.field(ti.i8, cap)           # an unknown of its solve
        # The gas's pressure levels, one per piece of gas (see "level" in the docstring)
        self.pass_now = ti.field(ti.i32, ())
        self.level_source = ti.field(REAL, cap)         # gas rows: liquid-scaled rhs
        self.boundary_w = ti.field(REAL, cap)           # gas rows: sum w to imposed columns
        # liquid rows: the (at most LEVEL_SLOTS) pieces of their gas columns and sum w to each
        self.row_piece = ti.Vector.field(LEVEL_SLOTS, ti.i32, cap)
        self.level_w = ti.Vector.field(LEVEL_SLOTS, REAL, cap)
        self.level_compress = ti.field(REAL, ())        # a gas row's compressibility term
        self.parent = ti.field(ti.i32, cap)             # union-find: gas clusters, then pieces
        self.piece = ti.field(ti.i32, cap)              # gas-solve rows: their piece
        self.pieces = ti.field(ti.i32, ())
        # per piece: its level row (sum of w p^ over the liquid rows' gas columns, the
        # diagonal) and the level unknowns' CG vectors (pressure/solvers.py)
        self.level_dirichlet, self.level_diag = ti.field(REAL, MAX_PIECES), ti.field(REAL, MAX_PIECES)
        self.level_x, self.level_r, self.level_z, self.level_d, self.level_q = (
            ti.field(REAL, MAX_PIECES) for _ in range(5))
        self.level_scale = self.liquid_density / self.gas_density
        self.has_jump = False   # surface tension: liquid i sees the gas at p - jump_i

    def enable_jump(self):
        """Called by effects.surface_tension, before any kernel is compiled."""
        self.has_jump = True
        self.jump = ti.field(REAL, self.p.capacity)

    # -- classification (called from the PPE assembly) ------------------------------
    @ti.func
    def update_phase(self):
        """The fluid each particle acts as in this step's coupling: its own, except lone
        gas, which acts as liquid (see the docstring): a gas particle with less gas within
        re_n at the last assembly than one neighbour at l0 gives, or in a cluster of fewer
        than 2^dim gas particles that are not lone by that sum (within re_n of each other:
        a particle whose gas neighbours are all lone would be gas with no gas to solve
        with)."""
        n = self.p.count[None]
        ti.loop_config(serialize=True)
        for i in range(n):
            self.parent[i] = i
            self.cluster_size[i] = 0
        ti.loop_config(serialize=True)
        for i in range(n):
            if self._gas_around_it(i):
                unused = 0
                self.nb.for_each(i, self.re_n, self._cluster, unused)
        ti.loop_config(serialize=True)
        for i in range(n):
            if self._gas_around_it(i):
                self.cluster_size[self._root(i)] += 1
        ti.loop_config(serialize=True)
        for i in range(n):
            phase = self.p.fluid[i]
            if self.is_gas_particle(i):
                if not self._gas_around_it(i) \
                        or self.cluster_size[self._root(i)] < self.fewest_gas:
                    phase = ti.cast(self.liquid, ti.i8)
            self.phase[i] = phase

    @ti.func
    def _gas_around_it(self, i):
        """i is gas with at least one neighbour at l0's worth of gas within re_n."""
        return self.is_gas_particle(i) and self.gas_around[i] >= self.lone_below

    @ti.func
    def _cluster(self, i, j, rij, r, unused: ti.template()):
        if self._gas_around_it(j):
            self._union(i, j)

    @ti.func
    def is_gas_particle(self, j):
        """j is a particle of the gas fluid, lone or not (what the gas_around sum counts)."""
        return self.p.kind[j] == Kind.FLUID and self.p.fluid[j] == self.gas

    @ti.func
    def is_foreign(self, i, j):
        """j is a fluid particle acting as the other fluid than fluid particle (or wall) i."""
        return self.p.kind[j] == Kind.FLUID and self.phase[j] != self.phase[i] \
            and self.p.kind[i] == Kind.FLUID

    @ti.func
    def is_gas(self, j):
        """j acts as gas in the coupling (a gas particle that is not lone)."""
        return self.p.kind[j] == Kind.FLUID and self.phase[j] == self.gas

    @ti.func
    def phase_density(self, i):
        """The density fluid particle i has in the pressure equations: its fluid's, the
        liquid's for a lone gas particle."""
        rho = self.p.density[i]
        if self.phase[i] != self.p.fluid[i]:
            rho = self.liquid_density
        return rho

    @ti.func
    def classify(self, i, same_density, touches_gas, gas_around):
        """Store n~_i and decide which solve particle i belongs to: the gas is solved with
        the gas's density and compressibility in its rows, the liquid and the walls with
        the liquid's. Returns (rho, kappa) of its row."""
        self.same_fluid_density[i] = same_density
        self.gas_around[i] = gas_around
        self.touches_gas[i] = ti.cast(touches_gas and self.p.kind[i] == Kind.FLUID, ti.i8)
        in_gas = self.is_gas(i)
        self.solve_of[i] = ti.cast(GAS_SOLVE if in_gas else LIQUID_SOLVE, ti.i8)
        rho, kappa = self.phase_density(i), self.liquid_compressibility
        if in_gas:
            rho, kappa = self.gas_density, self.gas_compressibility
        return rho, kappa

    @ti.func
    def remember(self, i, compress, rhs):
        """Keep a gas-solve row, scaled to the liquid's density (rho_l / rho_g), for the
        level row (see the docstring)."""
        if self.solve_of[i] == GAS_SOLVE:
            self.level_source[i] = self.level_scale * rhs
            self.level_compress[None] = self.level_scale * compress

    @ti.func
    def in_level(self, j):
        """j is an unknown of the gas solve: its pressure moves with the level."""
        return self.solve_of[j] == GAS_SOLVE and self.candidate[j] == 1

    @ti.func
    def start_row(self, i):
        if self.pass_now[None] == GAS_SOLVE:
            self.boundary_w[i] = 0.0
        else:
            self.level_w[i] = ti.Vector.zero(REAL, LEVEL_SLOTS)

    @ti.func
    def seen_pressure(self, i, j, pj):
        """The pressure of column j as row (or gradient of) liquid particle i sees it:
        a gas particle at p_j - sigma kappa_i, across the interface's jump."""
        v = pj
        if ti.static(self.has_jump):
            if self.is_foreign(i, j) and self.phase[i] == self.liquid:
                v = pj - self.jump[i]
        return v

    @ti.func
    def imposed_column(self, i, j, w, xj):
        """Solver bookkeeping for an imposed column j of row i (see solvers.prepare)."""
        if self.pass_now[None] == GAS_SOLVE:
            if not (self.solve_of[j] == LIQUID_SOLVE and self.candidate[j] == 1):
                self.boundary_w[i] += w   # a liquid unknown counts from its own row
        elif self.in_level(j):
            k = self.piece[j]
            slot = -1   # k's slot, or the first free one (find_pieces allows no more)
            for s in ti.static(range(LEVEL_SLOTS)):
                if slot < 0:
                    if self.level_w[i][s] == 0.0 or self.row_piece[i][s] == k:
                        slot = s
            self.row_piece[i][slot] = k
            self.level_w[i][slot] += w
            self.level_dirichlet[k] += w * xj

    @ti.func
    def level_rows(self, x: ti.template()):
        """Diagonal (level_diag) and right-hand side (level_r) of each piece's
        level unknown, from the sum of its gas rows of the liquid-scaled system."""
        for k in range(self.pieces[None]):
            self.level_diag[k] = 0.0
            self.level_r[k] = -self.level_dirichlet[k]
        for i in range(self.p.count[None]):
            if self.solve_of[i] == LIQUID_SOLVE and self.candidate[i] == 1:
                for slot in ti.static(range(LEVEL_SLOTS)):
                    if self.level_w[i][slot] > 0.0:
                        self.level_diag[self.row_piece[i][slot]] += self.level_w[i][slot]
            elif self.in_level(i):
                k = self.piece[i]
                edge = self.level_scale * self.boundary_w[i] + self.level_compress[None]
                self.level_diag[k] += edge
                self.level_r[k] += self.level_source[i] - edge * x[i]

    @ti.func
    def shift_level(self, x: ti.template()):
        for i in range(self.p.count[None]):
            if self.in_level(i):
                x[i] += self.level_x[self.piece[i]]

    @ti.func
    def _root(self, i):
        r = i
        while self.parent[r] != r:
            self.parent[r] = self.parent[self.parent[r]]   # path halving
            r = self.parent[r]
        return r

    @ti.func
    def _union(self, a, b):
        ra, rb = self._root(a), self._root(b)
        if ra != rb:
            self.parent[ti.max(ra, rb)] = ti.min(ra, rb)

    @ti.func
    def _join(self, i, j, rij, r, met: ti.template()):
        """A gas particle's row joins the gas particles' rows within re_n (the gas around
        it, as the lone test counts it); for a liquid row i, ``met`` keeps a gas column of
        each of the first LEVEL_SLOTS pieces its row meets, and a further one is joined to
        the last (a row couples to LEVEL_SLOTS levels at most)."""
        if self.in_level(j):
            if self.in_level(i):
                if r < self.re_n and self.p.kind[j] == Kind.FLUID:
                    self._union(i, j)
            elif r < self.re_lap:
                # nested ifs, not `and`: Taichi 1.7.4 crashed compiling `and` over _root
                unmet = 1   # j's piece is none of those met so far
                for s in ti.static(range(LEVEL_SLOTS)):
                    if met[s] >= 0:
                        if self._root(met[s]) == self._root(j):
                            unmet = 0
                if unmet == 1:
                    if met[LEVEL_SLOTS - 1] >= 0:
                        self._union(met[LEVEL_SLOTS - 1], j)
                    else:
                        for s in ti.static(range(LEVEL_SLOTS)):
                            if unmet == 1:
                                if met[s] < 0:
                                    met[s] = j
                                    unmet = 0

    @ti.func
    def find_pieces(self):
        """Label the pieces of gas (serial): gas particles within re_n of each other are one
        piece. Each piece gets its own pressure level, fixed by its own volume, and its own
        gas solve: the gas solve's links between pieces are cut (:meth:`linked`)."""
        n = self.p.count[None]
        for i in range(n):
            self.parent[i] = i
            self.piece[i] = -1
        for i in range(n):   # the gas rows first, so the liquid rows see their pieces
            if self.in_level(i):
                met = ti.Vector([-1] * LEVEL_SLOTS)
                self.nb.for_each(i, self.re_n, self._join, met)
        for i in range(n):   # liquid rows with gas columns only: the cost stays O(interface)
            if self.candidate[i] == 1 and not self.in_level(i) and self.touches_gas[i] == 1:
                met = ti.Vector([-1] * LEVEL_SLOTS)
                self.nb.for_each(i, self.re_lap, self._join, met)
        found = 0
        for i in range(n):
            if self.in_level(i) and self._root(i) == i:
                self.piece[i] = ti.min(found, MAX_PIECES - 1)
                found += 1
        for i in range(n):
            if self.in_level(i):
                self.piece[i] = self.piece[self._root(i)]
        self.pieces[None] = ti.min(found, MAX_PIECES)

    @ti.func
    def wall_site(self, i, j):
        """In the pressure gradient of gas particle i, j is a wall site that carries p_i
        (see "the liquid as a wall for the gas" in the docstring): a liquid particle, a
        wall, or gas of another piece (the gas solves of two pieces are not linked)."""
        return self.is_gas(i) and (self.p.kind[j] == Kind.WALL or self.is_foreign(i, j)
                                   or (self.is_gas(j) and self.piece[i] != self.piece[j]))

    @ti.func
    def linked(self, i, j):
        """Rows i and j of the gas solve are in one piece (a link between two pieces is
        cut: the liquid between them is a wall to both)."""
        return self.piece[i] == self.piece[j]

    @ti.kernel
    def select(self, which: ti.i32, unknown: ti.template()):
        """The unknowns of one solve: its candidates (rows that are not imposed)."""
        self.pass_now[None] = which
        ti.loop_config(serialize=ti.static(serial_light_loops()))
        for i in range(self.p.count[None]):
            unknown[i] = ti.cast(self.candidate[i] == 1 and self.solve_of[i] == which, ti.i8)
        if which == GAS_SOLVE:   # not a top-level loop: runs serially
            self.find_pieces()
        else:
            for k in range(MAX_PIECES):
                self.level_dirichlet[k] = 0.0

    # -- Eq. (8) in the pressure gradient ----------------------------------------------
    @ti.func
    def exponent(self, i):
        return ti.min(self.same_fluid_density[i] / self.n_bar, 1.0)

    @ti.func
    def gradient_weight(self, r, m):
        w = 0.0
        if r < self.re_grad:
            w = ti.pow(1.0 - r / self.re_grad, m)
        return w

    @ti.func
    def gradient_normaliser(self, m):
        """n0(m) = lattice sum of (1 - r/re)^m."""
        n0 = 0.0
        for k in ti.static(range(len(self.normaliser))):
            n0 += self.normaliser[k][1] * ti.pow(self.normaliser[k][0], m)
        return n0

    @ti.func
    def pair_factor(self, i, j):
        """Weight factor of a gas-liquid pair in the Laplacian and the gradient of fluid
        particle i: 2 rho_i / (rho_i + rho_j) for the liquid (the density-weighted
        pressure between the pair), 0 for the gas (the paper's sum over its own fluid,
        N_xi); 0 too between a gas particle and a wall, either way (see "walls in the PPE"
        in the docstring); 1 for every other pair."""
        f = 1.0
        if (self.is_gas(i) and self.p.kind[j] == Kind.WALL) \
                or (self.p.kind[i] == Kind.WALL and self.is_gas(j)):
            f = 0.0
        if self.is_foreign(i, j):
            if self.phase[i] == self.gas:
                f = 0.0
            else:
                rho_i = self.phase_density(i)
                f = 2.0 * rho_i / (rho_i + self.p.density[j])
        return f
