"""The cavitation number from depth, speed and cavity pressure; ventilation (issue 14).

Pure functions of numbers or CasADi symbols, SI units. docs/cavity-physics.md states the
equations with their sources and ranges.

    sigma   = (p_inf - p_c) / (rho V^2 / 2),   p_inf = p_atm + rho g depth
    sigma_v = (p_inf - p_v) / (rho V^2 / 2)    the vapour cavity: no gas, p_c = p_v

Ventilation raises p_c above p_v and so lowers sigma below sigma_v; no gas flow can make sigma
larger than sigma_v. The gas that leaves a cavity closing on a re-entrant jet (high Froude
number) is, after Epshtein as given by Semenenko (2001, RTO-EN-010), a fraction gamma of the
flux through the largest section, in proportion to how far the cavity is from a vapour cavity:

    Q = gamma V S_max (sigma_v / sigma - 1),   S_max = pi/4 d_N^2 C_D(0) / sigma,
    C_D(0) = C_D0 (1 + sigma)

(Q: gas volume flow at cavity pressure, m^3/s). A cavity fed with Q in steady balance therefore
has the sigma that solves this relation for sigma: ``sigma_from_ventilation``, a closed form.
"""

import math

import casadi as ca


def ambient_pressure(depth, atmospheric, rho, g):
    """p_inf = p_atm + rho g depth (Pa; depth in m, positive down)."""
    return atmospheric + rho * g * depth


def dynamic_pressure(speed, rho):
    """rho V^2 / 2 (Pa)."""
    return 0.5 * rho * speed**2


def cavitation_number(p_ambient, p_cavity, speed, rho):
    """sigma = (p_inf - p_c) / (rho V^2 / 2)."""
    return (p_ambient - p_cavity) / dynamic_pressure(speed, rho)


def _leakage_factor(gamma, cd0):
    return gamma * math.pi / 4 * cd0


def ventilation_coefficient(sigma, sigma_v, cd0, gamma):
    """C_Q = Q / (V d_N^2) that holds a cavity at ``sigma`` (<= sigma_v): the leakage law."""
    return _leakage_factor(gamma, cd0) * (1 + sigma) / sigma * (sigma_v / sigma - 1)


def sigma_from_ventilation(c_q, sigma_v, cd0, gamma):
    """The sigma that a gas flow coefficient C_Q >= 0 holds: the root in (0, sigma_v] of
    (C_Q + k) sigma^2 + k (1 - sigma_v) sigma - k sigma_v = 0, k = gamma pi C_D0 / 4 (the
    leakage law times sigma^2). C_Q = 0 gives sigma_v; sigma falls as C_Q grows."""
    k = _leakage_factor(gamma, cd0)
    b = k * (1 - sigma_v)
    return (-b + ca.sqrt(b**2 + 4 * (c_q + k) * k * sigma_v)) / (2 * (c_q + k))
