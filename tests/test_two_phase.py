"""Two fluids: the scene API, the two-fluid model's pieces (pressure/two_fluid.py), the
surface tension's place in it and coarse, short checks of the coupling (surface tension:
test_surface_tension.py; a rising bubble: test_bubble_rise.py)."""

import numpy as np
import pytest

import taichi_mps as mps
from taichi_mps import validation_bubbles as vb
from taichi_mps.operators import flat_surface_density, lattice_offsets
from taichi_mps.particles import Kind
from taichi_mps.pressure.two_fluid import GAS_SOLVE

L0 = 1.0e-4
LIQUID = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1.0e-4, surface_tension=0.01)
GAS = mps.Fluid("gas", density=1.25, kinematic_viscosity=1.44e-5)


def bubble_scene(width=0.006, radius=1.5e-3, liquid=LIQUID, gas=GAS, gravity=0.0, spacing=L0):
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank((0.0, 0.0), (width, width + 4 * spacing))
    scene.block(liquid, (0.0, 0.0), (width, width - 6 * spacing))
    scene.bubble(gas, center=(0.5 * width, 0.5 * width - 3 * spacing), radius=radius)
    scene.gravity = (0.0, -gravity)
    return scene


def test_bubble_replaces_liquid_inside_the_circle():
    layout = bubble_scene().layout()
    fluid = layout.kind == Kind.FLUID
    gas = fluid & (layout.fluid == 1)
    r = np.linalg.norm(layout.position - [0.003, 0.0027], axis=1)
    assert np.array_equal(gas, fluid & (r < 1.5e-3))
    assert abs(gas.sum() * L0**2 / (np.pi * 1.5e-3**2) - 1.0) < 0.02


@pytest.mark.parametrize("kwargs, message", [
    ({"radius": 1.0e-4}, "radius must be >= 1.5 l0"),
    ({"radius": -1.0}, "radius must be a finite number > 0"),
    ({"center": (0.001, 0.003), "radius": 1.5e-3}, "must lie inside the tank"),
    ({"center": (0.003,)}, "bubble center must be 2 finite numbers"),
])
def test_bubble_input_errors(kwargs, message):
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.006, 0.006))
    scene.block(LIQUID, (0.0, 0.0), (0.006, 0.006))
    with pytest.raises(ValueError, match=message):
        scene.bubble(GAS, **{"center": (0.003, 0.003), "radius": 1.0e-3, **kwargs})


def test_at_most_two_fluids_and_a_tank_first():
    scene = mps.Scene(dim=2, spacing=L0)
    with pytest.raises(ValueError, match="add a tank"):
        scene.bubble(GAS, center=(0.003, 0.003), radius=1.0e-3)
    scene.tank((0.0, 0.0), (0.006, 0.006))
    scene.block(LIQUID, (0.0, 0.0), (0.006, 0.006))
    scene.bubble(GAS, center=(0.002, 0.002), radius=1.0e-3)
    third = mps.Fluid("oil", density=900.0)
    with pytest.raises(ValueError, match="at most two fluids"):
        scene.bubble(third, center=(0.004, 0.004), radius=1.0e-3)


def test_capillary_time_step_limit_is_checked():
    # sqrt((71.25 + 1.25) 1e-12 / (4 pi 0.01)) = 2.4e-5 s
    thin = mps.Fluid("liquid", density=71.25, kinematic_viscosity=5.75e-6, surface_tension=0.01)
    with pytest.raises(ValueError, match="capillary limit"):
        mps.Simulation(bubble_scene(liquid=thin), dt=3.0e-5)


def test_two_fluids_need_the_cg_solver():
    with pytest.raises(ValueError, match="solver must be 'cg' in a two-fluid scene"):
        mps.Simulation(bubble_scene(), dt=1e-5, solver="jacobi")


def test_two_fluids_refuse_the_gradient_correction():
    with pytest.raises(ValueError, match="gradient_correction must be False in a two-fluid scene"):
        mps.Simulation(bubble_scene(), dt=1e-5, gradient_correction=True)


