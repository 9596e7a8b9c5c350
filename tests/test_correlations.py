"""The references the rise cases are compared with (taichi_mps/correlations.py)."""

import math
from pathlib import Path

import numpy as np
import pytest

from taichi_mps import correlations as c
from taichi_mps.cli import load_scene_module

# the paper's sphere case (scenes/bubble_rise.py): Eo = 0.8, d = 3.4 mm
RHO_L, RHO_G, NU_L, SIGMA = 71.25, 1.25, 1.0e-4, 10.0e-3
D = math.sqrt(0.8 * SIGMA / (c.G * (RHO_L - RHO_G)))
MU_L = RHO_L * NU_L


def _buoyancy():
    return (RHO_L - RHO_G) * c.G * math.pi * (0.5 * D) ** 2


def test_round_2d_bubble_oseen_velocity_balances_its_buoyancy():
    u = c.round_2d_bubble_velocity(D, RHO_L, RHO_G, MU_L)
    re = RHO_L * u * D / MU_L
    drag = 4.0 * math.pi * MU_L * u / (1.0 - c.EULER_GAMMA + math.log(8.0 / re))
    assert drag == pytest.approx(_buoyancy(), rel=1e-9)
    assert 1.0 < re < 8.0 * math.exp(1.0 - c.EULER_GAMMA)   # a viscous case, in range


def test_round_2d_bubble_between_walls_is_faxens_drag_less_its_no_slip_half():
    h = 0.018
    u = c.round_2d_bubble_velocity(D, RHO_L, RHO_G, MU_L, half_width=h)
    rigid = 4.0 * math.pi * MU_L * u / (math.log(h / (0.5 * D)) - 0.9157)   # Faxen, no slip
    assert rigid > _buoyancy()                       # at that speed a rigid one drags more
    assert 4.0 * math.pi * MU_L * u / (math.log(h / (0.5 * D)) - 0.4157) == \
        pytest.approx(_buoyancy(), rel=1e-12)
    wider = c.round_2d_bubble_velocity(D, RHO_L, RHO_G, MU_L, half_width=2 * h)
    assert wider > u                                 # the Stokeslet's logarithm: walls slow it


def test_round_2d_bubble_limits():
    with pytest.raises(ValueError, match="half_width must exceed the radius"):
        c.round_2d_bubble_velocity(D, RHO_L, RHO_G, MU_L, half_width=0.4 * D)
    # the ellipsoidal case's thin liquid: far past Oseen's range
    assert math.isnan(c.round_2d_bubble_velocity(6.8e-3, 71.25, 1.25, 71.25 * 5.75e-6))


def test_round_2d_reference_only_where_its_premises_hold():
    """Of the paper's three cases (scenes/bubble_rise.py) only the sphere gets it: the
    ellipsoidal one is past Oseen's range, the cap would deform (mu U / sigma ~ 1.7)."""
    scene = load_scene_module(Path(__file__).parents[1] / "scenes" / "bubble_rise.py")
    got = {}
    for name, case in scene.CASES.items():
        rho_l, sigma = case["liquid_density"], case["surface_tension"]
        got[name] = c.round_2d_bubble_reference(
            scene.bubble_diameter(name), rho_l, scene.GAS_DENSITY,
            rho_l * case["liquid_viscosity"], sigma, 0.5 * scene.WIDTH)
    assert got["ellipsoidal"] is None and got["sphere-cap"] is None
    assert got["sphere"]["oseen"] < got["sphere"]["walls"]   # inertia's cut-off is nearer


# the paper's sphere-cap liquid (scenes/bubble_rise.py) and a nose of R = 7.6 mm
CAP_RHO_L, CAP_MU_L, NOSE = 101.25, 101.25 * 3.0e-4, 7.6e-3


@pytest.mark.parametrize("mu_l", [0.0, CAP_MU_L])
def test_cap_2d_velocity_balances_the_normal_stress_at_the_nose(mu_l):
    """On the nose r = R, potential flow past a cylinder: the liquid's normal stress
    (Bernoulli's pressure, the viscous 2 mu du_r/dr = -4 mu U cos(theta) / R) less the
    gas's hydrostatic pressure is the same at theta = 0 and at theta = 0.01: its
    theta^2 term vanishes at the returned U."""
    u = c.cap_2d_bubble_velocity(NOSE, CAP_RHO_L, RHO_G, mu_l)["viscous" if mu_l else "inviscid"]

    def jump(theta):
        liquid = (-0.5 * CAP_RHO_L * (2.0 * u * math.sin(theta)) ** 2
                  - CAP_RHO_L * c.G * NOSE * math.cos(theta)
                  + 4.0 * mu_l * u * math.cos(theta) / NOSE)
        return liquid + RHO_G * c.G * NOSE * math.cos(theta)

    scale = CAP_RHO_L * u * u   # the jump's theta^2 terms are of this order
    assert abs(jump(0.01) - jump(0.0)) / 1e-4 < 1e-3 * scale


