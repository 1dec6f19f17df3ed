"""The ventilated cavity's gas as an inventory (issue 31, part 1; docs/cavity-physics.md 2.1).

The ventilated model of model/cavitation.py sets sigma from the gas flow at once: the steady
balance of the leakage law. Here the gas in the cavity is a quantity that takes time to
fill:

    m   = rho_g V_c(sigma),        rho_g = (p_c - p_v) / (R T),   p_c = p_inf - sigma q
    m'  = rho_g (Q - Q_leak(sigma))          Q: the control 'ventilation' (m^3/s at p_c)
    Q_leak = C_Q(sigma) V d_N^2              the leakage law of model/cavitation.py

with the cavity volume of the Munzer-Reichardt shape

    V_c = k_V S_max l_c,   k_V = int_0^1 [4u(1 - u)]^(2/2.4) du = 4^(5/6) B(11/6, 11/6).

The state is sigma itself (the pressure follows from it): m depends on sigma and, through
p_inf and q, on the depth and speed, so that

    sigma' = (m' - dm/dy . y') / (dm/dsigma).

In steady flight with Q = Q_leak(sigma) nothing changes: the algebraic model is this one's
steady state. Linearized about it, sigma relaxes with the filling time constant

    tau = (dm/dsigma) / (rho_g dQ_leak/dsigma)          (both negative)

about 1.8 s at 20 m and 85 m/s. The gas blown comes from a supply the vehicle carries: with a
``supply`` its mass falls by the gas blown, m_blown' = rho_g Q. Used by flights
(`supercav fly` with physics.gas: inventory, benchmarks/gas_inventory.py), not by the
planner: a plan still uses the algebraic cavity and a constant mass.
"""

import math

import casadi as ca

from supercav_cli.model import cavitation, cavity

GAS_CONSTANT = 287.05  # J / (kg K), dry air
GAS_TEMPERATURE = 293.15  # K: the gas in the cavity is isothermal at 20 C
VOLUME_FACTOR = 4 ** (5 / 6) * math.gamma(11 / 6) ** 2 / math.gamma(11 / 3)


def cavity_volume(cavitator_diameter, sigma, cd0):
    """V_c (m^3) of the Munzer-Reichardt cavity at sigma: k_V S_max l_c."""
    d_max = cavity.cavity_max_diameter(cavitator_diameter, sigma, cd0)
    return VOLUME_FACTOR * math.pi / 4 * d_max**2 * cavity.cavity_length(
        cavitator_diameter, sigma, cd0)


def gas_density(p_cavity, p_vapour, temperature):
    """rho_g (kg/m^3) of the air in the cavity: its partial pressure p_c - p_v."""
    return (p_cavity - p_vapour) / (GAS_CONSTANT * temperature)


def leakage_flow(sigma, sigma_v, speed, cavitator_diameter, cd0, gamma):
    """Q_leak (m^3/s at cavity pressure) that leaves a cavity at sigma (the leakage law)."""
    return cavitation.ventilation_coefficient(sigma, sigma_v, cd0, gamma) * speed * \
        cavitator_diameter**2


def cavity_gas_density(model, y, sigma, temperature=GAS_TEMPERATURE):
    """rho_g (kg/m^3) of the gas in a ventilated cavity at ``sigma``: p_c = p_inf - sigma q
    at the state y's depth and cavitator speed (expressions of y)."""
    c = model.cavitation
    p_c = model.ambient_pressure(y) - sigma * cavitation.dynamic_pressure(
        model.cavitator_speed(y), model.rho)
    return gas_density(p_c, c.vapour_pressure, temperature)


def gas_mass_flow(model, y, u, temperature=GAS_TEMPERATURE):
    """rho_g Q (kg/s): the gas the control 'ventilation' (Q, m^3/s at cavity pressure)
    blows, at the model's own sigma (the algebraic cavity's, in balance with Q); its
    integral over a maneuver is the gas the vehicle's supply gives (the quantity
    gas_mass_flow of a maneuver's constraints: a finite supply)."""
    return cavity_gas_density(model, y, model.sigma_function(y, u), temperature) * \
        u[model.control_index("ventilation")]


# the supply runs out over its last this much gas (kg): the flow falls linearly to zero at
# the empty supply, so that it is never overdrawn and the integrator meets no jump
SUPPLY_CUTOFF = 0.01


class GasInventory:
    """Flight dynamics of a ventilated VehicleModel with the gas as states:
    ``dynamics(y_aug, u)`` with y_aug = [y; sigma] (and the gas blown so far, kg, when a
    ``supply`` in kg is carried: the vehicle's mass falls by it, the configured mass being
    the vehicle with its full supply; the flow stops when the supply is used up; the CG and
    the inertia stay as configured). ``mass(y, sigma)``: the cavity's gas (kg);
    ``time_constant(y, sigma)``: the filling time constant (s) of the linearization at fixed
    y (module docstring); ``start(y, u)``: the extra states in balance with the flow."""

    def __init__(self, model, temperature=GAS_TEMPERATURE, supply=None):
        c = model.cavitation
        if c is None or c.cavity_pressure != "ventilated":
            raise ValueError("the gas inventory needs a ventilated cavity "
                             "(environment.cavitation.cavity_pressure: ventilated)")
        self.model, self.temperature, self.supply = model, temperature, supply
        self.n_extra = 1 if supply is None else 2
        d_n = model.params.vehicle.cavitator_diameter
        y = ca.SX.sym("y", model.n_states)
        s = ca.SX.sym("sigma")
        blown = ca.SX.sym("blown")
        u = ca.SX.sym("u", model.n_controls)
        speed = model.cavitator_speed(y)
        p_inf = model.ambient_pressure(y)
        rho_g = cavity_gas_density(model, y, s, temperature)
        mass = rho_g * cavity_volume(d_n, s, model.cd0)
        sigma_v = cavitation.cavitation_number(p_inf, c.vapour_pressure, speed, model.rho)
        leak = leakage_flow(s, sigma_v, speed, d_n, model.cd0, c.leakage_coefficient)
        flow = u[model.control_index("ventilation")]
        if supply is None:
            ydot = model.derivative(y, u, sigma=s)
        else:
            flow = flow * ca.fmin(ca.fmax((supply - blown) / SUPPLY_CUTOFF, 0.0), 1.0)
            ydot = model.derivative(y, u, sigma=s, mass=model.mass - blown)
        mass_rate = rho_g * (flow - leak)
        sdot = (mass_rate - ca.jacobian(mass, y) @ ydot) / ca.jacobian(mass, s)
        rates = [ydot, sdot] + ([] if supply is None else [rho_g * flow])
        extra = [s] + ([] if supply is None else [blown])
        self.dynamics = ca.Function("gas_dynamics", [ca.vertcat(y, *extra), u],
                                    [ca.cse(ca.vertcat(*rates))], ["y", "u"], ["ydot"])
        self.mass = ca.Function("gas_mass", [y, s], [mass], ["y", "sigma"], ["mass"])
        tau = ca.jacobian(mass, s) / (rho_g * ca.jacobian(leak, s))
        self.time_constant = ca.Function("filling_time_constant", [y, s], [tau],
                                         ["y", "sigma"], ["tau"])
        self.leakage = ca.Function("leakage_flow", [y, s], [leak], ["y", "sigma"], ["q"])

    def start(self, y, u):
        """The extra states at the start: sigma in balance with the flow (the algebraic
        cavity's), nothing blown yet."""
        sigma = float(self.model.sigma_function(y, u))
        return [sigma] if self.supply is None else [sigma, 0.0]
