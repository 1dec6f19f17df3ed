"""Munzer-Reichardt cavity shape with Garabedian size (spec section 3, paper eq. 12-14).

The cavity is a quasi-steady ellipsoid-like body of revolution about the axis t = -v_N/|v_N|,
starting at the cavitator centre C. No memory, gravity or turning distortion (as in the paper).
"""

import functools

import casadi as ca

SHAPE_EXPONENT = 2.4  # Munzer-Reichardt: d_c = d_max [1 - (2 xi / l_c - 1)^2]^(1/2.4)


def cavitator_drag_coefficient(sigma, cd0):
    """Disk drag coefficient at zero incidence, C_D(0) = C_D0 (1 + sigma)."""
    return cd0 * (1 + sigma)


def cavity_max_diameter(cavitator_diameter, sigma, cd0):
    """d_max = d_N sqrt(C_D(0) / sigma)."""
    return cavitator_diameter * ca.sqrt(cavitator_drag_coefficient(sigma, cd0) / sigma)


def cavity_length(cavitator_diameter, sigma, cd0):
    """l_c = d_N sqrt(C_D(0) ln(1 / sigma)) / sigma."""
    cd = cavitator_drag_coefficient(sigma, cd0)
    return cavitator_diameter * ca.sqrt(cd * ca.log(1 / sigma)) / sigma


def cavity_diameter(xi, d_max, length):
    """Cavity diameter at distance xi behind the cavitator along the cavity axis (0 outside).

    The floor 1e-12 under the bracket keeps the derivative finite at the closure points; the
    vehicle never comes near them (the body ends at ~60 % of the cavity length).
    """
    half = length / 2
    bracket = 1 - ((xi - half) / half) ** 2
    return d_max * ca.fmax(bracket, 1e-12) ** (1 / SHAPE_EXPONENT)


# ----------------------------------------------------------------------------- buoyancy
# A section of the cavity rises once it is formed (issue 31; docs/cavity-physics.md, section
# 5). Logvinovich's impulse estimate: the water around a section of area S(t) carries the
# added mass rho S per unit length, and the buoyancy rho g S of that length drives it, so
#     d/dt (rho S w) = rho g S   ->   w(t) = g (integral_0^t S dt') / S(t)
# and the rise is h(tau) = integral_0^tau w dt. With the Munzer-Reichardt section, whose area
# at xi = V t behind the cavitator is S_max f(xi / l_c), f(u) = [4 u (1 - u)]^(2 / 2.4):
#     h = g tau^2 / 2 * R(u),   R(u) = G(u) / (u^2 / 2),   G(u) = int_0^u (int_0^v f) / f(v) dv,
# u = V tau / l_c the section's place in the cavity. R(0) = 6 / 11: a growing section rises
# more slowly than a free body (g tau^2 / 2); R grows along the cavity and passes 1 near
# u = 0.93, where the shrinking section keeps the impulse it gathered (the vehicle's stations
# sit at u = 0.55-0.65 at sigma = 0.02).
RISE_MAX_U = 0.95  # beyond, the section is near the closure, where the shape law fails
_RISE_DEGREE = 8


def _rise_factor_table(n=20001):
    """(u, R(u)) on [0, RISE_MAX_U] by cumulative trapezoids on a grid graded towards u = 0,
    where f has an infinite slope (both ends of f are integrable singularities of 1 / f)."""
    import numpy as np

    u = RISE_MAX_U * np.linspace(0.0, 1.0, n) ** 3
    f = (4 * u * (1 - u)) ** (2 / SHAPE_EXPONENT)
    du = np.diff(u)
    area = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * du)])
    q = np.zeros_like(u)
    q[1:] = area[1:] / f[1:]  # -> 6 u / 11 at u -> 0
    g = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * du)])
    r = np.empty_like(u)
    r[1:] = g[1:] / (u[1:] ** 2 / 2)
    r[0] = 6 / 11  # the small-u limit: G -> 3 u^2 / 11
    return u, r


@functools.lru_cache(maxsize=1)
def _rise_coefficients():
    """R's polynomial in u, fitted once on first use (a delayed or quasi-steady model with
    buoyancy)."""
    import numpy as np

    u, r = _rise_factor_table()
    return tuple(np.polynomial.polynomial.polyfit(u, r, _RISE_DEGREE))


def rise_factor(u):
    """R(u) of the impulse estimate (the comment above): a polynomial fit on [0, 0.95], within
    1e-3 of the double integral for u <= 0.9 (5e-3 at 0.95); ``u`` numbers or CasADi symbols,
    clipped into the range."""
    u = ca.fmin(ca.fmax(u, 0.0), RISE_MAX_U)
    out = 0.0
    for c in reversed(_rise_coefficients()):
        out = out * u + c
    return out


def buoyant_rise(age, speed, length, gravity):
    """Rise (m, inertial up) of the cavity's section formed ``age`` s ago by a cavitator at
    ``speed`` m/s, in a cavity of length ``length`` (Logvinovich's impulse estimate)."""
    return gravity * age**2 / 2 * rise_factor(speed * age / length)
