"""Newton-Euler at a rotating, sideslipping, rolled state, written out by hand in numpy, and
the fins' lever arm (omega x r) that gives the vehicle its roll, pitch and yaw damping.

The equations (spec section 2, paper eq. 1-4), body axes about the CG:
    m (v' + omega x v) = sum F,      J omega' + omega x (J omega) = sum M,
    r' = R(q) v,                     q' = 1/2 q (x) (0, omega).
Only the loads of each component come from the code (``model.evaluate``); mass, inertia and
every product, cross product and rotation are computed here from the config's numbers.
"""

import math

import numpy as np
import pytest

from supercav_cli.model import fins
from supercav_cli.model.rotation import quaternion_from_euler_321
from supercav_cli.model.states import STATE
from helpers.scopes import shared

# a state far from trim: sideslip and heave, all three rates, rolled, pitched and yawed
V = np.array([84.0, 3.0, -2.5])
OMEGA = np.array([0.8, -0.35, 0.45])
EULER = (0.3, 0.12, -0.25)  # psi, theta, phi (3-2-1), rad
CONTROLS = np.array([25000.0, 0.03, -0.04, 0.05, -0.02])  # thrust, cavitator, elevator, rudders
VEL, RATE, POS, ATT = STATE.slices("velocity", "rate", "position", "attitude")


def quaternion(euler):
    return np.array(quaternion_from_euler_321(*euler).full()).ravel()


def rotation(q):
    """Body-to-inertial rotation of a unit quaternion (q0, q): (q0^2 - |q|^2) I + 2 q q^T +
    2 q0 [q x]."""
    q0, v = q[0], q[1:]
    cross = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return (q0**2 - v @ v) * np.eye(3) + 2 * np.outer(v, v) + 2 * q0 * cross


@pytest.fixture(scope=shared("module"))
def point(model):
    q = quaternion(EULER)
    y = np.concatenate([V, OMEGA, [10.0, -4.0, -30.0], q])
    return y, CONTROLS.copy(), model.evaluate(y, CONTROLS)


def test_translational_and_rotational_rows_are_newton_euler(model_config, model, point):
    y, u, ev = point
    veh = model_config.vehicle
    mass = veh.mass
    inertia = np.diag([veh.inertia.xx, veh.inertia.yy, veh.inertia.zz])
    force = ev["forces"].sum(axis=0)
    moment = ev["moments"].sum(axis=0)
    v_dot = force / mass - np.cross(OMEGA, V)  # the Coriolis term of a rotating frame
    omega_dot = np.linalg.solve(inertia, moment - np.cross(OMEGA, inertia @ OMEGA))
    ydot = np.array(model.dynamics(y, u).full()).ravel()
    np.testing.assert_allclose(ydot[VEL], v_dot, rtol=1e-10, atol=1e-9,
                               err_msg="v' is not sum F / m - omega x v")
    np.testing.assert_allclose(ydot[RATE], omega_dot, rtol=1e-10, atol=1e-9,
                               err_msg="omega' is not J^-1 (sum M - omega x J omega)")
    # the Coriolis and gyroscopic terms matter here: without them the rows are far off
    assert np.linalg.norm(np.cross(OMEGA, V)) > 30.0
    assert np.linalg.norm(ydot[VEL] - force / mass) > 30.0
    np.testing.assert_allclose(ydot[POS], rotation(y[ATT]) @ V, rtol=1e-12, atol=1e-10,
                               err_msg="r' is not R(q) v")


def test_gravity_and_thrust_at_the_rotated_state(model_config, model, point):
    y, u, ev = point
    names = model.component_names
    mg = model_config.vehicle.mass * model_config.environment.gravity
    gravity = rotation(y[ATT]).T @ np.array([0.0, 0.0, -mg])
    np.testing.assert_allclose(ev["forces"][names.index("gravity")], gravity, rtol=1e-12,
                               atol=1e-9, err_msg="gravity is not R(q)^T (0, 0, -m g)")
    np.testing.assert_allclose(ev["moments"][names.index("gravity")], 0.0, atol=1e-12)
    np.testing.assert_allclose(ev["forces"][names.index("thrust")], [u[0], 0.0, 0.0],
                               rtol=1e-12)
    np.testing.assert_allclose(ev["moments"][names.index("thrust")], 0.0, atol=1e-9)


def test_cavitator_at_sideslip_sees_the_velocity_of_its_own_point(model_config, model, point):
    """s_N = -1/2 rho A C_D(0) |v_N| (v_N . n1) n1 with v_N = v + omega x r_N, r_N the
    cavitator relative to the CG; its moment r_N x s_N."""
    y, u, ev = point
    veh, env = model_config.vehicle, model_config.environment
    r_n = np.array([veh.cg_from_nose - veh.cavitator.from_nose, 0.0, 0.0])
    v_n = V + np.cross(OMEGA, r_n)
    delta = u[1]
    n1 = np.array([math.cos(delta), 0.0, -math.sin(delta)])
    area = math.pi * veh.cavitator.diameter**2 / 4
    cd = env.cavitator_drag_coefficient * (1 + env.cavitation_number)
    force = -0.5 * env.water_density * area * cd * np.linalg.norm(v_n) * (v_n @ n1) * n1
    i = model.component_names.index("cavitator")
    np.testing.assert_allclose(ev["forces"][i], force, rtol=1e-9,
                               err_msg="the cavitator force at sideslip")
    np.testing.assert_allclose(ev["moments"][i], np.cross(r_n, force), rtol=1e-9, atol=1e-9,
                               err_msg="the cavitator moment r_N x s_N")
    # the disk force is along its normal: at sideslip only its size changes
    assert np.linalg.norm(np.cross(force, n1)) < 1e-9 * np.linalg.norm(force)


