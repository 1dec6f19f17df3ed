"""Disk cavitator force (spec section 4, paper eq. 15-21)."""

import casadi as ca


def disk_normal(delta_n):
    """Disk normal n1 in body components for a cavitator tilted by delta_N about b2."""
    return ca.vertcat(ca.cos(delta_n), 0, -ca.sin(delta_n))


def cavitator_force(v_n, delta_n, rho, area, cd):
    """Force on the disk, normal to it: s_N = -1/2 rho A_N C_D(0) |v_N| (v_N . n1) n1.

    This equals lift L_N = q_inf A C_D sin(a) cos(a) plus drag D_N = q_inf A C_D cos^2(a) of
    the paper (q_inf = rho |v_N|^2 / 2, the dynamic pressure; not the pitch rate q), written
    without the cavitator triad's n2, which is singular at zero incidence.
    """
    n1 = disk_normal(delta_n)
    speed = ca.sqrt(ca.sumsqr(v_n) + 1e-12)
    return -0.5 * rho * area * cd * speed * ca.dot(v_n, n1) * n1


def cavitator_incidence(v_n, delta_n):
    """Angle alpha_N between the disk normal and the incoming velocity (rad, >= 0)."""
    n1 = disk_normal(delta_n)
    return ca.atan2(ca.norm_2(ca.cross(v_n, n1)), ca.dot(v_n, n1))
