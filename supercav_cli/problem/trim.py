"""Level steady flight (trim) as a small NLP, spec section 8 (solved by solve/trim.py).

Unknowns: pitch theta, roll phi and all controls; equations: the six body accelerations
vanish with zero body rates and the inertial velocity horizontal at the given speed and yaw
(the direction of flight). That leaves one degree of freedom (essentially pitch); the
configured extra condition picks one trim (see configs/default.yaml).
"""

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.model.rotation import quaternion_from_euler_321, rotation_matrix
from supercav_cli.model.states import STATE

# Accelerations below this (m/s^2, rad/s^2) count as equilibrium; IPOPT reaches ~1e-10.
EQUILIBRIUM_TOLERANCE = 1e-6
# the accelerations a trim sets to zero: body velocities and rates (u .. r)
VELOCITY_AND_RATES = slice(STATE.slices("velocity").start, STATE.slices("rate").stop)


def planing(result):
    """Does the trim ride on the cavity wall (the transom immersed, a planing force)?"""
    return result.transom_immersion > 0.0


class TrimNotFound(Exception):
    """No trim exists (or IPOPT could not find one) for the requested condition; ``status``
    and ``iterations`` are IPOPT's."""

    def __init__(self, message, status=None, iterations=None):
        super().__init__(message)
        self.status, self.iterations = status, iterations


@dataclass
class TrimResult:
    speed: float
    yaw: float  # rad, 3-2-1 psi: the direction of flight (0: along e1)
    state: np.ndarray  # the 13 states
    controls: np.ndarray
    pitch: float  # rad, 3-2-1 theta (positive nose down, e3 up)
    roll: float
    residual_force: float  # N, largest |component| of the net force
    residual_moment: float  # N m, largest |component| of the net moment about the CG
    status: str
    iterations: int
    wall_time: float
    success: bool
    residual_accel: float = float('nan')  # largest |acceleration| (m/s^2, rad/s^2)
    transom_immersion: float = float('nan')  # m, h_p: > 0 the transom is in the cavity wall


def level_state(speed, yaw, pitch, roll):
    """State vector for level flight: zero rates, inertial velocity speed * (cos psi, sin psi, 0)."""
    q4 = quaternion_from_euler_321(yaw, pitch, roll)
    v_inertial = ca.vertcat(speed * ca.cos(yaw), speed * ca.sin(yaw), 0)
    v_body = rotation_matrix(q4).T @ v_inertial
    return ca.vertcat(v_body, ca.DM.zeros(6), q4)


@dataclass
class TrimProblem:
    """The trim NLP: decision z = [theta, phi, controls / scale]."""

    nlp: dict  # {x, f, g}
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: list
    ubg: list
    x0: np.ndarray
    scale: np.ndarray  # control scales

    def decode(self, z):
        """(theta, phi, controls) of a decision vector."""
        return z[0], z[1], z[2:] * self.scale


def trim_problem(model, speed, yaw=0.0, extra_condition="least_deflection", max_pitch=None,
                 no_contact=False):
    """``no_contact``: the transom kept off the cavity wall (h_p <= 0) as a constraint; used
    only to search again when the free trim NLP has found a planing trim (solve/trim.py)."""
    max_pitch = max_pitch if max_pitch is not None else math.radians(15)
    nu = model.n_controls
    z = ca.MX.sym("z", 2 + nu)  # [theta, phi, controls / scale]
    scale = model.control_scales()
    theta, phi, u = z[0], z[1], z[2:] * ca.DM(scale)
    y = level_state(speed, yaw, theta, phi)
    accel = model.dynamics(y, u)[VELOCITY_AND_RATES]

    i_thrust = model.control_index("thrust")
    deflections = [i for i, name in enumerate(model.control_names)
                   if name not in ("thrust", "ventilation")]
    effort = ca.sumsqr(z[2:][deflections])
    if extra_condition == "least_thrust":
        objective = z[2 + i_thrust] + 1e-6 * effort
    else:
        objective = effort
    g = accel
    lbg, ubg = [0.0] * 6, [0.0] * 6
    if extra_condition == "zero_pitch":
        g = ca.vertcat(g, theta)
        lbg, ubg = lbg + [0.0], ubg + [0.0]
    if no_contact:
        g = ca.vertcat(g, model.contact(y, u)[1])  # h_p, m
        lbg, ubg = lbg + [-np.inf], ubg + [0.0]
    lbx = np.concatenate([[-max_pitch, -math.pi / 4], model.control_lower / scale])
    ubx = np.concatenate([[max_pitch, math.pi / 4], model.control_upper / scale])
    if model.trim_ventilation is not None:  # the gas flow that holds the configured sigma
        i = 2 + model.control_index("ventilation")
        lbx[i] = ubx[i] = model.trim_ventilation / scale[i - 2]
    # guess: thrust balances the drag of the undeflected vehicle
    y0 = np.array(level_state(speed, yaw, 0.0, 0.0).full()).ravel()
    drag = -model.evaluate(y0, np.zeros(nu))["forces"][:, 0]
    drag = float(drag[np.arange(len(drag)) != model.component_names.index("thrust")].sum())
    x0 = np.clip(np.zeros(2 + nu), lbx, ubx)
    x0[2 + i_thrust] = np.clip(drag, model.control_lower[i_thrust],
                               model.control_upper[i_thrust]) / scale[i_thrust]
    return TrimProblem({"x": z, "f": objective, "g": g}, lbx, ubx, lbg, ubg, x0, scale)


def trim_result(model, problem, res, speed, yaw):
    """The TrimResult of the NLP's solution ``res`` (solve/ipopt.NlpResult); raises
    TrimNotFound when it is not an equilibrium."""
    theta_v, phi_v, controls = problem.decode(res.x)
    state = np.array(level_state(speed, yaw, theta_v, phi_v).full()).ravel()
    parts = model.evaluate(state, controls)
    force = parts["forces"].sum(axis=0)
    moment = parts["moments"].sum(axis=0)
    result = TrimResult(speed, yaw, state, controls, theta_v, phi_v,
                        float(np.abs(force).max()), float(np.abs(moment).max()), res.status,
                        res.iterations, res.wall_time, False)
    accel_v = np.abs(np.array(model.dynamics(state, controls).full()).ravel()
                     [VELOCITY_AND_RATES]).max()
    result.success = res.success and accel_v < EQUILIBRIUM_TOLERANCE
    result.residual_accel = float(accel_v)
    result.transom_immersion = float(parts["h_p"])
    if not result.success:
        raise TrimNotFound(
            f"no level trim at {speed:g} m/s within the actuator and pitch limits: IPOPT "
            f"{res.status} after {res.iterations} iterations, left force imbalance "
            f"{result.residual_force:.3g} N, moment imbalance {result.residual_moment:.3g} N m "
            f"(the cavitator and fins cannot carry the weight and balance the moments)",
            res.status, res.iterations)
    return result