@pytest.mark.parametrize("dbar", [0.3, 0.7])
def test_fin_force_uses_the_local_velocity_of_its_wetted_centre(model, dbar):
    """A fin in a rotating body sees v + omega x r*, r* the middle of its wetted span: the
    same force as a fin of a non-rotating body flying at that velocity."""
    for fin in model.fins:
        span_axis = np.array([0.0, math.cos(fin.roll), math.sin(fin.roll)])
        r_star = np.asarray(fin.root, float) + fin.span * (1 - dbar / 2) * span_axis
        local = V + np.cross(OMEGA, r_star)
        f_rot, at, alpha_rot = fins.fin_force(fin, 0.03, V, OMEGA, dbar, 1025.0,
                                              model.fin_coefficients)
        f_equiv, _, alpha_eq = fins.fin_force(fin, 0.03, local, np.zeros(3), dbar, 1025.0,
                                              model.fin_coefficients)
        np.testing.assert_allclose(np.array(at.full()).ravel(), r_star, atol=1e-12,
                                   err_msg=f"{fin.name}: point of action")
        np.testing.assert_allclose(np.array(f_rot.full()).ravel(),
                                   np.array(f_equiv.full()).ravel(), rtol=1e-10, atol=1e-8,
                                   err_msg=f"{fin.name}: force at v + omega x r*")
        f_still, _, _ = fins.fin_force(fin, 0.03, V, np.zeros(3), dbar, 1025.0,
                                       model.fin_coefficients)
        # the rates change the fin's incidence (omega x r* is ~0.5 m/s normal to each fin
        # here) and so its force
        assert abs(float(alpha_rot) - float(fins.fin_force(
            fin, 0.03, V, np.zeros(3), dbar, 1025.0, model.fin_coefficients)[2])) > 1e-3
        assert np.linalg.norm(np.array((f_rot - f_still).full())) > 10.0, fin.name


@pytest.mark.parametrize("axis,name", [(0, "roll"), (1, "pitch"), (2, "yaw")])
def test_fins_damp_every_rotation(model, trim85, axis, name):
    """A body rate gives the fins a moment against it (the damping of the fin lever arm)."""
    y = trim85.state.copy()
    still = model.evaluate(y, trim85.controls)
    y[3 + axis] = 0.5  # rad/s
    turning = model.evaluate(y, trim85.controls)
    rows = [model.component_names.index(f.name) for f in model.fins]
    d_moment = (turning["moments"][rows] - still["moments"][rows]).sum(axis=0)
    assert d_moment[axis] < -1.0, f"fins do not damp {name}: dM = {d_moment[axis]:.3g} N m"


def test_geometry_is_the_vehicle_file_by_hand(model_config):
    """Lever arms and derived sizes from configs/torpedo.yaml, read here as plain YAML; the
    model is built in this test (not the session's), so a wrong station fails here."""
    import yaml
    from scipy.optimize import brentq

    from supercav_cli.config.loader import package_config
    from supercav_cli.config.physics import build_model

    veh = yaml.safe_load(package_config("torpedo.yaml").read_text())
    env = yaml.safe_load(package_config("environment.yaml").read_text())
    geo = (m := build_model(model_config)).geometry
    cg, d_n = veh["cg_from_nose"], veh["cavitator"]["diameter"]
    np.testing.assert_array_equal(geo.r_thrust, [cg - veh["thrust_from_nose"], 0.0, 0.0])
    np.testing.assert_array_equal(geo.r_cavitator, [cg - veh["cavitator"]["from_nose"], 0, 0])
    np.testing.assert_array_equal(geo.r_transom, [cg - veh["length"], 0.0, 0.0])
    assert geo.hull_radius == veh["diameter"] / 2 == 0.1
    assert geo.cavitator_area == pytest.approx(math.pi * 0.07**2 / 4, rel=1e-15)
    assert geo.cavitator_to_transom == veh["length"] - veh["cavitator"]["from_nose"] == 4.0
    for fin, spec in zip(m.fins, veh["fins"]["layout"]):  # roots on the hull, at 3.5 m
        roll = math.radians(spec["roll_deg"])
        np.testing.assert_allclose(fin.root, [cg - 3.5, 0.1 * math.cos(roll),
                                              0.1 * math.sin(roll)], atol=1e-15)
        assert fin.span == veh["fins"]["span"] and fin.mixing == spec["mixing"]
    # the transom touches the wall of the Munzer-Reichardt cavity when the body pivots
    # about the cavitator by alpha_p_critical: R = (r_c(L cos a) - L sin a) cos a
    sigma, cd = env["cavitation_number"], env["cavitator_drag_coefficient"] * 1.02
    d_max, l_c = d_n * math.sqrt(cd / sigma), d_n * math.sqrt(cd * math.log(1 / sigma)) / sigma

    def clearance(a):
        xi = 4.0 * math.cos(a)
        r_c = d_max / 2 * (1 - (2 * xi / l_c - 1) ** 2) ** (1 / 2.4)
        return 0.1 - (r_c - 4.0 * math.sin(a)) * math.cos(a)

    assert m.alpha_p_critical == pytest.approx(brentq(clearance, 0.0, 0.5, xtol=1e-14),
                                               abs=1e-12)
    assert m.cavity_length == pytest.approx(l_c, rel=1e-14)


