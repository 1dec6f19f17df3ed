"""The validated model config as the model's plain parameters (model/params.py), in SI."""

import math

import numpy as np

from supercav_cli.model.params import (ActuatorParams, CavitationParams, EnvironmentParams,
                                       FinParams,
                                       FinTableParams, LinearFinParams, ModelParams,
                                       PlaningParams, VehicleParams)


def model_params(cfg):
    """ModelParams of a config.schema.ModelConfig."""
    veh, env = cfg.vehicle, cfg.environment
    coeff = veh.fins.coefficients
    if coeff.model == "linear":
        fin_coefficients = LinearFinParams(coeff.linear.normal_slope, coeff.linear.axial)
    else:
        t = coeff.table
        shape = (len(t.alpha_deg), len(t.immersion))
        side = np.zeros(shape) if t.side is None else np.asarray(t.side, float)
        fin_coefficients = FinTableParams(np.radians(t.alpha_deg), np.asarray(t.immersion),
                                          np.asarray(t.axial, float), side,
                                          np.asarray(t.normal, float), coeff.rank_tolerance)
    lo, hi, rate = cfg.control_limits()
    p = veh.planing
    vehicle = VehicleParams(
        length=veh.length, diameter=veh.diameter, mass=veh.mass, cg_from_nose=veh.cg_from_nose,
        inertia=(veh.inertia.xx, veh.inertia.yy, veh.inertia.zz),
        thrust_from_nose=veh.thrust_from_nose, cavitator_diameter=veh.cavitator.diameter,
        cavitator_from_nose=veh.cavitator.from_nose, fin_span=veh.fins.span,
        fin_root_from_nose=veh.fins.root_from_nose,
        fins=tuple(FinParams(f.name, math.radians(f.roll_deg), tuple(f.mixing.items()))
                   for f in veh.fins.layout),
        fin_coefficients=fin_coefficients,
        planing=PlaningParams(p.enabled, p.viscous, p.activation_width, p.max_wetted_length,
                             p.offset_smoothing),
        actuators=ActuatorParams(tuple(cfg.control_names()), lo, hi, rate))
    cav = env.cavitation
    cavitation = None if cav.model == "fixed" else CavitationParams(
        cav.cavity_pressure, cav.depth, cav.atmospheric_pressure, cav.vapour_pressure,
        cfg.trim.speed, cav.sigma_min, cav.sigma_max, cav.ventilation.leakage_coefficient,
        cav.min_submergence)
    environment = EnvironmentParams(env.water_density, env.gravity, env.kinematic_viscosity,
                                    env.cavitation_number, env.cavitator_drag_coefficient,
                                    cavitation, cav.memory, cav.buoyancy)
    return ModelParams(vehicle, environment)


def build_model(cfg):
    """The VehicleModel of a model config."""
    from supercav_cli.model.vehicle import VehicleModel

    return VehicleModel(model_params(cfg))


def cavity_clearance(vehicle, environment, sigma=None):
    """(cavity diameter at the transom, hull diameter) in straight flight at ``sigma``
    (default: the environment's): the cavity encloses the body when the first exceeds the
    second. ``vehicle``, ``environment``: config.schema models."""
    from supercav_cli.model import cavity

    sigma = environment.cavitation_number if sigma is None else sigma
    cd0 = environment.cavitator_drag_coefficient
    d_n = vehicle.cavitator.diameter
    d_max = float(cavity.cavity_max_diameter(d_n, sigma, cd0))
    length = float(cavity.cavity_length(d_n, sigma, cd0))
    xi = vehicle.length - vehicle.cavitator.from_nose
    if length <= xi:  # the cavity closes before the transom
        return 0.0, vehicle.diameter
    return float(cavity.cavity_diameter(xi, d_max, length)), vehicle.diameter


def largest_covering_sigma(vehicle, environment):
    """The largest cavitation number at which the cavity still encloses the body (bisection;
    the cavity shrinks as sigma grows). 0 if even a tiny sigma does not."""
    lo, hi = 1e-6, 1.0
    covers = lambda s: cavity_clearance(vehicle, environment, s)[0] > vehicle.diameter  # noqa: E731
    if not covers(lo):
        return 0.0
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if covers(mid) else (lo, mid)
    return lo


def flight_path_check(model, mcfg):
    """What the flight check asks of a flight's path (solve/verify.PathLimits): the no-contact
    constraint as the maneuver asks for it, the model's sigma band and submergence, and the
    maneuver's own path, event, integral and terminal constraints (declared_bounds)."""
    from supercav_cli.solve.verify import PathLimits

    nc, v = mcfg.no_contact, mcfg.verification
    limits = PathLimits(nc.kind if nc.enabled else None, v.sigma, v.position,
                        declared_bounds(model, mcfg))
    return lambda trajectory, flown: limits.checks(model, trajectory, flown)


def quantity_slack(model, name, verification):
    """(slack, unit) of a quantity on a flight: the flight's own error in it, as the
    verification tolerances allow it (positions, velocities, rates, attitude angles; sigma
    its band's slack), none for a control (flown exactly as stored)."""
    v = verification
    attitude = math.radians(v.attitude_deg)
    kinds = {"x": (v.position, "m"), "y": (v.position, "m"), "z": (v.position, "m"),
             "depth": (v.position, "m"), "h_p": (v.position, "m"),
             "u": (v.velocity, "m/s"), "v": (v.velocity, "m/s"), "w": (v.velocity, "m/s"),
             "speed": (v.velocity, "m/s"),
             "p": (v.rate, "rad/s"), "q": (v.rate, "rad/s"), "r": (v.rate, "rad/s"),
             "psi": (attitude, "rad"), "theta": (attitude, "rad"), "phi": (attitude, "rad"),
             "alpha_p": (attitude, "rad"), "sigma": (v.sigma, "")}
    kinds.update({f"q{i}": (attitude / 2, "") for i in range(4)})  # |dq| ~ angle / 2
    if name in model.control_names:
        return 0.0, ""
    if name == "gas_mass_flow":  # rho_g moves with the depth: rho g dz / (R T) at most Q
        from supercav_cli.model.gas import GAS_CONSTANT, GAS_TEMPERATURE

        q_max = float(model.control_upper[model.control_index("ventilation")])
        return (model.rho * model.g * v.position / (GAS_CONSTANT * GAS_TEMPERATURE) * q_max,
                "kg/s")
    return kinds[name]


def declared_bounds(model, mcfg):
    """The maneuver's path, event, integral and terminal constraints as flight checks
    (solve/verify.DeclaredBound): a control's bound to 1e-6 of the limit (IPOPT's bounds
    hold to its tolerance), any other quantity's within the flight's own error in it
    (quantity_slack), an integral's within that slack per second of the flight."""
    from supercav_cli.solve.verify import DeclaredBound

    out = []
    for section in ("path", "events", "integrals", "terminal"):
        for k, b in enumerate(getattr(mcfg, section)):
            lo, hi = b.si()
            slack, unit = quantity_slack(model, b.quantity, mcfg.verification)
            slack += 1e-6 * max(1.0, *(abs(x) for x in (lo, hi) if np.isfinite(x)))
            out.append(DeclaredBound(section, k, b.quantity, lo, hi, slack, unit,
                                     getattr(b, "s", None)))
    return tuple(out)

