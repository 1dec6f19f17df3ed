"""The ventilated cavity's gas as an inventory (issue 31, model/gas.py) against formulas
written out here: the Munzer-Reichardt volume, the steady state (the algebraic model), the
filling time constant of the linearization against a step response of the gas balance
integrated here, and the model's sigma rate after a step in the gas flow."""

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from supercav_cli.model.gas import VOLUME_FACTOR, GasInventory, cavity_volume

R_AIR, T_GAS = 287.05, 293.15
STATE_Z = 8  # z in the state vector (u v w p q r x y z q0..q3)


@pytest.fixture(scope="module")
def ventilated():
    from supercav_cli.config.loader import load_model_config
    from supercav_cli.config.physics import build_model
    from supercav_cli.run.staged import trim

    cfg = load_model_config("ventilated.yaml")
    model = build_model(cfg)
    return cfg, model, trim(cfg, model), GasInventory(model)


def test_the_volume_factor_and_the_cavity_volume():
    f = lambda u: (4 * u * (1 - u)) ** (2 / 2.4)  # noqa: E731
    assert VOLUME_FACTOR == pytest.approx(quad(f, 0, 1)[0], rel=1e-10)
    sigma, cd0, d_n = 0.02, 0.82, 0.07
    cd = cd0 * (1 + sigma)
    d_max = d_n * math.sqrt(cd / sigma)
    l_c = d_n * math.sqrt(cd * math.log(1 / sigma)) / sigma
    radius = lambda x: d_max / 2 * (1 - (2 * x / l_c - 1) ** 2) ** (1 / 2.4)  # noqa: E731
    by_sections = quad(lambda x: math.pi * radius(x) ** 2, 0, l_c)[0]
    assert float(cavity_volume(d_n, sigma, cd0)) == pytest.approx(by_sections, rel=1e-8)
    assert by_sections == pytest.approx(0.713, abs=0.001)  # m^3 at sigma 0.02


class Balance:
    """The gas balance at the trim's depth and speed, written out from the formulas (docs):
    m = rho_g V_c, rho_g = (p_c - p_v) / (R T), Q_leak from the leakage law."""

    def __init__(self, cfg, speed, depth=None):
        env = cfg.environment
        c = env.cavitation
        depth = c.depth if depth is None else depth
        self.rho, self.q = env.water_density, 0.5 * env.water_density * speed**2
        self.p_inf = c.atmospheric_pressure + self.rho * env.gravity * depth
        self.p_v, self.gamma = c.vapour_pressure, c.ventilation.leakage_coefficient
        self.cd0, self.d_n, self.speed = env.cavitator_drag_coefficient, \
            cfg.vehicle.cavitator.diameter, speed
        self.sigma_v = (self.p_inf - self.p_v) / self.q

    def density(self, s):
        return (self.p_inf - s * self.q - self.p_v) / (R_AIR * T_GAS)

    def volume(self, s):
        cd = self.cd0 * (1 + s)
        d_max = self.d_n * math.sqrt(cd / s)
        return VOLUME_FACTOR * math.pi / 4 * d_max**2 * self.d_n * math.sqrt(
            cd * math.log(1 / s)) / s

    def mass(self, s):
        return self.density(s) * self.volume(s)

    def leak(self, s):
        k = self.gamma * math.pi / 4 * self.cd0
        return k * (1 + s) / s * (self.sigma_v / s - 1) * self.speed * self.d_n**2

    def rate(self, s, flow, h=1e-7):
        """sigma' at fixed depth and speed: m' / (dm/dsigma)."""
        dm = (self.mass(s + h) - self.mass(s - h)) / (2 * h)
        return self.density(s) * (flow - self.leak(s)) / dm

    def time_constant(self, s, h=1e-7):
        dm = (self.mass(s + h) - self.mass(s - h)) / (2 * h)
        dq = (self.leak(s + h) - self.leak(s - h)) / (2 * h)
        return dm / (self.density(s) * dq)


def test_the_steady_cavity_is_the_algebraic_one(ventilated):
    cfg, model, tr, gas = ventilated
    s0 = float(model.sigma_function(tr.state, tr.controls))
    assert s0 == pytest.approx(cfg.environment.cavitation_number, rel=1e-6)
    rhs = np.array(gas.dynamics(np.append(tr.state, s0), tr.controls).full()).ravel()
    np.testing.assert_allclose(rhs[:-1], np.array(model.dynamics(tr.state, tr.controls)
                                                  .full()).ravel(), atol=1e-9)
    assert abs(rhs[-1]) < 1e-9  # the gas flow of the trim holds its sigma
    flow = tr.controls[model.control_index("ventilation")]
    assert float(gas.leakage(tr.state, s0)) == pytest.approx(flow, rel=1e-6)
    balance = Balance(cfg, float(np.linalg.norm(tr.state[:3])))
    assert float(gas.mass(tr.state, s0)) == pytest.approx(balance.mass(s0), rel=1e-9)
    assert balance.mass(s0) == pytest.approx(1.92, abs=0.01)  # kg of air at 20 m