def _params(model_config, **vehicle):
    import dataclasses

    from supercav_cli.config.physics import model_params

    p = model_params(model_config)
    return dataclasses.replace(p, vehicle=dataclasses.replace(p.vehicle, **vehicle))


def test_model_keeps_its_parameters_and_names(model_config):
    from supercav_cli.model.vehicle import VehicleModel

    params = _params(model_config)
    m = VehicleModel(params)
    assert m.params is params and m.state_names == STATE.names
    assert m.control_names == ("thrust", "cavitator", "elevator", "rudder_2", "rudder_4")
    # control scales: half of each range (thrust 0..33000 N: 16500 N), 1 for a zero range
    half = 0.5 * (np.asarray(params.vehicle.actuators.upper) -
                  np.asarray(params.vehicle.actuators.lower))
    np.testing.assert_allclose(m.control_scales(), half)
    assert m.control_scales()[0] == 16500.0
    fixed = _params(model_config, actuators=fixed_actuator(params, 0))
    assert VehicleModel(fixed).control_scales()[0] == 1.0


def fixed_actuator(params, i):
    """Actuators with control i fixed (lower = upper)."""
    import dataclasses

    act = params.vehicle.actuators
    lower = np.array(act.lower, float)
    lower[i] = act.upper[i]
    return dataclasses.replace(act, lower=lower)


def test_a_cavitator_aft_of_the_nose_moves_its_lever_and_shortens_the_cavity_path(model_config):
    from supercav_cli.model.vehicle import VehicleModel

    m = VehicleModel(_params(model_config, cavitator_from_nose=0.25))
    assert m.geometry.cavitator_to_transom == pytest.approx(4.0 - 0.25, rel=1e-15)
    np.testing.assert_allclose(m.geometry.r_cavitator, [2.0 - 0.25, 0.0, 0.0])
    np.testing.assert_allclose(m.geometry.r_transom, [2.0 - 4.0, 0.0, 0.0])


@pytest.mark.parametrize("viscous", [True, False])
def test_planing_acts_only_in_contact_and_only_when_enabled(model_config, viscous):
    """At a state whose body axis is 2.5 deg off the cavity axis the transom is in the wall:
    the enabled model has a planing force (lift against the wall and, with the viscous term,
    a drag along -b1), the disabled one none, and every other load is the same."""

    from supercav_cli.model.params import PlaningParams
    from supercav_cli.model.vehicle import VehicleModel

    y = np.zeros(len(STATE))
    a = math.radians(2.5)
    y[VEL] = [85.0 * math.cos(a), 0.0, 85.0 * math.sin(a)]  # w > 0: flow from below
    y[STATE.index("q0")] = 1.0
    u = np.array([17000.0, 0.0, 0.0, 0.0, 0.0])
    on = VehicleModel(_params(model_config, planing=PlaningParams(True, viscous, 1e-3, 1.0)))
    off = VehicleModel(_params(model_config, planing=PlaningParams(False, viscous, 1e-3, 1.0)))
    e_on, e_off = on.evaluate(y, u), off.evaluate(y, u)
    i = on.component_names.index("planing")
    assert float(e_on["h_p"]) > 0 and float(e_on["alpha_p"]) > on.alpha_p_critical
    alpha_p, h_p = (float(x) for x in on.contact(y, u))  # the function constraints use
    assert (alpha_p, h_p) == (float(e_on["alpha_p"]), float(e_on["h_p"]))
    assert np.linalg.norm(e_on["forces"][i]) > 100.0 and np.linalg.norm(e_on["moments"][i]) > 10
    np.testing.assert_array_equal(e_off["forces"][i], 0.0)
    np.testing.assert_array_equal(e_off["moments"][i], 0.0)
    others = [k for k in range(len(on.component_names)) if k != i]
    np.testing.assert_allclose(e_on["forces"][others], e_off["forces"][others], rtol=1e-14)
    if viscous:
        assert e_on["forces"][i][0] < -1.0  # the wetted area's friction, along -b1
    else:
        assert abs(e_on["forces"][i][0]) < 1e-9  # the pressure force is normal to b1
    # the moment about the CG is the transom's moment plus r_transom x force
    r = on.geometry.r_transom
    lever = np.cross(r, e_on["forces"][i])
    assert np.linalg.norm(e_on["moments"][i] - lever) < np.linalg.norm(e_on["moments"][i])