def test_flat_surface_density_is_the_half_lattice():
    offsets = lattice_offsets(2, 2.1)
    r = np.linalg.norm(offsets, axis=1)
    w = 2.1 / r - 1.0
    n0 = w.sum()
    below = w[offsets[:, 1] < 0].sum()
    assert flat_surface_density(2, 2.1) == pytest.approx(n0 - below, rel=1e-12)
    # ... and it is what the simulation measures for the first gas row of a layer
    scene = mps.Scene(dim=2, spacing=L0)
    scene.tank((0.0, 0.0), (0.003, 0.003))
    scene.block(LIQUID, (0.0, 0.0), (0.003, 0.0015))
    scene.block(GAS, (0.0, 0.0015), (0.003, 0.003))
    sim = mps.Simulation(scene, dt=1e-6, collision_distance=0.0)
    sim.step()
    s = sim.state()
    n_tilde = sim.poisson.coupling.same_fluid_density.to_numpy()[: len(s["kind"])]
    first_gas_row = (s["kind"] == Kind.FLUID) & (np.abs(s["position"][:, 1] - 0.00155) < 0.3 * L0) \
        & (np.abs(s["position"][:, 0] - 0.0015) < 0.0005)
    assert first_gas_row.sum() >= 5
    assert np.allclose(n_tilde[first_gas_row], sim.poisson.coupling.n_bar, rtol=1e-3)


def test_resting_bubble_without_forces_stays_at_rest():
    """No gravity, no surface tension: with the velocity-divergence source nothing moves
    at all. With Eq. (3) the second row below the free surface (n* slightly below n0 on
    the lattice) pulls a little, since two-fluid scenes do not clip negative pressures:
    3e-4 m/s after 100 steps."""
    quiet = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1.0e-4)
    sim = mps.Simulation(bubble_scene(liquid=quiet), dt=1e-5, source_term="divergence")
    assert "surface_tension" not in sim.effects and "two_fluid" in sim.effects
    sim.advance(20)
    assert sim.last["max_speed"] == 0.0
    sim = mps.Simulation(bubble_scene(liquid=quiet), dt=1e-5, source_term="mixed")
    sim.advance(100)
    assert sim.last["max_speed"] < 1e-3


def test_gas_pieces_are_the_gas_within_re_n():
    """Two bubbles whose nearest gas particles are 2 l0 apart (< re_n = 2.1 l0) are one
    piece of gas, with one pressure level; 3 l0 apart (within re_laplacian, beyond re_n)
    or 5 l0, two, and the gas solve links no row of one to the other (the liquid between
    them is a wall to both). With the gas solve's own connectivity (re_laplacian), 3 l0
    apart was one piece, tied by links of w ~ 0.03 (pressure/two_fluid.py). The three
    pairs share one tank, 60 l0 apart (one Simulation compiles once)."""
    l0, r, apart = 1.5e-4, 9.0e-4, 60
    expected = {1: 1, 2: 2, 4: 2}   # gap between the bubbles [l0] -> pieces
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (apart * len(expected) * l0, 34 * l0))
    scene.block(LIQUID, (0.0, 0.0), (apart * len(expected) * l0, 30 * l0))
    for k, gap in enumerate(expected):
        left = (apart * k + 20) * l0
        for x in (left, left + 2 * r + gap * l0):
            scene.bubble(GAS, center=(x, 15 * l0), radius=r)
    sim = mps.Simulation(scene, dt=1e-5, source_term="mixed")
    sim.step()
    cp, ppe = sim.poisson.coupling, sim.poisson
    assert cp.pieces[None] == sum(expected.values())
    n = sim.particles.count[None]
    piece, solve = cp.piece.to_numpy()[:n], cp.solve_of.to_numpy()[:n]
    gas_rows = np.flatnonzero((piece >= 0) & (solve == GAS_SOLVE))
    assert {int(k) for k in piece[gas_rows]} == set(range(cp.pieces[None]))
    x = sim.state()["position"][gas_rows, 0]
    for k, (gap, pieces) in enumerate(expected.items()):
        pair = (x >= apart * k * l0) & (x < apart * (k + 1) * l0)
        assert len(set(piece[gas_rows[pair]].tolist())) == pieces, gap
    # the gas solve's rows as solved (compacted to their unknown columns)
    length, col = ppe.row_length.to_numpy(), ppe.col.to_numpy()
    crossing = sum(int(np.count_nonzero(piece[col[i, :length[i]]] != piece[i])) for i in gas_rows)
    assert crossing == 0