def test_the_filling_time_constant_against_a_step_in_the_gas_flow(ventilated):
    cfg, model, tr, gas = ventilated
    s0 = float(model.sigma_function(tr.state, tr.controls))
    balance = Balance(cfg, float(np.linalg.norm(tr.state[:3])))
    tau = float(gas.time_constant(tr.state, s0))
    assert tau == pytest.approx(balance.time_constant(s0), rel=1e-6)
    assert tau == pytest.approx(1.80, abs=0.01)  # s, at 20 m and 85 m/s
    # a 1 % step in the flow: sigma falls to its new balance, 63.2 % of the way after tau
    flow = 1.01 * tr.controls[model.control_index("ventilation")]
    end = float(model.sigma_function(tr.state, np.where(
        np.arange(model.n_controls) == model.control_index("ventilation"), flow, tr.controls)))
    sol = solve_ivp(lambda t, s: [balance.rate(s[0], flow)], (0, 5 * tau), [s0], rtol=1e-11,
                    atol=1e-14, dense_output=True)
    assert sol.y[0, -1] == pytest.approx(end, abs=1e-2 * abs(end - s0))
    t = np.linspace(0, 3 * tau, 30001)
    share = (s0 - sol.sol(t)[0]) / (s0 - end)
    t63 = t[np.argmax(share >= 1 - math.exp(-1))]
    assert t63 == pytest.approx(tau, rel=0.01)  # linear to 1 %: the step is small
    # the model's own sigma rate at the start of the step (the vehicle still in trim)
    u = tr.controls.copy()
    u[model.control_index("ventilation")] = flow
    rate = np.array(gas.dynamics(np.append(tr.state, s0), u).full()).ravel()[-1]
    assert rate == pytest.approx(balance.rate(s0, flow), rel=1e-6)
    assert rate == pytest.approx(-(s0 - end) / tau, rel=0.02)


def test_a_dive_at_constant_flow_moves_sigma_by_the_chain_rule(ventilated):
    """Out of trim, sinking and slowing: sigma' = (m' - dm/ddepth depth' - dm/dV V_N') /
    (dm/dsigma), the partials of the balance written out here and the vehicle's rates from
    its own dynamics."""
    from supercav_cli.model.rotation import rotation_matrix
    from supercav_cli.model.states import STATE

    cfg, model, tr, gas = ventilated
    y = tr.state.copy()
    y[STATE.index("w")] -= 2.0  # a body velocity down: the vehicle sinks, out of balance
    y[STATE.index("z")] = -3.0  # 3 m below the trim's depth
    u = tr.controls.copy()
    s = 0.021
    rhs = np.array(gas.dynamics(np.append(y, s), u).full()).ravel()
    ydot = rhs[:-1]
    v = y[STATE.slices("velocity")]  # the rates are zero: the cavitator moves with v
    speed = float(np.linalg.norm(v))
    # d|v_N|/dt of v_N = v + omega x r_N: the pitch acceleration swings the cavitator too
    v_n_rate = ydot[STATE.slices("velocity")] + np.cross(ydot[STATE.slices("rate")],
                                                         model.geometry.r_cavitator)
    speed_rate = float(v @ v_n_rate) / speed
    rot = np.array(rotation_matrix(ca.DM(y[STATE.slices("attitude")])).full())
    depth = cfg.environment.cavitation.depth + 3.0
    depth_rate = -float((rot @ v)[2])
    assert depth_rate > 0 and abs(ydot[STATE.index("z")] + depth_rate) < 1e-9

    def mass(sg, dp, sp):
        return Balance(cfg, sp, dp).mass(sg)

    h = 1e-6
    dm_ds = (mass(s + h, depth, speed) - mass(s - h, depth, speed)) / (2 * h)
    dm_dd = (mass(s, depth + 1e-3, speed) - mass(s, depth - 1e-3, speed)) / 2e-3
    dm_dv = (mass(s, depth, speed + 1e-4) - mass(s, depth, speed - 1e-4)) / 2e-4
    b = Balance(cfg, speed, depth)
    inflow = b.density(s) * (u[model.control_index("ventilation")] - b.leak(s))
    expected = (inflow - dm_dd * depth_rate - dm_dv * speed_rate) / dm_ds
    assert rhs[-1] == pytest.approx(expected, rel=1e-5)
    # the vehicle flies with the state's sigma, not with the balance of the gas flow: the
    # cavitator's drag coefficient C_D0 (1 + sigma) at sigma = 0.021, not at the trim's 0.02
    ys, us = ca.SX.sym("y", len(y)), ca.SX.sym("u", len(u))
    at_state = ca.Function("f", [ys, us], [model.derivative(ys, us, sigma=s)])
    np.testing.assert_allclose(ydot, np.array(at_state(y, u).full()).ravel(), rtol=1e-12)
    assert not np.allclose(ydot, np.array(model.dynamics(y, u).full()).ravel(), rtol=1e-6)


