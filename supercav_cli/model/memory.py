"""The delayed cavity (Logvinovich's independence principle), evaluated along a trajectory.

Each cavity section expands about the point where the cavitator passed, from the conditions
it had then, independently of the later motion (Logvinovich 1969; the memory models of
Dzielski & Kurdila 2003 and Lin, Balachandran & Abed 2008 put the cavity centreline at the
transom on the cavitator's path one advection delay earlier). docs/cavity-physics.md states
the equations; this module is their numeric form:

- the section that holds a station P (the transom centre, a fin root) at time t is the one
  formed at the time s* < t when the cavitator passed P's plane: v_N(s*) . (P - r_N(s*)) = 0
  (the closest point of the cavitator's past path r_N(s), s <= t; bisection, then Newton);
- its centre is r_N(s*) (risen since by model/cavity.buoyant_rise with the cavity's buoyancy
  on), its axis the aft direction e = -v_N(s*) / |v_N(s*)|, its radius the
  Munzer-Reichardt radius at the equivalent distance xi = |v_N(s*)| (t - s*) (the section's
  age times its formation speed) for sigma at s* (option A of the research notes: the
  pressure history after formation is not followed);
- the transom's immersion h_p and angle alpha_p, and the fin immersions, are then the model's
  own functions (planing.contact_geometry, fins.fin_immersion) with a *virtual cavitator* at
  O = r_N(s*) - xi e on that axis: in steady straight flight O is the cavitator itself, so
  the delayed cavity equals the quasi-steady one exactly, for any sideslip.

Before the maneuver the history is the trimmed straight flight. This module evaluates a
trajectory (a plan or a flight) after the solve: the minimum transom clearance with the
delayed cavity is the figure the no-contact claim is checked against. The transcription does
not use it yet (docs/cavity-physics.md, 'What is not modelled').
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.model import cavity, fins, planing
from supercav_cli.model.rotation import rotation_matrices
from supercav_cli.model.states import STATE

VEL, RATE, POS, ATT = STATE.slices("velocity", "rate", "position", "attitude")


def body_point(states, r_body):
    """Inertial position and velocity (N, 3) of a body point (body components rel. CG)."""
    rot = rotation_matrices(states[:, ATT])
    r_body = np.asarray(r_body, float)
    v_body = states[:, VEL] + np.cross(states[:, RATE], r_body)
    return (states[:, POS] + np.einsum("nij,j->ni", rot, r_body),
            np.einsum("nij,nj->ni", rot, v_body))


def straight_history(state0, controls0):
    """The trimmed straight flight before t = 0 as a history: (times) -> (states, controls)
    with the position moved back along the inertial velocity."""
    rot = rotation_matrices(state0[None, ATT])[0]
    v_inertial = rot @ state0[VEL]

    def history(times):
        times = np.asarray(times, float)
        states = np.tile(state0, (len(times), 1))
        states[:, POS] = state0[POS] + times[:, None] * v_inertial
        return states, np.tile(controls0, (len(times), 1))

    return history


def trajectory_history(trajectory, state0, controls0):
    """A history from a solved Trajectory (physical times), the straight trim flight before 0."""
    before = straight_history(state0, controls0)
    t_final = trajectory.t_final

    def history(times):
        times = np.asarray(times, float)
        states, controls = before(times)
        now = times >= 0
        if np.any(now):
            s = np.clip(times[now] / t_final, 0.0, 1.0)
            states[now] = trajectory.states_at(s)
            controls[now] = trajectory.controls_at(s)
        return states, controls

    return history


@dataclass
class DelayedCavity:
    """Along a trajectory (one row per time): the delayed-cavity contact at the transom and
    fin immersions, the quasi-steady ones for comparison, and the section data."""

    time: np.ndarray
    h_p: np.ndarray  # transom immersion (> 0: contact), delayed cavity
    alpha_p: np.ndarray
    immersion: np.ndarray  # (N, fins)
    age: np.ndarray  # t - s* at the transom, s
    offset: np.ndarray  # distance of the transom centre from the section centre, m
    quasi_steady_h_p: np.ndarray
    quasi_steady_offset: np.ndarray

    @property
    def min_clearance(self):
        return float(np.min(-self.h_p))

    @property
    def quasi_steady_min_clearance(self):
        return float(np.min(-self.quasi_steady_h_p))


def formation_times(history, times, station, r_cavitator, max_age):
    """s* in [t - max_age, t] for every t: when the cavitator passed the plane through the
    station's current position: the root of g(s) = v_N(s) . (P(t) - r_N(s)), positive
    before it."""
    states, _ = history(times)
    p, _ = body_point(states, station)
    lo, hi = times - max_age, times.copy()

    def side(s):
        st, _ = history(s)
        r_n, v_n = body_point(st, r_cavitator)
        return np.einsum("ni,ni->n", v_n, p - r_n), np.einsum("ni,ni->n", v_n, v_n)

    if np.any(side(lo)[0] <= 0):
        raise ValueError("the station's section is older than max_age: raise it")
    for _ in range(14):  # bisection to 2^-14 of max_age (~10 us) ...
        mid = 0.5 * (lo + hi)
        ahead = side(mid)[0] > 0
        lo, hi = np.where(ahead, mid, lo), np.where(ahead, hi, mid)
    s = 0.5 * (lo + hi)
    for _ in range(3):  # ... then Newton with g' ~ -|v_N|^2 (the acceleration term is
        g, v2 = side(s)  # ~1e-3 of it): each step gains three digits
        s = s + g / v2
    return s


def _geometry_function(model):
    """(r_pn virtual, aft axis, d_max, l_c) -> (alpha_p, h_p, fin immersions): the model's
    contact and immersion functions (body components) with the cavity placed by the caller."""
    r_pn, axis = ca.SX.sym("r_pn", 3), ca.SX.sym("axis", 3)
    d_max, l_c = ca.SX.sym("d_max"), ca.SX.sym("l_c")
    geo = model.geometry
    alpha_p, h_p, _ = planing.contact_geometry(ca.DM(geo.r_transom), r_pn, axis,
                                               geo.hull_radius, d_max, l_c,
                                               model.planing.offset_smoothing)
    imm = [fins.fin_immersion(f, r_pn, axis, d_max, l_c) for f in model.fins]
    return ca.Function("delayed_geometry", [r_pn, axis, d_max, l_c],
                       [alpha_p, h_p, ca.vertcat(*imm)])


def _virtual_cavitator(states, model, history, times, station, max_age):
    """Virtual cavitator (body components rel. CG), aft axis (body), d_max, l_c, age and the
    station's offset from the section centre, for the section holding ``station``."""
    r_cav = model.geometry.r_cavitator
    s_star = formation_times(history, times, station, r_cav, max_age)
    st_s, u_s = history(s_star)
    r_n, v_n = body_point(st_s, r_cav)
    speed = np.linalg.norm(v_n, axis=1)
    e = -v_n / speed[:, None]
    age = times - s_star
    origin = r_n - (speed * age)[:, None] * e
    rot = rotation_matrices(states[:, ATT])
    to_body = lambda a: np.einsum("nji,nj->ni", rot, a)  # noqa: E731  R^T a
    p, _ = body_point(states, station)
    offset = np.linalg.norm(p - r_n, axis=1)
    sigma = np.array(model.sigma_function.map(len(times))(st_s.T, u_s.T).full()).ravel()
    sigma = sigma * np.ones(len(times))  # a fixed sigma maps to one value
    sizes = np.array([[float(v) for v in model.cavity_size(s)[1:]] for s in np.unique(sigma)])
    sizes = sizes[np.searchsorted(np.unique(sigma), sigma)]
    if model.params.environment.buoyancy == "impulse":  # the section has risen since
        rise = np.array([float(cavity.buoyant_rise(a, v, length, model.g))
                         for a, v, length in zip(age, speed, sizes[:, 1])])
        up = np.outer(rise, [0.0, 0.0, 1.0])
        origin, r_n = origin + up, r_n + up
        offset = np.linalg.norm(p - r_n, axis=1)
    return to_body(origin - states[:, POS]), to_body(e), sizes, age, offset


