"""The parts every maneuver family builds its optimal control problem from (the families
themselves are the modules of supercav_cli/families/).

A family's builder returns a ``Maneuver``: the OCP, a function that sets the family's
parameter (depth, heading, ...) on it, one that turns a solution for one parameter value into
a guess for another, and a first guess (the end condition a flight of the plan must meet is
the family's: families/base.py ``Family.end_condition``).
Errors that point at the maneuver file are ProblemErrors with the key path.
"""

from dataclasses import dataclass
from typing import Callable

import casadi as ca
import numpy as np

from supercav_cli.model.rotation import rotate
from supercav_cli.model.states import STATE
from supercav_cli.problem.errors import ProblemError
from supercav_cli.problem.ocp import Constraint, EventConstraint, Memory, OptimalControlProblem
from supercav_cli.problem.quantities import VENTILATED, quantity_function, quantity_names
from supercav_cli.problem.trajectory import Trajectory

VEL, RATE, POS, ATT = STATE.slices("velocity", "rate", "position", "attitude")


@dataclass
class Maneuver:
    ocp: OptimalControlProblem
    set_parameter: Callable  # value -> None, edits ocp in place
    adapt_guess: Callable  # (trajectory, from_value, to_value) -> Trajectory, or a list of
    # them: each is solved and the best converged optimum kept
    first_guess: Callable = None  # (nodes, value) -> Trajectory: a start with no solution yet
    # final -> None: set the problem up for the continuation steps (False) or for the plan
    # that is flown (True), e.g. the intercept's smaller planning sphere
    set_stage: Callable = None


def _controls_for(model, mcfg):
    """Control bounds and rates: vehicle actuators, overridden by the maneuver's."""
    lo, hi, rate = (np.array(a, float) for a in (model.control_lower, model.control_upper,
                                                 model.control_rate))
    for name, act in mcfg.actuators.items():
        if name not in model.control_names:
            raise ProblemError(("actuators", name), f"unknown control (known: "
                               f"{', '.join(model.control_names)})")
        i = model.control_index(name)
        lo[i], hi[i], r = act.si()
        rate[i] = np.inf if r is None else r
    return lo, hi, rate


def node_trajectory(t_final, nodes, states, controls):
    """A guess on the nodes: states there, one control value per interval."""
    nodes = np.asarray(nodes, float)
    return Trajectory(t_final, nodes, states, "constant", nodes[:-1], controls)


def _trim_guess(model, trim, nodes, t_final, n):
    """Constant trim states flying straight ahead; controls at trim."""
    times = nodes * t_final
    states = np.tile(trim.state, (n + 1, 1))
    v_inertial = np.array([trim.speed * np.cos(trim.yaw), trim.speed * np.sin(trim.yaw)])
    states[:, STATE.index("x")] = times * v_inertial[0]
    states[:, STATE.index("y")] = times * v_inertial[1]
    return node_trajectory(t_final, nodes, states, np.tile(trim.controls, (n, 1)))


def _quaternion_product(a, b):
    """Hamilton products of quaternion rows (N, 4)."""
    a0, av, b0, bv = a[:, :1], a[:, 1:], b[:, :1], b[:, 1:]
    return np.hstack([a0 * b0 - np.sum(av * bv, axis=1, keepdims=True),
                      a0 * bv + b0 * av + np.cross(av, bv)])


def _quaternions_321(psi, theta, phi):
    """numpy twin of rotation.quaternion_from_euler_321 for arrays of angles: (N, 4)."""
    cy, sy, cp, sp = np.cos(psi / 2), np.sin(psi / 2), np.cos(theta / 2), np.sin(theta / 2)
    cr, sr = np.cos(phi / 2), np.sin(phi / 2)
    return np.column_stack([cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                            cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy])


def attitude_path_guess(trim, nodes, t_final, d_psi=0.0, d_theta=0.0, phi=0.0):
    """A kinematically consistent first guess: the trim body velocities flown along an
    attitude history (3-2-1 angles added to the trim's, arrays over the nodes).

    Positions integrate R(q) v_body (trapezoidal) and the body rates come from the quaternion
    history (omega = 2 vec(q* q')), so only the forces are off: IPOPT starts from a
    trajectory that flies, not from the trim's straight line (measured: the 5 m dive took 671
    iterations from the straight line, 47 from this guess)."""
    nodes = np.asarray(nodes, float)
    times = nodes * t_final
    n1 = len(nodes)
    psi = trim.yaw + np.broadcast_to(d_psi, (n1,))
    theta = trim.pitch + np.broadcast_to(d_theta, (n1,))
    phi = trim.roll + np.broadcast_to(phi, (n1,))
    q = _quaternions_321(psi, theta, phi)
    q_dot = np.gradient(q, times, axis=0)
    conj = q * np.array([1.0, -1.0, -1.0, -1.0])
    omega = 2 * _quaternion_product(conj, q_dot)[:, 1:]
    v_inertial = rotate(q, trim.state[VEL])
    position = np.vstack([np.zeros(3), np.cumsum(0.5 * (v_inertial[1:] + v_inertial[:-1])
                                                 * np.diff(times)[:, None], axis=0)])
    states = np.tile(trim.state, (n1, 1))
    states[:, RATE], states[:, POS], states[:, ATT] = omega, position + trim.state[POS], q
    return node_trajectory(t_final, nodes, states, np.tile(trim.controls, (n1 - 1, 1)))


