"""The state vector, declared once: name, unit, scale and meaning of each of the 13 states.

Everything that needs a state's position, unit or scale (the model, the transcription, the
HDF5 files, readers, figures, diagnostics) asks ``STATE`` instead of writing an index.

Scales are typical magnitudes: the optimizer works on y / scale (AeroSandbox-style "every
variable has a scale"), which keeps the NLP well conditioned.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Quantity:
    name: str
    unit: str
    scale: float
    description: str


class StateVector:
    """An ordered set of quantities with named groups (contiguous slices): the states
    (``STATE``) and the delayed cavity's memory quantities (model/vehicle.py ``MEMORY``)."""

    def __init__(self, quantities, groups):
        self.quantities = tuple(quantities)
        self.names = tuple(q.name for q in self.quantities)
        self.units = tuple(q.unit for q in self.quantities)
        self.scales = tuple(q.scale for q in self.quantities)
        self._index = {q.name: i for i, q in enumerate(self.quantities)}
        self.groups = {name: slice(self._index[first], self._index[last] + 1)
                       for name, (first, last) in groups.items()}

    def __len__(self):
        return len(self.quantities)

    def index(self, name):
        return self._index[name]

    def unit(self, name):
        return self.quantities[self._index[name]].unit

    def slices(self, *groups):
        """The slices of the named groups, e.g. STATE.slices("position", "attitude")."""
        out = tuple(self.groups[g] for g in groups)
        return out[0] if len(out) == 1 else out

    def indices(self, *names):
        return tuple(self._index[n] for n in names)


STATE = StateVector([
    Quantity("u", "m/s", 100.0, "velocity of the CG along b1 (forward)"),
    Quantity("v", "m/s", 10.0, "velocity of the CG along b2 (lateral)"),
    Quantity("w", "m/s", 10.0, "velocity of the CG along b3 (up in level flight)"),
    Quantity("p", "rad/s", 10.0, "roll rate about b1"),
    Quantity("q", "rad/s", 1.0, "pitch rate about b2"),
    Quantity("r", "rad/s", 1.0, "yaw rate about b3"),
    Quantity("x", "m", 100.0, "inertial position e1"),
    Quantity("y", "m", 100.0, "inertial position e2"),
    Quantity("z", "m", 100.0, "inertial position e3 (up; depth = -z)"),
    Quantity("q0", "1", 1.0, "attitude quaternion, scalar part"),
    Quantity("q1", "1", 1.0, "attitude quaternion, vector part along b1/e1"),
    Quantity("q2", "1", 1.0, "attitude quaternion, vector part along b2/e2"),
    Quantity("q3", "1", 1.0, "attitude quaternion, vector part along b3/e3"),
], groups={"velocity": ("u", "w"), "rate": ("p", "r"), "position": ("x", "z"),
           "attitude": ("q0", "q3"), "quaternion_vector": ("q1", "q3")})


def shown_name(name):
    """A control's or fin's name as tables and figures write it: "rudder 2" (stored
    "rudder_2")."""
    return name.replace("_", " ")


def control_unit(name):
    """Unit of a control: the thrust in N, the ventilation gas flow in m^3/s (at cavity
    pressure), every angle (cavitator, fin channels) in rad."""
    return {"thrust": "N", "ventilation": "m^3/s"}.get(name, "rad")


# derived outputs along a trajectory (model.vehicle.trajectory_outputs): unit, meaning
OUTPUTS = {
    "depth": ("m", "depth below the start, -z"),
    "psi": ("rad", "3-2-1 Euler angle: heading (yaw)"),
    "theta": ("rad", "3-2-1 Euler angle: pitch, positive nose down"),
    "phi": ("rad", "3-2-1 Euler angle: roll"),
    "alpha_p": ("rad", "angle between the body axis and the cavity axis"),
    "alpha_p_critical": ("rad", "alpha_p at which the transom touches the cavity wall"),
    "h_p": ("m", "transom immersion in the cavity wall (> 0: contact)"),
    "quaternion_norm": ("1", "|q|"),
    "h_p_delayed": ("m", "transom immersion in the delayed (Logvinovich) cavity (> 0: contact)"),
    "alpha_p_delayed": ("rad", "angle between the body axis and the delayed cavity's axis"),
    "sigma": ("1", "cavitation number (p_inf - p_c) / (rho V^2 / 2) at the cavitator"),
    "cavity_pressure": ("Pa", "cavity pressure p_c (the fixed-sigma model: none, NaN)"),
}