def gas_beside_liquid(l0, height, gas_width, width, liquid, pressure):
    """A tank of gas (x < gas_width) beside liquid, stepped once (the coupling's
    classification and Eq. (8)'s densities), then one pressure gradient of the pressure
    field ``pressure(state)``: (sim, state, each particle's velocity correction)."""
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (width, height + 4 * l0))
    scene.block(GAS, (0.0, 0.0), (gas_width, height))
    scene.block(liquid, (gas_width, 0.0), (width, height))
    sim = mps.Simulation(scene, dt=1e-5, source_term="mixed")
    sim.step()
    s = sim.state()
    sim.particles.pressure.from_numpy(np.resize(pressure(s), sim.particles.capacity))
    sim.gradient.correct(sim.dt)
    return sim, s, sim.gradient.correction.to_numpy()[: len(s["kind"])]


def test_gas_sliding_past_the_liquid_moves_its_source_reading_less():
    """The liquid rows at the gas read their PPE source's number density at
    re_interface_source = 3.1 l0 (pressure/two_fluid.py). The gas lattice slid along a
    flat interface by quarters of a spacing: the first liquid row's n at 2.1 l0 (the
    particles' number_density) swings by 0.16% of n0 on this ideal lattice, the source's
    reading by 0.04%, and the reading stays within 0.03% of n0 on average (its
    normalisation). On a disordered interface the swing is 1.2-1.7% per spacing."""
    l0 = 1.0e-4
    liquid = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1.0e-4)   # no sigma
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (20 * l0, 24 * l0))
    scene.block(GAS, (0.0, 0.0), (8 * l0, 20 * l0))
    scene.block(liquid, (8 * l0, 0.0), (20 * l0, 20 * l0))
    sim = mps.Simulation(scene, dt=1e-5, source_term="standard")
    assert sim.poisson.interface_reading
    s = sim.state()
    gas = (s["kind"] == Kind.FLUID) & (s["fluid"] == scene.fluids.index(GAS))
    x, y = s["position"][:, 0] / l0, s["position"][:, 1] / l0
    first_row = ~gas & (s["kind"] == Kind.FLUID) & (x < 9) & (y > 7) & (y < 13)
    # rhs = rho_l alpha (n - n0) / (n0 dt^2) scale, with p = 0 (pressure/source.py)
    per_unit = liquid.density * sim.numerics.relaxation * sim.poisson.scale / sim.dt**2
    n_narrow, n_source = [], []
    for shift in (0.0, 0.25, 0.5, 0.75):
        position = s["position"].copy()
        position[gas, 1] += shift * l0
        sim.particles.position.from_numpy(np.resize(position, (sim.particles.capacity, 2)))
        sim.particles.velocity.fill(0.0)
        sim.particles.pressure.fill(0.0)
        sim.neighbors.invalidate()
        sim.neighbors.update()
        sim.poisson.assemble(sim.dt)
        n_narrow.append(sim.particles.number_density.to_numpy()[: len(x)][first_row]
                        / sim.lattice.n0)
        n_source.append(1.0 + sim.poisson.rhs.to_numpy()[: len(x)][first_row] / per_unit)
    n_narrow, n_source = np.array(n_narrow), np.array(n_source)
    assert first_row.sum() >= 5
    swing_narrow = (n_narrow.max(axis=0) - n_narrow.min(axis=0)).mean()
    swing_source = (n_source.max(axis=0) - n_source.min(axis=0)).mean()
    assert swing_source < 0.5 * swing_narrow, (swing_source, swing_narrow)
    assert abs(n_source.mean() - 1.0) < 1e-3, n_source.mean()


@pytest.mark.slow
def test_merging_bubbles_stay_one_bubble_and_keep_their_gas_within_one_and_a_half_percent():
    """The stress case bubbles_merging (R = 12 l0, one liquid row between the bubbles) over
    its first 1600 steps: the two merge by step 200 and stay one bubble, and the gas's
    Voronoi volume stays within 1.5% (+1.1% at most, with its PPE source read by the
    Wendland bell; re/r - 1 grew +2.8% by step 500, pressure/two_fluid.py). Without the
    scene's particle shifting the liquid under the merged bubble lined up into lanes with
    a gap between them, and the bubble's rear lost two particles at step ~1500
    (scenes/bubble_rise.py, BENCHMARKS.md "Shifting in the two-fluid scenes")."""
    from taichi_mps.stress_bubbles import bubbles_merging

    sim = bubbles_merging(True).sim
    assert sim.numerics.gas_source_weight == "wendland" and sim.numerics.shifting > 0
    v0 = vb.gas_volume(sim.state(), sim.spacing)
    worst, pieces = 0.0, []
    for _ in range(16):
        sim.advance(100)
        s = sim.state()
        worst = max(worst, abs(vb.gas_volume(s, sim.spacing) / v0 - 1.0))
        pieces.append(vb.gas_pieces(s, sim.spacing))
    assert pieces[2:] == [1] * 14, pieces
    assert worst < 0.015, worst


