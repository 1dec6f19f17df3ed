"""Munzer-Reichardt cavity shape with Garabedian size (spec section 3, paper eq. 12-14).

The cavity is a quasi-steady ellipsoid-like body of revolution about the axis t = -v_N/|v_N|,
starting at the cavitator centre C. No memory, gravity or turning distortion (as in the paper).
"""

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
