"""Trim at 85 m/s (spec 8 and 9): exact equilibrium, plausible forces, stays put in simulation.

Hand numbers (default torpedo, spec Table 1 values):
  cavitator drag at zero incidence 1/2 rho A_N C_D(0) V^2
    = 0.5 * 1025 * (pi 0.07^2 / 4 = 0.00384845) * 0.8364 * 85^2 = 11918.8 N;
  weight m g = 150 * 9.81 = 1471.5 N.
"""

import math

import casadi as ca
import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.model.rotation import rotation_matrix
from supercav_cli.model.states import STATE
from supercav_cli.problem.trim import TrimNotFound
from helpers.scopes import shared

MG = 150.0 * 9.81  # 1471.5 N
VEL, RATE, ATT = STATE.slices("velocity", "rate", "attitude")
BODY = slice(STATE.index("u"), STATE.index("r") + 1)  # body velocities, rates
CAVITATOR_DRAG_0 = 0.5 * 1025.0 * math.pi * 0.07**2 / 4 * 0.82 * 1.02 * 85.0**2  # 11918.8 N
FINS = ("fin_1", "fin_2", "fin_3", "fin_4")


def parts(model, result):
    ev = model.evaluate(result.state, result.controls)
    forces = dict(zip(model.component_names, ev["forces"]))
    moments = dict(zip(model.component_names, ev["moments"]))
    return forces, moments, ev


def rot(q):
    return np.array(rotation_matrix(ca.DM(q)).full())


def test_trim_residuals(model, trim85):
    assert trim85.success
    assert trim85.residual_force < 1e-6  # N
    assert trim85.residual_moment < 1e-6  # N m
    # recomputed independently of the reported numbers
    forces, moments, _ = parts(model, trim85)
    assert np.abs(sum(forces.values())).max() < 1e-6
    assert np.abs(sum(moments.values())).max() < 1e-6
    ydot = np.array(model.dynamics(trim85.state, trim85.controls).full()).ravel()
    assert np.abs(ydot[BODY]).max() < 1e-8  # body accelerations, m/s^2 and rad/s^2


def test_trim_is_level_flight_at_85(model, trim85):
    y = trim85.state
    assert np.linalg.norm(y[VEL]) == pytest.approx(85.0, rel=1e-12)
    np.testing.assert_allclose(y[RATE], 0.0, atol=1e-15)  # no rates
    np.testing.assert_allclose(rot(y[ATT]) @ y[VEL], [85.0, 0.0, 0.0], atol=1e-10)
    assert np.linalg.norm(y[ATT]) == pytest.approx(1.0, abs=1e-14)
    assert abs(trim85.pitch) < math.radians(15.0)  # the default trim.max_pitch_deg
    lo, hi = model.control_lower, model.control_upper
    assert np.all(trim85.controls >= lo - 1e-9) and np.all(trim85.controls <= hi + 1e-9)


def test_trim_symmetric(model, trim85):
    # a left-right symmetric vehicle in straight flight: no sideslip, roll or rudder
    assert abs(trim85.state[STATE.index("v")]) < 1e-9
    assert abs(trim85.roll) < 1e-9
    u = dict(zip(model.control_names, trim85.controls))
    assert abs(u["rudder_2"]) < 1e-9 and abs(u["rudder_4"]) < 1e-9


def test_trim_thrust_balances_drag(model, trim85):
    thrust = trim85.controls[model.control_index("thrust")]
    assert 1.2e4 < thrust < 1.7e4
    forces, _, _ = parts(model, trim85)
    drag = -(forces["cavitator"][0] + sum(forces[f][0] for f in FINS))
    assert drag > 0
    # thrust ~ drag: they differ by the axial weight component m g sin(theta) (~23 N at
    # theta ~ 0.88 deg), 0.14 % of the thrust
    assert thrust == pytest.approx(drag, rel=2e-3)
    # exact axial balance: T - drag + planing_x + m g sin(theta) = 0 (gravity body x = m g sin th)
    assert forces["gravity"][0] == pytest.approx(MG * math.sin(trim85.pitch), rel=1e-9, abs=1e-9)
    assert thrust - drag + forces["planing"][0] + MG * math.sin(trim85.pitch) == pytest.approx(
        0.0, abs=1e-6)
    # the cavitator carries most of the drag: ~11919 N cos^2(incidence) at a few degrees
    assert forces["cavitator"][0] == pytest.approx(-CAVITATOR_DRAG_0, rel=1e-2)
    # fin drag is the rest: 4 fins, ~ q S C_axial = 231426 * 0.0099 * dbar, mean dbar ~ 0.51
    # (the top fin is wetted more than the bottom one): ~ 4 * 1170 N = 4.7 kN
    assert 3.5e3 < drag - (-forces["cavitator"][0]) < 6e3