def bump(nodes):
    """0 at both ends, 1 in the middle, zero slope at the ends: a pitch-down-pitch-up
    history."""
    return np.sin(np.pi * np.asarray(nodes)) ** 2


def smoothstep(nodes):
    """0 to 1 with zero slope at both ends."""
    s = np.clip(np.asarray(nodes, float), 0.0, 1.0)
    return s * s * (3 - 2 * s)


# Bank of the first-guess turns: the optimal turns bank to 76-90 deg (measured, issue 4);
# negative phi tilts b3 (the elevators' lift) towards +e2, the inside of a left turn.
GUESS_BANK = np.radians(-80.0)


def turn_duration_guess(heading_deg):
    """Loosely fitted to the measured turn family: 0.77 s at 10 deg, 6.3 s at 180 deg."""
    return 0.45 + 0.033 * abs(heading_deg)


def turn_guess(trim, nodes, t_final, heading_deg, turn_fraction=1.0):
    """A banked turn by heading_deg (left for positive) over the first turn_fraction of the
    maneuver, then straight flight."""
    s = np.asarray(nodes, float) / turn_fraction
    bank = GUESS_BANK * np.clip(abs(heading_deg) / 30.0, 0.0, 1.0) * np.sign(heading_deg)
    return attitude_path_guess(trim, nodes, t_final,
                               d_psi=np.radians(heading_deg) * smoothstep(s),
                               phi=bank * bump(np.clip(s, 0.0, 1.0)))


def _constraints(model, mcfg):
    """Path, event, integral and extra terminal constraints declared in the YAML file."""
    known = quantity_names(model)
    y, u = ca.MX.sym("y", model.n_states), ca.MX.sym("u", model.n_controls)
    t, p = ca.MX.sym("T"), ca.MX.sym("p", 0)
    out = {"path": [], "events": [], "integrals": [], "terminal": []}
    for section in out:
        for k, b in enumerate(getattr(mcfg, section)):
            if b.quantity in VENTILATED and b.quantity not in known:
                raise ProblemError((section, k, "quantity"), f"'{b.quantity}' needs a "
                                   f"ventilated cavity (the model config's environment."
                                   f"cavitation.cavity_pressure: ventilated, e.g. -c "
                                   f"ventilated.yaml)")
            if b.quantity not in known:
                raise ProblemError((section, k, "quantity"), f"unknown quantity "
                                   f"'{b.quantity}' (known: {', '.join(known)})")
            fq = quantity_function(model, b.quantity)
            lo, hi = (np.array([v]) for v in b.si())
            name = f"{section}_{b.quantity}_{k}"  # a valid CasADi name, e.g. path_depth_0
            if section == "events":
                fn = ca.Function(name, [y, p], [fq(y, ca.DM.zeros(model.n_controls))])
                out[section].append(EventConstraint(name, fn, lo, hi, s=b.s))
            elif section == "terminal":
                fn = ca.Function(name, [y, u, t, p], [fq(y, u)])
                out[section].append(Constraint(name, fn, lo, hi))
            else:
                fn = ca.Function(name, [y, u, p], [fq(y, u)])
                out[section].append(Constraint(name, fn, lo, hi))
    if model.cavitation is not None:  # sigma where the vehicle supercavitates, the laws hold
        c = model.cavitation
        fn = ca.Function("supercavitating", [y, u, p], [model.sigma_function(y, u)])
        out["path"].append(Constraint("supercavitating", fn, np.array([c.sigma_min]),
                                      np.array([c.sigma_max])))
    nc = mcfg.no_contact
    if nc.enabled:
        quantity = "h_p" if nc.kind == "clearance" else "alpha_p"
        limit = -nc.margin if nc.kind == "clearance" else \
            model.alpha_p_critical - np.radians(nc.margin_deg)
        fq = quantity_function(model, quantity)
        fn = ca.Function("no_contact", [y, u, p], [fq(y, u)])
        out["path"].append(Constraint("no_contact", fn, np.array([-np.inf]), np.array([limit])))
    return out


