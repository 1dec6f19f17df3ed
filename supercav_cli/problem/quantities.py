"""Named scalar quantities of (y, u) that constraints in maneuver YAML files may refer to."""

import casadi as ca

from supercav_cli.model.rotation import euler_321
from supercav_cli.model.states import STATE


# derived quantities with their units, besides the states and controls
DERIVED = {"depth": "m", "speed": "m/s", "alpha_p": "rad", "h_p": "m", "psi": "rad",
           "theta": "rad", "phi": "rad", "sigma": "1", "gas_mass_flow": "kg/s"}
# derived quantities that only a ventilated cavity has
VENTILATED = ("gas_mass_flow",)


def _ventilated(model):
    """The model has a ventilated cavity (its gas flow is a control)."""
    return "ventilation" in model.control_names


def quantity_names(model):
    return list(model.state_names) + list(model.control_names) + [
        name for name in DERIVED if _ventilated(model) or name not in VENTILATED]


def quantity_function(model, name):
    """ca.Function (y, u) -> scalar for a named quantity; KeyError for an unknown name."""
    y = ca.MX.sym("y", model.n_states)
    u = ca.MX.sym("u", model.n_controls)
    if name in model.state_names:
        expr = y[model.state_names.index(name)]
    elif name in model.control_names:
        expr = u[model.control_index(name)]
    elif name == "depth":
        expr = -y[STATE.index("z")]
    elif name == "speed":
        expr = ca.norm_2(y[STATE.slices("velocity")])
    elif name in ("alpha_p", "h_p"):
        alpha_p, h_p = model.contact(y, u)
        expr = alpha_p if name == "alpha_p" else h_p
    elif name == "sigma":
        expr = model.sigma_function(y, u)
    elif name == "gas_mass_flow" and _ventilated(model):
        from supercav_cli.model.gas import gas_mass_flow

        expr = gas_mass_flow(model, y, u)
    elif name in ("psi", "theta", "phi"):
        expr = euler_321(y[STATE.slices("attitude")])[("psi", "theta", "phi").index(name)]
    else:
        raise KeyError(name)
    # the output is named "value": a quantity may share its name with an input (u, y)
    return ca.Function(name, [y, u], [expr], ["y", "u"], ["value"])