def test_a_wall_never_draws_the_gas_into_itself():
    """To a gas particle a wall is a wall site at the particle's own pressure, as the
    liquid is (the paper: for the gas, the liquid is treated as the walls are). With the
    walls' own pressure, a wall below the gas's was the p^ of the min form, so the gas
    and the liquid pushed a gas particle into the wall and the wall held it less: in
    the stress case bubble_near_wall a gas particle crept into the wall row at 0.12-0.18
    m/s (pressure/two_fluid.py). Gas at 10 Pa against walls at 5 Pa: no gas particle
    next to the wall is pushed into it."""
    l0 = 1.0e-4
    sim, s, correction = gas_beside_liquid(
        l0, 12 * l0, 6 * l0, 20 * l0, LIQUID,
        lambda s: np.where(s["kind"] == Kind.WALL, 5.0, 10.0))
    gas = (s["kind"] == Kind.FLUID) & (s["fluid"] == sim.scene.fluids.index(GAS))
    by_wall = gas & (s["position"][:, 0] < l0) & (s["position"][:, 1] > 2 * l0) \
        & (s["position"][:, 1] < 10 * l0)
    push = correction[by_wall, 0]
    assert by_wall.sum() >= 6 and push.min() >= -1e-12, push


def test_pressure_along_a_flat_interface_pushes_no_liquid_off_the_gas():
    """The pair factor 2 rho_l / (rho_l + rho_g) weighs a liquid particle's pressure
    difference to its gas neighbours, not the min form's repulsion p_i - p^_i, which is
    the same for every neighbour. Weighted by it, the repulsion from the gas side was
    twice the liquid side's, so the first liquid row was pushed off the gas (a force the
    PPE does not see): in the coarse 1000:1 rise the gas grew by 11% by t = 0.05 s (5.6%
    now; pressure/gradient.py). A flat interface, the pressure rising along it: the first
    liquid row moves along the interface, not off it (before, off it at 0.92 times the
    speed along it)."""
    l0 = 1.0e-4
    liquid = mps.Fluid("liquid", density=71.25, kinematic_viscosity=1.0e-4)   # no sigma
    sim, s, correction = gas_beside_liquid(
        l0, 20 * l0, 8 * l0, 20 * l0, liquid,
        lambda s: 10.0 + 1.0e5 * s["position"][:, 1])   # 1 Pa per l0 along the interface
    x, y = s["position"][:, 0] / l0, s["position"][:, 1] / l0
    first_row = (s["kind"] == Kind.FLUID) & (s["fluid"] == sim.scene.fluids.index(liquid)) \
        & (x < 9) & (y > 6) & (y < 14)
    assert first_row.sum() >= 6
    along = np.abs(correction[first_row, 1]).mean()
    off = np.abs(correction[first_row, 0]).max()
    assert off < 0.05 * along, (off, along)


def test_a_liquid_row_between_three_pieces_keeps_them_apart():
    """Three pockets of 9 gas particles, 2.24-4 l0 apart (beyond re_n: three pieces),
    each 2 l0 from one liquid particle, whose row couples to all three levels. With
    room for two levels per row the third was joined to the second, and a joined piece
    takes its gas pressure from its own compression on the other's level: that threw
    the coarse 57:1 rise's liquid to 2.47 m/s (pressure/two_fluid.py)."""
    l0 = 1.5e-4
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (40 * l0, 34 * l0))
    scene.block(LIQUID, (0.0, 0.0), (40 * l0, 30 * l0))
    liquid = np.array([20.5, 15.5])   # a lattice site, in l0
    for offset in ((-3, -1), (3, -1), (0, 3)):   # 3 x 3 pockets round lattice sites
        scene.bubble(GAS, center=tuple((liquid + offset) * l0), radius=1.5 * l0)
    sim = mps.Simulation(scene, dt=1e-5, source_term="mixed")
    sim.step()
    cp = sim.poisson.coupling
    n = sim.particles.count[None]
    piece, solve = cp.piece.to_numpy()[:n], cp.solve_of.to_numpy()[:n]
    s = sim.state()
    gas = (s["kind"] == Kind.FLUID) & (s["fluid"] == sim.scene.fluids.index(GAS))
    assert cp.pieces[None] == 3
    assert np.bincount(piece[gas & (solve == GAS_SOLVE)]).tolist() == [9, 9, 9]