def test_trim_weight_carried_by_cavitator_and_fins(model, trim85):
    forces, _, _ = parts(model, trim85)
    assert np.all(forces["planing"] == 0.0)  # no contact at trim (spec 9)
    lift_body = forces["cavitator"][2] + sum(forces[f][2] for f in FINS)
    # body z balance: lift + gravity_z = 0, gravity_z = -m g cos(theta)
    assert lift_body == pytest.approx(MG * math.cos(trim85.pitch), abs=1e-6)
    assert lift_body == pytest.approx(MG, rel=1e-3)
    assert forces["cavitator"][2] > 0  # the cavitator lifts (positive delta_N)
    # in inertial axes the hydrodynamic forces plus thrust carry exactly the weight
    hydro = forces["cavitator"] + sum(forces[f] for f in FINS) + forces["thrust"]
    np.testing.assert_allclose(rot(trim85.state[ATT]) @ hydro, [0.0, 0.0, MG], atol=1e-6)


def test_trim_no_contact(model, trim85):
    _, _, ev = parts(model, trim85)
    assert float(ev["alpha_p"]) < model.alpha_p_critical
    assert float(ev["h_p"]) < -model.planing.activation_width
    assert np.all((ev["immersion"] > 0) & (ev["immersion"] < 1))  # fins pierce the wall


def test_trim_does_not_depend_on_heading(model_config, model, trim85):
    other = api.trim(model_config, model, yaw=1.0)
    np.testing.assert_allclose(other.controls, trim85.controls, rtol=1e-6, atol=1e-9)
    assert other.pitch == pytest.approx(trim85.pitch, abs=1e-9)
    np.testing.assert_allclose(rot(other.state[ATT]) @ other.state[VEL],
                               [85 * math.cos(1.0), 85 * math.sin(1.0), 0.0], atol=1e-10)


def test_simulation_from_trim_stays_at_trim(model, trim85):
    """10 s of CVODES (BDF, reltol = abstol = 1e-10) from the trim with the trim controls."""
    duration = 10.0
    grid = np.linspace(0.0, duration, 51)
    y = ca.MX.sym("y", model.n_states)
    u = ca.MX.sym("u", model.n_controls)
    sim = ca.integrator("sim", "cvodes", {"x": y, "p": u, "ode": model.dynamics(y, u)}, 0.0,
                        grid, {"reltol": 1e-10, "abstol": 1e-10})
    traj = np.array(sim(x0=trim85.state, p=trim85.controls)["xf"].full())  # (13, len(grid))
    y0 = trim85.state[:, None]
    vel_drift = np.abs(traj[VEL] - y0[VEL]).max()
    rate_drift = np.abs(traj[RATE] - y0[RATE]).max()
    x_drift = np.abs(traj[STATE.index("x")] - 85.0 * grid).max()  # x = V t in level flight along e1
    y_drift = np.abs(traj[STATE.index("y")]).max()
    depth_drift = np.abs(traj[STATE.index("z")]).max()
    quat_drift = np.abs(traj[ATT] - y0[ATT]).max()
    print(f"\ntrim drift over {duration:g} s: body velocity {vel_drift:.3e} m/s, rates "
          f"{rate_drift:.3e} rad/s, x - V t {x_drift:.3e} m, y {y_drift:.3e} m, "
          f"depth {depth_drift:.3e} m, quaternion {quat_drift:.3e}")
    assert traj[6, -1] == pytest.approx(850.0, abs=1e-2)
    assert vel_drift < 1e-3
    assert rate_drift < 1e-3
    assert x_drift < 1e-2
    assert y_drift < 1e-2
    assert depth_drift < 1e-2
    assert quat_drift < 1e-6


