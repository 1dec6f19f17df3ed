"""Smooth switches for the optimizer.

IPOPT needs twice-differentiable functions; a plain ``max(x, 0)`` at the fin-immersion limits or
at the onset of planing stalls it. These ramps are C2 and, unlike a softplus, *exactly* zero
(or exactly the identity) outside a band of half-width ``width`` around the switch, so forces
vanish exactly far from contact, as the spec requires.
"""

import casadi as ca


def smooth_ramp(x, width):
    """C2 approximation of max(x, 0): 0 for x <= -width, x for x >= width.

    Inside the band the quartic (x + w)^3 (3w - x) / (16 w^3) matches value, slope and
    curvature of both sides at x = -w and x = +w.
    """
    w = width
    inner = (x + w) ** 3 * (3 * w - x) / (16 * w**3)
    return ca.if_else(x <= -w, 0, ca.if_else(x >= w, x, inner))


def smooth_clamp(x, lower, upper, width):
    """C2 approximation of min(max(x, lower), upper) built from two ramps."""
    return lower + smooth_ramp(x - lower, width) - smooth_ramp(x - upper, width)


def safe_norm(v, eps=1e-12):
    """Euclidean norm with a finite derivative at v = 0."""
    return ca.sqrt(ca.sumsqr(v) + eps**2)
