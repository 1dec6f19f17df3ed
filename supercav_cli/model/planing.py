"""Afterbody planing on the cavity wall (spec section 6, paper eq. 29-40).

Hassan (2006) / Logvinovich planing force at the transom section I, plus a viscous part. The
onset at immersion h_p = 0 is smoothed by a C2 ramp of half-width ``width``, so the force is
exactly zero when the transom clears the wall by more than ``width``.
"""

import math

import casadi as ca

from supercav_cli.model.cavity import cavity_diameter
from supercav_cli.model.smooth import safe_norm, smooth_ramp


def contact_geometry(r_pi, r_pn, t, hull_radius, d_max, l_c, offset_smoothing=None):
    """alpha_p (angle between body axis and cavity axis) and transom immersion h_p.

    h_p > 0 means the transom section pokes through the cavity wall. The transom's offset
    from the cavity axis is a cone at zero, where a body flying aligned with its cavity sits.
    ``offset_smoothing`` None: the offset as the spec writes it, sqrt(|r_CI|^2 - xi^2),
    floored at 1e-7 m (a difference of two squares of 16 m^2; near zero its curvature
    reaches 1e7 /m). A number eps [m] (config planing.offset_smoothing): sqrt(|r_CI - xi
    t|^2 + eps^2) from the perpendicular vector, and cos(alpha_p) = -b1 . t / |t| without the
    cone of |b1 x t|; h_p moves by eps^2 / (2 offset). Measured on the delayed 10 deg
    intercept, which the spec's form stalls (docs/cavity-physics.md 3.1).
    """
    r_ci = r_pi - r_pn
    xi_i = ca.dot(r_ci, t)
    r_c = cavity_diameter(xi_i, d_max, l_c) / 2
    b1 = ca.DM([1.0, 0.0, 0.0])
    alpha_p = ca.atan2(safe_norm(ca.cross(b1, t)), -ca.dot(b1, t))
    if offset_smoothing is None:
        offset = ca.sqrt(ca.fmax(ca.sumsqr(r_ci) - xi_i**2, 0) + 1e-14)
        cos_a = ca.cos(alpha_p)
    else:
        offset = safe_norm(r_ci - xi_i * t, offset_smoothing)
        cos_a = -ca.dot(b1, t) / safe_norm(t)
    h_p = hull_radius - (r_c - offset) * cos_a
    return alpha_p, h_p, r_c


def critical_contact_angle(length_ni, hull_radius, d_max, l_c):
    """alpha_p at which the transom touches the wall for a body pivoting about the cavitator.

    Numbers only (no CasADi): the body axis through the cavitator at angle alpha to the cavity
    axis puts the transom centre at xi = L cos(alpha), offset b = L sin(alpha); contact when
    R = (r_c(xi) - b) cos(alpha). Solved by bisection; h_p grows monotonically with alpha here.
    """

    def h_p(alpha):
        xi = length_ni * math.cos(alpha)
        bracket = max(1 - ((xi - l_c / 2) / (l_c / 2)) ** 2, 1e-12)
        r_c = d_max * bracket ** (1 / 2.4) / 2
        return hull_radius - (r_c - length_ni * math.sin(alpha)) * math.cos(alpha)

    lo, hi = 0.0, math.pi / 4
    if h_p(lo) >= 0:
        return 0.0  # already touching when aligned: the cavity is too narrow for the body
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if h_p(mid) < 0:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def planing_force(v_p, omega, t, r_pi, r_pn, hull_radius, d_max, l_c, rho, nu, width,
                  max_wetted_length, viscous=True, offset_smoothing=None):
    """Planing force (body components) and moment about the CG, with alpha_p and h_p."""
    alpha_p, h_p, r_c = contact_geometry(r_pi, r_pn, t, hull_radius, d_max, l_c,
                                         offset_smoothing)
    h = smooth_ramp(h_p, width)
    delta = r_c - hull_radius

    b1 = ca.DM([1.0, 0.0, 0.0])
    i2 = ca.cross(b1, t) / safe_norm(ca.cross(b1, t), 1e-9)
    i3 = ca.cross(b1, i2)
    v_i = v_p + ca.cross(omega, r_pi)
    u_i, w_i = ca.dot(v_i, b1), ca.dot(v_i, i3)
    # V_e^2 sin(a_e) cos(a_e) = u_I w_I and V_e^2 cos^2(a_e) = u_I^2: no atan needed
    shape = (hull_radius + h) / (hull_radius + 2 * h)
    k = rho * math.pi * r_c**2
    s_p = -k * u_i * w_i * shape * (1 - (delta / (delta + h)) ** 2) * i3
    m_p = k * u_i**2 * shape * (h**2 / (delta + h)) * i2

    force, moment_i = s_p, m_p
    if viscous:
        sin_a = ca.sin(alpha_p)
        # wetted length: depth over slope, saturating at max_wetted_length when aligned
        l_p = h / ca.sqrt(sin_a**2 + (h / max_wetted_length) ** 2 + 1e-30)
        area = l_p * ca.sqrt(2 * hull_radius * h + 1e-30)  # triangle of base 2 sqrt(2Rh)
        area_moment = area * l_p / 3  # about the transom: centroid at l_p / 3
        reynolds = ca.fabs(u_i) * (l_p + 1e-3) / nu
        c_dp = 0.031 / reynolds ** (1 / 7)
        force = force - 0.5 * rho * u_i**2 * c_dp * area * b1
        moment_i = moment_i - 0.5 * rho * u_i**2 * c_dp * area_moment * i2
    moment = moment_i + ca.cross(r_pi, force)
    return force, moment, alpha_p, h_p