def with_condition(model_config, condition):
    return model_config.model_copy(
        update={"trim": model_config.trim.model_copy(update={"extra_condition": condition})})


@pytest.fixture(scope=shared("module"))
def trims_by_condition(model_config, model):
    return {c: api.trim(with_condition(model_config, c), model)
            for c in ("least_deflection", "least_thrust", "zero_pitch")}


def effort(model, result):
    scale = model.control_scales()
    keep = [i for i, n in enumerate(model.control_names) if n != "thrust"]
    return float(np.sum((result.controls[keep] / scale[keep]) ** 2))


@pytest.mark.parametrize("condition", ["least_deflection", "least_thrust", "zero_pitch"])
def test_every_extra_condition_gives_an_equilibrium(model, trims_by_condition, condition):
    res = trims_by_condition[condition]
    assert res.success
    assert res.residual_force < 1e-6 and res.residual_moment < 1e-6
    ydot = np.array(model.dynamics(res.state, res.controls).full()).ravel()
    assert np.abs(ydot[BODY]).max() < 1e-8
    np.testing.assert_allclose(rot(res.state[ATT]) @ res.state[VEL], [85.0, 0, 0], atol=1e-9)
    assert 1.2e4 < res.controls[model.control_index("thrust")] < 1.7e4


def test_extra_conditions_do_what_they_say(model, trim85, trims_by_condition):
    ld, lt, zp = (trims_by_condition[c] for c in ("least_deflection", "least_thrust",
                                                  "zero_pitch"))
    assert abs(zp.pitch) < 1e-9  # zero_pitch: theta = 0
    # the default condition is least_deflection, and the fixture reproduces the default trim
    np.testing.assert_allclose(ld.controls, trim85.controls, rtol=1e-8, atol=1e-10)
    i_t = model.control_index("thrust")
    assert lt.controls[i_t] <= ld.controls[i_t] + 1e-6
    assert lt.controls[i_t] <= zp.controls[i_t] + 1e-6
    assert effort(model, ld) <= effort(model, lt) + 1e-9
    assert effort(model, ld) <= effort(model, zp) + 1e-9
    # the three trims are different points of the one-parameter family
    assert abs(zp.pitch - ld.pitch) > 1e-4


def test_trim_too_slow_raises(model_config, model):
    cfg = model_config.model_copy(
        update={"trim": model_config.trim.model_copy(update={"speed": 20.0})})
    with pytest.raises(TrimNotFound, match="20 m/s"):
        api.trim(cfg, model)


def test_a_trim_clear_of_the_wall_is_the_same_with_the_no_contact_row(model, trim85):
    """The re-solve with the transom kept off the wall (used when the free NLP finds a planing
    trim) changes nothing where the transom is clear: same equilibrium, the row inactive."""
    from supercav_cli.problem.trim import planing, trim_problem
    from supercav_cli.solve.ipopt import ipopt_options
    from supercav_cli.solve.trim import solve_trim_problem

    assert trim85.transom_immersion < -0.01 and not planing(trim85)  # 58 mm clear
    h_p = float(model.contact(trim85.state, trim85.controls)[1])
    assert trim85.transom_immersion == pytest.approx(h_p, abs=1e-12)
    problem = trim_problem(model, 85.0, no_contact=True)
    assert len(problem.lbg) == 7 and problem.ubg[-1] == 0.0
    clear = solve_trim_problem(model, problem, ipopt_options(tol=1e-10), 85.0)
    np.testing.assert_allclose(clear.controls, trim85.controls, rtol=1e-6, atol=1e-8)
    assert clear.pitch == pytest.approx(trim85.pitch, abs=1e-8)


def test_no_trim_at_20_m_s_keeps_the_transom_off_the_wall(model):
    """At 20 m/s the only level trims plane on the wall (found on some machines, nose 4 deg
    up, the transom 0.15 m in): with the transom kept off, the trim NLP has no solution."""
    from supercav_cli.problem.trim import trim_problem
    from supercav_cli.solve.ipopt import ipopt_options
    from supercav_cli.solve.trim import solve_trim_problem

    problem = trim_problem(model, 20.0, no_contact=True)
    with pytest.raises(TrimNotFound, match="20 m/s"):
        solve_trim_problem(model, problem, ipopt_options(tol=1e-10), 20.0)