LONE_SETS = {   # lattice offsets (in l0) of the gas particles kept
    "one": [(0, 0)], "two": [(0, 0), (1, 0)], "three": [(0, 0), (1, 0), (0, 1)],
    # the centre has w(l0) of gas round it (3 x w(sqrt 2 l0) = 1.46 >= 1.10), its three
    # neighbours less (0.49 + 0.05 (+ 0.05)): lone, and so the centre too
    "star": [(0, 0), (1, 1), (-1, 1), (1, -1)],
}


def test_lone_gas_moves_with_the_liquid():
    """One, two or three gas particles alone in a still tank of the ellipsoidal case's
    liquid (as gas shed from a rising bubble is), or a star of four whose centre alone
    has gas round it: they act as liquid in the coupling (pressure/two_fluid.py), so they
    take the hydrostatic pressure around them and the liquid keeps its place. Before, a
    single one was a gas row with no gas neighbour, left at p = 0 inside the liquid: the
    liquid collapsed into it (n = 2.2 n0 after 2000 steps, 0.18 m/s in the tank, 3 l0 of
    sinking; measured with the code of the time on this scene). Without the cluster rule
    two rose 0.18 l0 as a piece of gas and three sat at 45 Pa in liquid at 2.2 Pa: their
    own compression set their pressure. While the star's lone particles counted in its
    cluster, the centre stayed gas with no gas to solve with (no row in either solve):
    its pressure froze while the liquid round it saw it across the Laplace jump. That is
    how the paper-resolution ellipsoidal rise stopped at t = 0.14 s (BENCHMARKS.md).

    The four sets share one tank, 30 l0 apart (one Simulation compiles once): the still
    liquid between them carries only its hydrostatic pressure."""
    l0, apart, level = 1.5e-4, 30, 30 * 1.5e-4   # level: the liquid's top
    names = sorted(LONE_SETS)
    liquid = mps.Fluid("liquid", density=71.25, kinematic_viscosity=5.75e-6,
                       surface_tension=10.66e-3)
    scene = mps.Scene(dim=2, spacing=l0)
    scene.tank((0.0, 0.0), (apart * len(names) * l0, 34 * l0))
    scene.block(liquid, (0.0, 0.0), (apart * len(names) * l0, level))
    centres = [((apart * k + 15) * l0, 8 * l0) for k in range(len(names))]
    for centre in centres:
        scene.bubble(GAS, center=centre, radius=2.5 * l0)
    scene.gravity = (0.0, -9.81)
    sim = mps.Simulation(scene, dt=1e-5, source_term="mixed")
    s0 = sim.state()
    is_gas, fluid = vb.gas_state(s0)
    gas = np.flatnonzero(is_gas)

    def nearest_gas(x):
        return gas[np.argmin(np.linalg.norm(s0["position"][gas] - x, axis=1))]

    lone = {}
    for name, centre in zip(names, centres, strict=True):
        sites = s0["position"][nearest_gas(centre)] + l0 * np.array(LONE_SETS[name], float)
        lone[name] = np.array([nearest_gas(x) for x in sites])
        assert np.allclose(s0["position"][lone[name]], sites), name
    back = is_gas.copy()
    back[np.concatenate(list(lone.values()))] = False   # the bubbles' other particles become liquid
    for field, value in ((sim.particles.fluid, 0), (sim.particles.density, liquid.density),
                         (sim.particles.viscosity, liquid.kinematic_viscosity)):
        a = field.to_numpy()
        a[:len(back)][back] = value
        field.from_numpy(a)
    fastest = 0.0
    for _ in range(1000):
        fastest = max(fastest, sim.step()["max_speed"])
    s = sim.state()
    x = s["position"]
    still_gas = vb.gas_state(s)[0]
    assert still_gas.sum() == sum(len(k) for k in lone.values())
    for name, kept in lone.items():
        depth = level - s0["position"][kept, 1]
        centre = x[kept].mean(axis=0)
        around = fluid & (np.linalg.norm(x - centre, axis=1) < 3 * l0)
        around[kept] = False
        assert still_gas[kept].all(), name
        assert s["pressure"][kept].mean() == pytest.approx(s["pressure"][around].mean(), rel=0.02), name
        assert s["pressure"][kept] == pytest.approx(liquid.density * 9.81 * depth, rel=0.1), name
        assert s["number_density"][kept] == pytest.approx(np.full(len(kept), sim.lattice.n0),
                                                          rel=0.01), name
        assert np.linalg.norm(centre - s0["position"][kept].mean(axis=0)) < 0.1 * l0, name
    assert fastest < 0.05