def _memory(model, control_before, mcfg):
    """The delayed cavity's dynamics and no-contact function for the OCP, or None."""
    mem = model.memory
    if mem is None:
        return None
    path = {}
    if mcfg.no_contact.enabled:
        y, u = ca.MX.sym("y", model.n_states), ca.MX.sym("u", model.n_controls)
        hist = [ca.MX.sym(f"m{k}", len(mem.scale)) for k in range(len(mem.stations))]
        alpha_p, h_p = mem.contact(y, u, *hist)
        value = h_p if mcfg.no_contact.kind == "clearance" else alpha_p
        path["no_contact"] = ca.Function("no_contact_memory", [y, u, *hist, ca.MX.sym("p", 0)],
                                         [value])
    return Memory(mem.dynamics, mem.delays, mem.quantities, mem.scale,
                  np.array(control_before, float), path)


def base_problem(model, trim, mcfg):
    """The parts every family shares: trim start, bounds, cost, declared constraints."""
    lo, hi, rate = _controls_for(model, mcfg)
    ny = model.n_states
    control_before = np.array(trim.controls, float)
    rate_weights = np.ones(model.n_controls)
    for name, value in mcfg.fixed_controls.items():
        if name not in model.control_names:
            raise ProblemError(("fixed_controls", name), f"unknown control (known: "
                               f"{', '.join(model.control_names)})")
        i = model.control_index(name)
        if not lo[i] <= value <= hi[i]:
            raise ProblemError(("fixed_controls", name), f"{value:g} is outside the "
                               f"bounds [{lo[i]:g}, {hi[i]:g}]")
        lo[i] = hi[i] = value
        rate[i] = np.inf  # a held control has no rate; nor does it enter the rate cost
        rate_weights[i] = 0.0
        control_before[i] = value
    state_lower, state_upper = np.full(ny, -np.inf), np.full(ny, np.inf)
    for name, (a, b) in mcfg.state_bounds.items():
        if name not in model.state_names:
            raise ProblemError(("state_bounds", name), f"unknown state (known: "
                               f"{', '.join(model.state_names)})")
        i = model.state_names.index(name)
        state_lower[i], state_upper[i] = a, b
    if model.cavitation is not None:  # sigma follows depth: the surface is in the model, and
        z = STATE.index("z")  # the plan keeps min_submergence of water above the CG
        state_upper[z] = min(state_upper[z], model.cavitation.highest_z)
    for i, name in enumerate(model.state_names):
        if not state_lower[i] <= trim.state[i] <= state_upper[i]:
            raise ProblemError(("state_bounds", name), f"the initial trim value "
                               f"{trim.state[i]:g} lies outside [{state_lower[i]:g}, "
                               f"{state_upper[i]:g}]")
    for i, name in enumerate(model.control_names):
        if not lo[i] <= trim.controls[i] <= hi[i] and name not in mcfg.fixed_controls:
            raise ProblemError(("actuators", name), f"the trim value "
                               f"{trim.controls[i]:g} lies outside [{lo[i]:g}, {hi[i]:g}]")
    cons = _constraints(model, mcfg)
    # the last interval returns to trim, except for held controls and the gas flow (a new
    # depth or speed needs another flow to hold the cavity)
    free_at_end = rate_weights == 0
    running_cost = None
    if "ventilation" in model.control_names:
        i = model.control_index("ventilation")
        free_at_end[i] = True
        yy, uu = ca.MX.sym("y", ny), ca.MX.sym("u", model.n_controls)
        running_cost = ca.Function("ventilation_cost", [yy, uu, ca.MX.sym("p", 0)],
                                   [uu[i] / hi[i]])
    term_lo = np.where(free_at_end, lo, trim.controls)
    term_hi = np.where(free_at_end, hi, trim.controls)
    ocp = OptimalControlProblem(
        dynamics=model.dynamics,
        state_names=model.state_names,
        control_names=model.control_names,
        state_scale=np.array(STATE.scales),
        control_scale=model.control_scales(),
        control_lower=lo, control_upper=hi, control_rate=rate,
        initial_lower=trim.state.copy(), initial_upper=trim.state.copy(),
        terminal_lower=np.full(ny, -np.inf), terminal_upper=np.full(ny, np.inf),
        final_time=(mcfg.final_time.min, mcfg.final_time.max),
        state_lower=state_lower, state_upper=state_upper,
        control_before=control_before,
        terminal_control_lower=term_lo, terminal_control_upper=term_hi,
        time_weight=mcfg.cost.time_weight, rate_weight=mcfg.cost.rate_weight,
        rate_weights=rate_weights,
        running_cost=running_cost, running_weight=mcfg.cost.ventilation_weight,
        memory=_memory(model, control_before, mcfg),
        **cons,
    )
    problems = ocp.check()
    if problems:
        raise ProblemError((), f"contradictory bounds: {problems[0]}")
    return ocp


def trim_guess(model, trim, nodes, t_final):
    return _trim_guess(model, trim, np.asarray(nodes), t_final, len(nodes) - 1)
