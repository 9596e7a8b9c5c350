"""Bubble correlations the rise cases are compared with (REFERENCES.md).

Eotvos, Morton and Reynolds numbers, and the terminal velocity of a single bubble from
the force balance V = sqrt(4 g (rho_l - rho_g) d / (3 rho_l C_D)) with the drag
coefficient of Tomiyama, Kataoka, Zun & Sakaguchi (1998, JSME Int. J. B 41:472) for a
pure system:

    C_D = max{ min[16/Re (1 + 0.15 Re^0.687), 48/Re], 8/3 Eo / (Eo + 4) }.

They are for 3D bubbles; the simulated bubbles are 2D (cylinders), so the comparison is
of a 2D computation against a 3D correlation, as in the paper.

For a 2D bubble that stays round at low Reynolds number there is theory instead
(:func:`round_2d_bubble_velocity`): a circular cylinder with a free-slip surface, whose
drag per unit length 4 pi mu U / D balances its buoyancy (rho_l - rho_g) g pi a^2. Its
inner Stokes flow is a Stokeslet with no dipole (the zero-shear condition leaves none),
so D is the rigid cylinder's plus 1/2. Then D comes from what cuts the Stokeslet's
logarithm off:
- Oseen, unbounded: D = 1 - gamma + ln(8 / Re_d), from Lamb's (1911) rigid cylinder's
  1/2 - gamma + ln(8 / Re_d), Re_d = rho_l U d / mu_l (valid for Re_d << 1; Lamb's
  denominator vanishes at Re_d = 7.4, so by Re_d ~ 3 it inflates the drag);
- Stokes midway between two walls a distance h from its axis (no inertia): D = ln(h / a)
  - 0.4157, from Faxen's ln(h / a) - 0.9157 for the rigid cylinder, to O((a / h)^2).

For a 2D cap bubble (large Eo: gravity and inertia shape it, surface tension does not)
the reference is its nose (:func:`cap_2d_bubble_velocity`): Davies & Taylor's (1950)
argument on a cylinder instead of a sphere. Potential flow past the nose, a circle of
radius R, has the surface speed 2 U sin(theta) (a sphere's: 3/2 U sin(theta)); the
normal stress there, Bernoulli's pressure minus the viscous normal stress 2 mu du_r/dr =
-4 mu U cos(theta) / R of the same flow (Joseph 2003, J. Fluid Mech. 488:213, "viscous
potential flow"), must equal the gas's pressure less sigma / R. Its theta^2 terms give

    U^2 + (nu_l / R) U - (rho_l - rho_g) g R / (4 rho_l) = 0,

so U = sqrt(g' R) / 2 without viscosity (Davies & Taylor's 3D one is 2/3 sqrt(g' R);
Collins 1965, J. Fluid Mech. 22:763, treats the plane bubble: cited from memory, its
number not checked here). On a sphere the same steps give Joseph's 3D formula (C_D = 6
+ 32 / Re), which he found to agree with Bhaga & Weber's (1981) caps. The nose is taken
round (Joseph's s = 0); walls are not in it.

For an ellipsoidal bubble at low Morton number (inviscid, its shape set by surface
tension), Tomiyama, Celata, Hosokawa & Yoshida (2002, Int. J. Multiphase Flow 28:1497)
give V from the aspect ratio E (:func:`tomiyama_2002_velocity`). The same nose balance
reproduces their formula exactly: on an oblate spheroid the surface speed near the nose
is U E zeta / (1 - N) (N its depolarization factor along the axis), the height falls as
b zeta^2 / 2 and the curvature's sum grows by (2 b / a^2)(1 - E^2) zeta^2; the zeta^2
terms give F(E) = (1 - N) sqrt(1 - E^2) / E, Tomiyama's F (tests/test_correlations.py
checks it). On an elliptic cylinder (semi-axes a across, b = E a along the rise) the
surface speed is U (1 + E) zeta, one curvature grows by (b / a^2)(3/2)(1 - E^2) zeta^2:

    U = sqrt( (rho_l - rho_g) g d sqrt(E) / (2 rho_l) + 6 sigma E^1.5 (1 - E^2) / (rho_l d) )
        / (1 + E),      d the diameter of the circle of the bubble's area

(:func:`ellipse_2d_velocity`; E = 1 gives the cap's sqrt(g' R) / 2). Like Tomiyama's,
it takes E from the bubble, here the simulated one.
"""

from __future__ import annotations

import math

G = 9.81


def eotvos(d, rho_l, rho_g, sigma, g=G):
    return g * (rho_l - rho_g) * d * d / sigma


def morton(rho_l, rho_g, mu_l, sigma, g=G):
    return g * mu_l**4 * (rho_l - rho_g) / (rho_l**2 * sigma**3)


def tomiyama_drag(re, eo):
    """C_D of Tomiyama et al. (1998), pure system."""
    viscous = min(16.0 / re * (1.0 + 0.15 * re**0.687), 48.0 / re)
    return max(viscous, 8.0 / 3.0 * eo / (eo + 4.0))


EULER_GAMMA = 0.5772156649015329


def round_2d_bubble_velocity(d, rho_l, rho_g, mu_l, half_width=None, g=G):
    """Rise velocity of a round 2D bubble of diameter d at low Reynolds number (module
    docstring): unbounded by Oseen's drag (``half_width`` None, fixed-point iteration on
    U), or by Stokes drag midway between walls ``half_width`` from its axis."""
    a = 0.5 * d
    buoyancy = (rho_l - rho_g) * g * math.pi * a * a   # per unit length

    def velocity(denominator):
        return buoyancy * denominator / (4.0 * math.pi * mu_l)

    if half_width is not None:
        if not half_width > a:
            raise ValueError(f"half_width must exceed the radius {a:g} m, got {half_width!r}")
        return velocity(math.log(half_width / a) - 0.4157)
    v = velocity(1.0)
    for _ in range(500):
        denominator = 1.0 - EULER_GAMMA + math.log(8.0 * mu_l / (rho_l * v * d))
        if denominator <= 0.0:   # Re_d past 8 e^(1 - gamma) = 12: far outside Oseen's range
            return math.nan
        v_new = velocity(denominator)
        if abs(v_new - v) < 1e-12:
            break
        v = 0.5 * (v + v_new)
    return v