def test_cap_2d_velocity_limits():
    both = c.cap_2d_bubble_velocity(NOSE, CAP_RHO_L, RHO_G, CAP_MU_L)
    assert both["viscous"] < both["inviscid"]        # viscosity slows it
    assert both["inviscid"] == pytest.approx(0.5 * math.sqrt(c.G * (1 - RHO_G / CAP_RHO_L) * NOSE))
    assert c.cap_2d_bubble_velocity(NOSE, CAP_RHO_L, RHO_G, 0.0)["viscous"] == \
        pytest.approx(both["inviscid"])
    with pytest.raises(ValueError, match="nose_radius must be > 0 m"):
        c.cap_2d_bubble_velocity(0.0, CAP_RHO_L, RHO_G, CAP_MU_L)


# the paper's ellipsoidal case (scenes/bubble_rise.py): Eo = 3, d = 6.8 mm
ELL_RHO_L, ELL_SIGMA = 71.25, 10.66e-3
ELL_D = math.sqrt(3.0 * ELL_SIGMA / (c.G * (ELL_RHO_L - RHO_G)))


@pytest.mark.parametrize("aspect", [0.4, 0.62, 0.9])
def test_tomiyama_2002_is_the_nose_balance_on_a_spheroid(aspect):
    """The nose balance of correlations.py's docstring on an oblate spheroid, its
    depolarization factor N integrated numerically (not Tomiyama's closed form):
    rho U^2 E^2 / (1 - N)^2 = (rho_l - rho_g) g b + 4 sigma b (1 - E^2) / a^2 gives
    Tomiyama et al.'s (2002) V."""
    from scipy.integrate import quad

    a = 0.5 * ELL_D / aspect ** (1.0 / 3.0)   # the sphere's volume: a^2 b = (d / 2)^3
    b = aspect * a
    # N = (a^2 b / 2) int_0^inf dq / ((q + b^2)^1.5 (q + a^2)), in units of a^2
    n = 0.5 * aspect * quad(lambda q: 1.0 / ((q + aspect**2) ** 1.5 * (q + 1.0)), 0, math.inf,
                            epsabs=0, epsrel=1e-12)[0]
    u = math.sqrt(((ELL_RHO_L - RHO_G) * c.G * b + 4.0 * ELL_SIGMA * b * (1 - aspect**2) / a**2)
                  * (1.0 - n) ** 2 / (ELL_RHO_L * aspect**2))
    assert c.tomiyama_2002_velocity(ELL_D, aspect, ELL_RHO_L, RHO_G, ELL_SIGMA) == \
        pytest.approx(u, rel=1e-7)


@pytest.mark.parametrize("aspect", [0.4, 0.62, 0.9, 1.0])
def test_ellipse_2d_velocity_balances_the_normal_stress_at_the_nose(aspect):
    """On an elliptic cylinder x = a cos(eta), y = b sin(eta) of the circle's area, in
    potential flow along b (surface speed U (a + b) |cos eta| / sqrt(a^2 sin^2 + b^2
    cos^2)), Bernoulli's pressure, the liquid's and the gas's hydrostatics and sigma
    times the exact curvature balance to zeta^2 near the nose eta = pi / 2 - zeta."""
    a = 0.5 * ELL_D / math.sqrt(aspect)
    b = aspect * a
    u = c.ellipse_2d_velocity(ELL_D, aspect, ELL_RHO_L, RHO_G, ELL_SIGMA)

    def jump(zeta):   # the liquid's pressure plus sigma kappa, less the gas's: constant
        eta = 0.5 * math.pi - zeta
        root = math.sqrt(a * a * math.sin(eta) ** 2 + b * b * math.cos(eta) ** 2)
        speed = u * (a + b) * abs(math.cos(eta)) / root
        return (0.5 * ELL_RHO_L * speed**2 + (ELL_RHO_L - RHO_G) * c.G * b * math.sin(eta)
                - ELL_SIGMA * a * b / root**3)

    assert abs(jump(0.01) - jump(0.0)) / 1e-4 < 1e-3 * ELL_RHO_L * u * u
    if aspect == 1.0:   # a circle: the cap's
        assert u == pytest.approx(c.cap_2d_bubble_velocity(0.5 * ELL_D, ELL_RHO_L, RHO_G,
                                                           0.0)["inviscid"])


@pytest.mark.parametrize("aspect", [0.5, 1.0])
def test_ellipse_potential_flow_slips_along_the_surface_at_the_theory_speed(aspect):
    """On the surface the flow is tangent to it at the speed the nose balance above takes,
    U (a + b) |cos eta| / sqrt(a^2 sin^2 + b^2 cos^2) (a circle's 2 U |cos eta|), zero at
    the nose; far away the liquid passes at -U."""
    a, b, u = 1.0, aspect, 0.2
    eta = np.linspace(-0.5 * np.pi, 1.5 * np.pi, 37)
    surface = np.stack([a * np.cos(eta), b * np.sin(eta)], axis=1)
    v = c.ellipse_potential_flow(surface, a, b, u)
    normal = np.stack([b * np.cos(eta), a * np.sin(eta)], axis=1)
    root = np.sqrt(a * a * np.sin(eta) ** 2 + b * b * np.cos(eta) ** 2)
    assert np.abs((v * normal).sum(axis=1)).max() < 1e-9
    assert np.linalg.norm(v, axis=1) == pytest.approx(u * (a + b) * np.abs(np.cos(eta)) / root,
                                                      abs=1e-9)
    assert c.ellipse_potential_flow([[3e3, -4e3]], a, b, u)[0] == pytest.approx([0.0, -u],
                                                                                 abs=1e-6)