def delayed_cavity(model, times, history, max_age=None):
    """DelayedCavity of a trajectory given as ``history(times) -> (states, controls)`` (any
    time, negative ones included) at ``times``."""
    times = np.asarray(times, float)
    states, controls = history(times)
    geo = model.geometry
    if max_age is None:  # three times the trim-speed delay covers the shipped speeds
        max_age = 3 * geo.cavitator_to_transom / max(np.linalg.norm(states[0, VEL]), 1.0)
    fn = _geometry_function(model)

    fmap = fn.map(len(times))

    def contact(station):
        r_pn, axis, sizes, age, offset = _virtual_cavitator(states, model, history, times,
                                                            station, max_age)
        alpha_p, h_p, imm = (np.array(v.full()) for v in fmap(r_pn.T, axis.T, sizes[:, 0],
                                                              sizes[:, 1]))
        return (alpha_p.ravel(), h_p.ravel(), imm.T), age, offset

    (alpha_p, h_p, _), age, offset = contact(geo.r_transom)
    fin_root = np.array([model.fins[0].root[0], 0.0, 0.0]) if model.fins else geo.r_transom
    (_, _, immersion), _, _ = contact(fin_root)
    qs = model.breakdown.map(len(times))(y=states.T, u=controls.T)
    q_h = np.array(qs["h_p"].full()).ravel()
    # quasi-steady: the section centre is on the cavitator's present axis
    r_n, v_n = body_point(states, geo.r_cavitator)
    p, _ = body_point(states, geo.r_transom)
    e = v_n / np.linalg.norm(v_n, axis=1, keepdims=True)
    d = p - r_n
    q_off = np.linalg.norm(d - np.einsum("ni,ni->n", d, e)[:, None] * e, axis=1)
    return DelayedCavity(
        time=times,
        h_p=h_p, alpha_p=alpha_p, immersion=immersion,
        age=age, offset=offset, quasi_steady_h_p=q_h, quasi_steady_offset=q_off)


def memory_inputs(model, times, history):
    """What each memory station's section remembers at ``times`` for a model with the delayed
    cavity (model.memory): the quantities (r_N, v_N, sigma) at t - a_k(y(t)), (N, stations x
    7), for trajectory_outputs: the plan's forces and contact as its dynamics saw them."""
    mem = model.memory
    states, _ = history(np.asarray(times, float))
    n = len(times)
    ages = np.array(mem.delays.map(n)(states.T).full()).T  # (N, stations)
    parts = []
    for k in range(ages.shape[1]):
        st, u = history(np.asarray(times, float) - ages[:, k])
        parts.append(np.array(mem.quantities.map(n)(st.T, u.T).full()).T)
    return np.hstack(parts)