#: the round 2D bubble's theory holds where its own velocity gives a viscous flow (Re_d
#: below this) that keeps the bubble round (capillary number mu_l U / sigma below
#: ROUND_2D_CAPILLARY)
ROUND_2D_REYNOLDS, ROUND_2D_CAPILLARY = 10.0, 0.1


def round_2d_bubble_reference(d, rho_l, rho_g, mu_l, sigma, half_width, g=G):
    """{"oseen": U, "walls": U} of :func:`round_2d_bubble_velocity`, or None where the
    premises fail by the Oseen velocity: Re_d >= ROUND_2D_REYNOLDS or mu_l U / sigma >=
    ROUND_2D_CAPILLARY."""
    oseen = round_2d_bubble_velocity(d, rho_l, rho_g, mu_l, g=g)
    if not (rho_l * oseen * d / mu_l < ROUND_2D_REYNOLDS
            and mu_l * oseen / sigma < ROUND_2D_CAPILLARY):   # False for nan too
        return None
    return {"oseen": oseen,
            "walls": round_2d_bubble_velocity(d, rho_l, rho_g, mu_l, half_width, g)}


def cap_2d_bubble_velocity(nose_radius, rho_l, rho_g, mu_l, g=G):
    """{"inviscid": U, "viscous": U} of a 2D cap bubble whose nose has the radius of
    curvature ``nose_radius`` (module docstring): sqrt(g' R) / 2, and the root of the
    viscous-potential-flow quadratic."""
    if not nose_radius > 0.0:
        raise ValueError(f"nose_radius must be > 0 m, got {nose_radius!r}")
    reduced_g = g * (rho_l - rho_g) / rho_l
    half = 0.5 * mu_l / (rho_l * nose_radius)   # half the quadratic's linear coefficient
    return {"inviscid": 0.5 * math.sqrt(reduced_g * nose_radius),
            "viscous": math.sqrt(half * half + 0.25 * reduced_g * nose_radius) - half}


def tomiyama_2002_velocity(d, aspect, rho_l, rho_g, sigma, g=G):
    """Tomiyama et al. (2002): the 3D ellipsoidal bubble's V from its aspect ratio E < 1."""
    if not 0.0 < aspect < 1.0:
        raise ValueError(f"aspect must be in (0, 1), got {aspect!r}")
    e = math.sqrt(1.0 - aspect * aspect)
    f = (math.asin(e) - aspect * e) / (e * e)
    return f * math.sqrt(8.0 * sigma * aspect ** (4.0 / 3.0) / (rho_l * d)
                         + (rho_l - rho_g) * g * d * aspect ** (2.0 / 3.0)
                         / (2.0 * rho_l * e * e))


def ellipse_2d_velocity(d, aspect, rho_l, rho_g, sigma, g=G):
    """The 2D counterpart of Tomiyama et al. (2002), an elliptic cylinder of aspect ratio
    E <= 1 whose area is that of the circle of diameter d (module docstring)."""
    if not 0.0 < aspect <= 1.0:
        raise ValueError(f"aspect must be in (0, 1], got {aspect!r}")
    return math.sqrt((rho_l - rho_g) * g * d * math.sqrt(aspect) / (2.0 * rho_l)
                     + 6.0 * sigma * aspect ** 1.5 * (1.0 - aspect * aspect) / (rho_l * d)
                     ) / (1.0 + aspect)


def ellipse_potential_flow(points, a, b, rise_velocity):
    """The liquid's velocity (n, 2) at ``points`` (relative to the centre of an elliptic
    cylinder of semi-axes a across and b along the rise) in the cylinder's frame, in
    potential flow: at rest far away in the lab, so -U along the rise there. The circle
    |zeta| = R = (a + b) / 2 maps onto the ellipse by z = zeta + m^2 / zeta, m^2 = (a^2 -
    b^2) / 4; past the circle the complex potential is -i V (zeta - R^2 / zeta), V = -U."""
    import numpy as np

    z = np.asarray(points, dtype=float) @ np.array([1.0, 1.0j])
    m2 = 0.25 * (a * a - b * b)
    root = np.sqrt(z * z - 4.0 * m2)
    zeta = 0.5 * (z + root), 0.5 * (z - root)
    zeta = np.where(np.abs(zeta[0]) >= np.abs(zeta[1]), *zeta)   # the root outside the circle
    r2 = (0.5 * (a + b)) ** 2
    conjugate = 1.0j * rise_velocity * (1.0 + r2 / zeta**2) / (1.0 - m2 / zeta**2)   # u - i v
    return np.stack([conjugate.real, -conjugate.imag], axis=-1)


def terminal_velocity(d, rho_l, rho_g, mu_l, sigma, g=G):
    """V with C_D(Re(V)) from the force balance, by fixed-point iteration on V."""
    eo = eotvos(d, rho_l, rho_g, sigma, g)
    v = 0.1
    for _ in range(500):
        re = rho_l * v * d / mu_l
        v_new = math.sqrt(4.0 * g * (rho_l - rho_g) * d / (3.0 * rho_l * tomiyama_drag(re, eo)))
        if abs(v_new - v) < 1e-12:
            break
        v = 0.5 * (v + v_new)
    return v
