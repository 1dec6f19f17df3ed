"""The tracking error of a vehicle state against a reference state (the plan).

    x = (dv, dw, dr, dtheta):  dv = v - v_ref, dw = w - w_ref (body components),
                               dr = r - r_ref (inertial), dtheta = 2 vec(q_ref* (x) q)

The attitude error is the rotation vector of the body-frame relative rotation (to first
order), three parameters where the quaternion has four with a norm constraint, so that the
linearized error dynamics are regular. ``compose`` is the inverse map: the state whose error
against ``y_ref`` is ``x`` (exact for any |dtheta| < 2).
"""

import casadi as ca

from supercav_cli.model.states import STATE

N_ERROR = 12
VEL, RATE, POS, ATT = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)
# the error's components by name, for files and weights
ERROR_NAMES = ("du", "dv", "dw", "dp", "dq", "dr", "dx", "dy", "dz",
               "dtheta_1", "dtheta_2", "dtheta_3")


def quaternion_product(a, b):
    """Hamilton product a (x) b (the convention of model/rotation.quaternion_rate)."""
    a0, av, b0, bv = a[0], a[1:4], b[0], b[1:4]
    return ca.vertcat(a0 * b0 - ca.dot(av, bv), a0 * bv + b0 * av + ca.cross(av, bv))


def conjugate(q):
    return ca.vertcat(q[0], -q[1:4])


def error(y, y_ref):
    """The 12-vector error of state ``y`` against ``y_ref`` (CasADi expressions)."""
    vel, rate, pos, att = STATE.slices("velocity", "rate", "position", "attitude")
    dq = quaternion_product(conjugate(y_ref[att]), y[att])
    # the shorter of the two rotations q and -q describe
    sign = ca.if_else(dq[0] >= 0, 1, -1)
    return ca.vertcat(y[vel] - y_ref[vel], y[rate] - y_ref[rate], y[pos] - y_ref[pos],
                      2 * sign * dq[1:4])


def compose(x, y_ref):
    """The state whose error against ``y_ref`` is ``x``."""
    vel, rate, pos, att = STATE.slices("velocity", "rate", "position", "attitude")
    half = x[ATT] / 2
    dq = ca.vertcat(ca.sqrt(1 - ca.sumsqr(half)), half)
    q = quaternion_product(y_ref[att], dq)
    out = [None] * len(STATE)
    parts = [(vel, y_ref[vel] + x[VEL]), (rate, y_ref[rate] + x[RATE]),
             (pos, y_ref[pos] + x[POS]), (att, q)]
    for sl, value in parts:
        for k, i in enumerate(range(sl.start, sl.stop)):
            out[i] = value[k]
    return ca.vertcat(*out)


def error_dynamics(dynamics):
    """The function (x, u, y_ref, u_ref) -> x' of the error dynamics: the state y =
    compose(x, y_ref) flies with u, the reference y_ref with u_ref, both under ``dynamics``
    (y, u) -> y'. Exact (no linearization); its Jacobians at x = 0, u = u_ref are the
    tracker's A and B."""
    ny, nu = dynamics.size1_in(0), dynamics.size1_in(1)
    x, u = ca.SX.sym("x", N_ERROR), ca.SX.sym("u", nu)
    y_ref, u_ref = ca.SX.sym("y_ref", ny), ca.SX.sym("u_ref", nu)
    y = ca.SX.sym("y", ny)
    e = error(y, y_ref)
    # x' = de/dy y' + de/dy_ref y_ref'
    rate = ca.jtimes(e, y, dynamics(y, u)) + ca.jtimes(e, y_ref, dynamics(y_ref, u_ref))
    rate = ca.substitute(rate, y, compose(x, y_ref))
    return ca.Function("error_dynamics", [x, u, y_ref, u_ref], [rate],
                       ["x", "u", "y_ref", "u_ref"], ["xdot"])