def test_a_cavity_without_ventilation_has_no_gas_inventory(model):
    with pytest.raises(ValueError, match="ventilated cavity"):
        GasInventory(model)


def test_a_flight_of_the_trim_in_the_gas_world_keeps_its_sigma(ventilated):
    """solve/verify.fly with a state the plan does not have: the trimmed cruise, flown with
    sigma as the gas balance's state, stays the algebraic flight and keeps its sigma."""
    from supercav_cli.problem.maneuvers import trim_guess
    from supercav_cli.solve.verify import Simulator, fly

    cfg, model, tr, gas = ventilated
    plan = trim_guess(model, tr, np.linspace(0, 1, 6), 1.0)
    s0 = float(model.sigma_function(tr.state, tr.controls))
    flown = fly(plan, Simulator(gas.dynamics, 1e-10, compiled=False), extra=s0)
    algebraic = fly(plan, Simulator(model.dynamics, 1e-10, compiled=False))
    assert flown.shape == (len(plan.states), len(tr.state) + 1)
    np.testing.assert_allclose(flown[:, -1], s0, atol=1e-9)
    np.testing.assert_allclose(flown[:, :-1], algebraic, atol=1e-7)


def test_a_lighter_vehicle_rises_by_the_weight_it_lost(ventilated):
    """At the trim, with m' < m: every force but gravity is the trim's, so the net force is
    (m - m') g upwards and the vertical acceleration (m - m') g / m'."""
    from supercav_cli.model.rotation import rotation_matrix
    from supercav_cli.model.states import STATE

    cfg, model, tr, gas = ventilated
    ys, us = ca.SX.sym("y", len(tr.state)), ca.SX.sym("u", len(tr.controls))
    lighter = model.mass - 12.0
    f = ca.Function("f", [ys, us], [model.derivative(ys, us, mass=lighter)])
    v_dot = np.array(f(tr.state, tr.controls).full()).ravel()[STATE.slices("velocity")]
    rot = np.array(rotation_matrix(ca.DM(tr.state[STATE.slices("attitude")])).full())
    assert (rot @ v_dot)[2] == pytest.approx(12.0 * cfg.environment.gravity / lighter, rel=1e-6)


def test_the_supply_falls_by_the_gas_blown_and_runs_out(ventilated):
    """The trimmed cruise flown 1 s with a 20 kg supply: the gas blown is rho_g Q t (the
    cavity stays in balance to first order); with 0.5 kg the flow stops when it is used up."""
    from supercav_cli.problem.maneuvers import trim_guess
    from supercav_cli.solve.verify import Simulator, fly

    cfg, model, tr, _ = ventilated
    plan = trim_guess(model, tr, np.linspace(0, 1, 11), 1.0)
    s0 = float(model.sigma_function(tr.state, tr.controls))
    flow = tr.controls[model.control_index("ventilation")]
    balance = Balance(cfg, float(np.linalg.norm(tr.state[:3])))
    for supply, expected in ((20.0, balance.density(s0) * flow * 1.0), (0.5, 0.5)):
        gas = GasInventory(model, supply=supply)
        flown = fly(plan, Simulator(gas.dynamics, 1e-9, compiled=False),
                    extra=gas.start(tr.state, tr.controls))
        assert flown.shape[1] == len(tr.state) + 2
        assert flown[-1, -1] == pytest.approx(expected, rel=2e-3)
    assert balance.density(s0) * flow > 0.5  # the 0.5 kg supply is used up within the second


def test_the_gas_mass_flow_quantity_is_rho_g_times_the_flow(ventilated):
    """gas_mass_flow (the quantity of a finite-supply constraint) at the trim and 10 m deeper
    is rho_g Q with rho_g from the formulas here, at the model's sigma there."""
    from supercav_cli.problem.quantities import quantity_function

    cfg, model, tr, _ = ventilated
    f = quantity_function(model, "gas_mass_flow")
    flow = tr.controls[model.control_index("ventilation")]
    speed = float(np.linalg.norm(tr.state[:3]))
    for dz in (0.0, 10.0):
        y = np.array(tr.state, float)
        y[STATE_Z] -= dz
        s = float(model.sigma_function(y, tr.controls))
        by_hand = Balance(cfg, speed, cfg.environment.cavitation.depth + dz).density(s) * flow
        assert float(f(y, tr.controls)) == pytest.approx(by_hand, rel=1e-6), dz