def _deep_column(spacing):
    """Hysing et al.'s case-1 column (a 0.25 bubble under 1.5 of liquid), its gas with
    air's bulk modulus (the two-phase default)."""
    liquid = mps.Fluid("liquid", density=1000.0, kinematic_viscosity=0.01, surface_tension=24.5)
    gas = mps.Fluid("gas", density=100.0, kinematic_viscosity=0.01)
    scene = mps.Scene(dim=2, spacing=spacing)
    scene.tank(lo=(0.0, 0.0), hi=(1.0, 2.25), slip=("x-", "x+"))
    scene.block(liquid, lo=(0.0, 0.0), hi=(1.0, 2.0))
    scene.bubble(gas, center=(0.5, 0.5), radius=0.25)
    scene.gravity = (0.0, -0.98)
    return scene


def _resting(scene):
    """(pressure, kind, height, liquid mask, gas mask) of the scene's start (gas: fluid 1,
    densities 1000 / 100)."""
    from taichi_mps.pressure.two_fluid import resting_pressure

    layout = scene.layout()
    fluid = layout.fluid.astype(int)
    p = resting_pressure(layout.position, layout.kind, fluid, 1, [1000.0, 100.0],
                         scene.gravity, scene.spacing)
    liquid = (layout.kind == Kind.FLUID) & (fluid == 0)
    return p, layout.kind, layout.position[:, 1], liquid, fluid == 1


def test_resting_pressure_is_the_columns():
    """The start pressure: rho_l g (H - y) in the liquid and the walls, the liquid's at
    the bubble's centroid plus the gas's own hydrostatic part in the gas; under a layer
    of gas, the layer's weight."""
    p, kind, y, liquid, gas = _resting(_deep_column(0.05))
    assert p[liquid] == pytest.approx(980.0 * (2.0 - y[liquid]))
    y_c = y[gas].mean()
    assert p[gas] == pytest.approx(980.0 * (2.0 - y_c) + 98.0 * (y_c - y[gas]))
    floor = (kind == Kind.WALL) & (y < 0.0)
    assert p[floor] == pytest.approx(980.0 * (2.0 - y[floor]))
    assert np.all(p[kind == Kind.DUMMY] == 0.0)
    # a layer of gas over the liquid weighs as gas
    scene = mps.Scene(dim=2, spacing=0.05)
    scene.tank(lo=(0.0, 0.0), hi=(0.5, 1.0))
    scene.block(mps.Fluid("liquid", density=1000.0), lo=(0.0, 0.0), hi=(0.5, 0.6))
    scene.block(mps.Fluid("gas", density=100.0), lo=(0.0, 0.6), hi=(0.5, 0.8))
    scene.gravity = (0.0, -9.8)
    p, kind, y, liquid, gas = _resting(scene)
    assert p[gas] == pytest.approx(980.0 * (0.8 - y[gas]))
    assert p[liquid] == pytest.approx(980.0 * 0.2 + 9800.0 * (0.6 - y[liquid]))


def test_gas_with_airs_modulus_carries_its_column_from_the_start():
    """Started at p = 0, the gas had to compress before it carried the 1.5 kPa column
    above it: the liquid fell and then bounced (at l0 = 0.025: the floor at 18% of rho g
    H at t = 0.02 s, the liquid's mean velocity -0.036 m/s at t = 0.05 s; here the floor
    read 163 Pa at the first step). Started at its resting pressure, the liquid stays up."""
    sim = mps.Simulation(_deep_column(0.05), dt=2e-3, source_term="mixed")
    assert sim.state()["pressure"].max() > 0.0
    floor = []
    while sim.time < 0.05 - 1e-9:
        sim.step()
        s = sim.state()
        liquid = (s["kind"] == Kind.FLUID) & (s["fluid"] == 0)
        floor.append(s["pressure"][liquid & (s["position"][:, 1] < 0.1)].mean())
    assert min(floor) > 0.8 * 1000.0 * 0.98 * 1.95   # the lowest row's depth
    assert abs(s["velocity"][liquid, 1].mean()) < 0.005
