"""One checker for every solved maneuver, so that no maneuver test can forget a property.

``check_run`` asserts, with messages that name what is wrong: convergence; every variable
bound and every constraint row of the transcribed problem; the control rate bounds and the
no-contact and depth path constraints recomputed here from the stored plan (not read from the
solver's rows); the family's end condition on the plan; and the flight (the plan flown with its
stored controls within the maneuver's tolerances, meeting the end condition). ``fly_scipy``
flies a plan a second, independent way (scipy's Radau integrator, in this file) to check the
project's own flight check.
"""

import math

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from supercav_cli.model.rotation import euler_321
from supercav_cli.model.states import STATE

BOUND_TOL = 1e-6  # scaled units of the NLP (IPOPT relaxes bounds by ~1e-8 of their scale)
RATE, POS, ATT = STATE.slices("rate", "position", "attitude")
BODY = slice(STATE.index("u"), STATE.index("r") + 1)  # body velocities, rates
Z = STATE.index("z")


def _where(run):
    return f"{run.family} {run.target:g} {run.unit}"


def check_run(run, model, flies=True):
    """Assert every property of a solved maneuver (``flies``: also that it is verified)."""
    name = _where(run)
    sol = run.solution
    assert run.converged, f"{name}: not converged (IPOPT {sol.status})"
    problem = run.solver.problem
    run.maneuver.set_parameter(run.target)  # the family's problem as this value had it
    if run.maneuver.set_stage is not None:
        run.maneuver.set_stage(True)
    lbx, ubx, lbg, ubg = problem.bounds()
    x, p = np.asarray(sol.nlp.x), problem.params()
    low, high = np.maximum(lbx - x, 0), np.maximum(x - ubx, 0)
    assert max(low.max(), high.max()) < BOUND_TOL, \
        f"{name}: a variable leaves its bounds by {max(low.max(), high.max()):.3g} (scaled)"
    g = np.array(problem.functions["g"](x, p).full()).ravel()
    for group, rows in problem.group_slices().items():
        viol = np.maximum(np.maximum(lbg[rows] - g[rows], g[rows] - ubg[rows]), 0)
        assert viol.size == 0 or viol.max() < BOUND_TOL, \
            f"{name}: constraint group '{group}' violated by {viol.max():.3g} (scaled)"
    _check_rates(run, name)
    _check_path(run, model, name)
    _check_end(run, name)
    check = run.verification
    assert check.finite, f"{name}: the flown trajectory is not finite"
    if flies:
        assert run.verified, f"{name}: the plan does not fly: {'; '.join(check.failures())}"


def _check_rates(run, name):
    """|du/dt| <= the rate bound, from the stored control values and their layout."""
    ocp = run.solver.problem.ocp
    sol = run.solution
    t, u = np.asarray(sol.control_time), np.asarray(sol.controls)
    if sol.control_layout == "linear":
        rates = np.diff(u, axis=0) / np.diff(t)[:, None]
    else:  # changes between the centres of the holds
        ends = np.append(t, sol.t_final)
        centres = 0.5 * (ends[:-1] + ends[1:])
        rates = np.diff(u, axis=0) / np.diff(centres)[:, None]
    for i, limit in enumerate(ocp.control_rate):
        if np.isfinite(limit):
            worst = np.abs(rates[:, i]).max()
            assert worst <= limit * (1 + 1e-6) + 1e-9, \
                f"{name}: {ocp.control_names[i]} rate {worst:.6g} above its bound {limit:g}"


def _check_path(run, model, name):
    """No contact (h_p below the clearance) and the declared depth band, at every point."""
    sol, mcfg = run.solution, run.maneuver_config
    states, controls = sol.states, sol.controls_at_points
    nc = mcfg.no_contact
    if nc.enabled:
        values = np.array([[float(v) for v in model.contact(y, u)] for y, u in
                           zip(states, controls)])
        if nc.kind == "clearance":
            worst = values[:, 1].max()
            assert worst <= -nc.margin + 1e-7, \
                f"{name}: transom immersion h_p = {worst * 1e3:.3f} mm above -{nc.margin * 1e3:g} mm"
        else:
            limit = model.alpha_p_critical - math.radians(nc.margin_deg)
            assert values[:, 0].max() <= limit + 1e-9, f"{name}: alpha_p above its limit"
    depth = -states[:, Z]
    for bound in mcfg.path:
        if bound.quantity == "depth":
            lo, hi = bound.si()
            assert depth.min() >= lo - 1e-6 and depth.max() <= hi + 1e-6, \
                f"{name}: depth {depth.min():.3f}..{depth.max():.3f} m leaves [{lo:g}, {hi:g}]"


def _check_end(run, name):
    """The family's end condition on the plan itself, computed here."""
    sol, mcfg, trim = run.solution, run.maneuver_config, run.trim
    end = sol.states[-1]
    if run.family == "dive":
        assert abs(-end[Z] - run.target) < 1e-5, f"{name}: the plan ends at depth {-end[Z]:.6f}"
        np.testing.assert_allclose(end[BODY], trim.state[BODY], atol=1e-5,
                                   err_msg=f"{name}: body velocities and rates not at trim")
    elif run.family == "climb":
        risen = end[Z] - sol.states[0][Z]  # z up
        assert abs(risen - run.target) < 1e-5, f"{name}: the plan climbs {risen:.6f} m"
        np.testing.assert_allclose(end[BODY], trim.state[BODY], atol=1e-5,
                                   err_msg=f"{name}: body velocities and rates not at trim")
    elif run.family == "turn":
        psi = [float(euler_321(ca.DM(y[ATT]))[0]) for y in (sol.states[0], end)]
        turned = math.degrees(psi[1] - psi[0])
        assert abs((turned - run.target + 180) % 360 - 180) < 1e-4, \
            f"{name}: the plan turns by {turned:.5f} deg"
        np.testing.assert_allclose(end[RATE], 0.0, atol=1e-5,
                                   err_msg=f"{name}: the body rates do not end at zero")
    elif run.family == "track":
        a = math.radians(run.target)
        cfg = mcfg.track
        target = (cfg.distance + cfg.target_speed * sol.t_final) * np.array(
            [math.cos(a), -math.sin(a), 0.0])
        miss = np.linalg.norm(end[POS] - target)
        assert miss <= cfg.target_radius - cfg.plan_margin + 1e-6, \
            f"{name}: the plan ends {miss:.4f} m from the target"


def fly_scipy(model, trajectory, rtol=1e-10, atol=1e-10):
    """The plan flown by scipy's Radau integrator, interval by interval with the stored
    controls (their layout), states at the plan's points: a second way to fly it."""
    t_final = trajectory.t_final
    s = np.asarray(trajectory.s, float)
    out = np.empty_like(np.asarray(trajectory.states, float))
    out[0] = trajectory.states[0]

    def rhs(t, y):
        u = trajectory.controls_at([t / t_final])[0]
        return np.array(model.dynamics(y, u).full()).ravel()

    for idx in trajectory.interval_slices():
        a, b = s[idx[0]] * t_final, s[idx[-1]] * t_final
        res = solve_ivp(rhs, (a, b), out[idx[0]], method="Radau", rtol=rtol, atol=atol,
                        t_eval=s[idx[1:]] * t_final)
        assert res.success, res.message
        out[idx[1:]] = res.y.T
    return out
