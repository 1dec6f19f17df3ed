"""The 6-DOF supercavitating vehicle: state derivative and force breakdown (spec sections 1-6).

Frames: body triad b1 (nose), b2, b3 (up in level flight) at the reference point P = CG, so the
first moment of inertia vanishes and the generalized mass is block-diagonal (spec choice); all
positions below are body components relative to the CG. Inertial e3 points up; depth = -z.

States y (13): model/states.py. Controls: thrust, cavitator, then one per fin-mixing channel
(default: elevator, rudder_2, rudder_4), in the order of ``params.vehicle.actuators.names``.
The model is built from plain parameters (model/params.py), never from a config object.
"""

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.model import cavitation, cavity, fins, planing
from supercav_cli.model.params import LinearFinParams, ModelParams
from supercav_cli.model.cavitator import cavitator_force
from supercav_cli.model.rotation import quaternion_rate, rotation_matrix
from supercav_cli.model.states import STATE, Quantity, StateVector


# What a cavity section remembers of its formation, the memory quantities m of the delayed
# cavity (VehicleModel.memory_quantities): the cavitator's inertial position r_N and velocity
# v_N and sigma then, with the scales the NLP divides them by.
MEMORY = StateVector([
    Quantity("x_N", "m", 100.0, "cavitator position, inertial e1"),
    Quantity("y_N", "m", 100.0, "cavitator position, inertial e2"),
    Quantity("z_N", "m", 100.0, "cavitator position, inertial e3"),
    Quantity("xdot_N", "m/s", 100.0, "cavitator velocity, inertial e1"),
    Quantity("ydot_N", "m/s", 100.0, "cavitator velocity, inertial e2"),
    Quantity("zdot_N", "m/s", 100.0, "cavitator velocity, inertial e3"),
    Quantity("sigma", "1", 0.02, "cavitation number at the cavitator"),
], groups={"r_N": ("x_N", "z_N"), "v_N": ("xdot_N", "zdot_N")})


def _vec(a):
    """A 3-vector as a CasADi column, numeric arrays converted, symbols kept."""
    return ca.DM(a) if isinstance(a, np.ndarray) else a


# the outputs of every breakdown function (the quasi-steady, the delayed, at a given sigma)
BREAKDOWN_OUTPUTS = ["forces", "moments", "immersion", "alpha_p", "h_p", "sigma",
                     "cavity_pressure"]


@dataclass(frozen=True)
class MemoryFunctions:
    """The delayed cavity (environment.cavitation.memory: delayed). Inputs (y, u, then the
    memory quantities m_k per station in ``stations`` order: ``quantities`` at t -
    delays(y)[k])."""

    dynamics: ca.Function
    contact: ca.Function  # -> (alpha_p, h_p)
    immersion: ca.Function  # -> fin immersions
    breakdown: ca.Function  # -> the outputs of VehicleModel.breakdown
    delays: ca.Function  # y -> ages (s) per station
    quantities: ca.Function  # (y, u) -> m (MEMORY): the cavitator's r_N, v_N and sigma
    scale: np.ndarray  # of m, for the NLP (MEMORY.scales)
    stations: tuple


@dataclass(frozen=True)
class Geometry:
    """Reference points relative to the CG (body components, m) and derived sizes."""

    r_thrust: np.ndarray
    r_cavitator: np.ndarray
    r_transom: np.ndarray
    hull_radius: float
    cavitator_area: float
    cavitator_to_transom: float


class VehicleModel:
    """Vehicle + environment physics, symbolic in (y, u); build once, evaluate anywhere."""

    def __init__(self, params: ModelParams):
        self.params = params
        veh, env = params.vehicle, params.environment
        self.mass = veh.mass
        self.inertia = np.diag(veh.inertia)
        self.rho, self.g, self.nu = env.water_density, env.gravity, env.kinematic_viscosity
        self.sigma = env.cavitation_number
        self.control_names = tuple(veh.actuators.names)
        self.state_names = STATE.names

        def at(from_nose):  # axial station measured aft of the nose -> body x relative to CG
            return np.array([veh.cg_from_nose - from_nose, 0.0, 0.0])

        d_n = veh.cavitator_diameter
        self.geometry = Geometry(
            r_thrust=at(veh.thrust_from_nose),
            r_cavitator=at(veh.cavitator_from_nose),
            r_transom=at(veh.length),
            hull_radius=veh.diameter / 2,
            cavitator_area=math.pi * d_n**2 / 4,
            cavitator_to_transom=veh.length - veh.cavitator_from_nose,
        )
        cd0 = self.cd0 = env.cavitator_drag_coefficient
        # the cavity at the configured sigma: everywhere (fixed sigma) or at the trim
        self.cavitator_cd = float(cavity.cavitator_drag_coefficient(self.sigma, cd0))
        self.cavity_max_diameter = float(cavity.cavity_max_diameter(d_n, self.sigma, cd0))
        self.cavity_length = float(cavity.cavity_length(d_n, self.sigma, cd0))
        self.alpha_p_critical = planing.critical_contact_angle(
            self.geometry.cavitator_to_transom, self.geometry.hull_radius,
            self.cavity_max_diameter, self.cavity_length)

        self.cavitation = env.cavitation
        self.cavity_pressure = self.trim_ventilation = None
        if self.cavitation is not None:
            self._reference_cavity(self.cavitation)

        self.fins = []
        for fin in veh.fins:
            span_axis = np.array([0.0, math.cos(fin.roll), math.sin(fin.roll)])
            root = at(veh.fin_root_from_nose) + self.geometry.hull_radius * span_axis
            self.fins.append(fins.FinGeometry(fin.name, fin.roll, root, veh.fin_span,
                                              dict(fin.mixing)))
        self.fin_coefficients = self._coefficient_model(veh.fin_coefficients)
        self.planing = veh.planing
        act = veh.actuators
        self.control_lower, self.control_upper, self.control_rate = (
            np.array(a, float) for a in (act.lower, act.upper, act.rate))
        self._build_functions()

    def _reference_cavity(self, c):
        """The fixed cavity pressure, or the trim's gas flow, that fly the trim (speed
        c.reference_speed, z = 0) at the configured sigma: the trim is the paper's."""
        p_inf = cavitation.ambient_pressure(c.depth, c.atmospheric_pressure, self.rho, self.g)
        dynamic_pressure = cavitation.dynamic_pressure(c.reference_speed, self.rho)
        if c.cavity_pressure == "fixed":
            self.cavity_pressure = p_inf - self.sigma * dynamic_pressure
        else:
            sigma_v = cavitation.cavitation_number(p_inf, c.vapour_pressure,
                                                   c.reference_speed, self.rho)
            c_q = cavitation.ventilation_coefficient(self.sigma, sigma_v, self.cd0,
                                                     c.leakage_coefficient)
            self.trim_ventilation = float(c_q * c.reference_speed
                                          * self.params.vehicle.cavitator_diameter**2)

    @staticmethod
    def _coefficient_model(c):
        if isinstance(c, LinearFinParams):
            return fins.LinearFinCoefficients(c.normal_slope, c.axial)
        return fins.TableFinCoefficients(c.alpha, c.immersion, c.axial, c.side, c.normal,
                                         c.rank_tolerance)

    # ------------------------------------------------------------------ physics
    def control_index(self, name):
        return self.control_names.index(name)

    def fin_deflection(self, fin, u):
        return sum(gain * u[self.control_index(c)] for c, gain in fin.mixing.items())

    def cavitator_speed(self, y):
        """|v_N|, the cavitator's speed through the water (m/s)."""
        v, omega = (y[sl] for sl in STATE.slices("velocity", "rate"))
        return ca.norm_2(v + ca.cross(omega, ca.DM(self.geometry.r_cavitator)))

    def ambient_pressure(self, y):
        """p_inf (Pa) at the reference point's depth (ambient sigma only)."""
        c = self.cavitation
        depth = c.depth - y[STATE.index("z")]
        return cavitation.ambient_pressure(depth, c.atmospheric_pressure, self.rho, self.g)

    def cavitation_state(self, y, u, sigma=None):
        """(sigma, p_c) at the cavitator: the configured numbers (fixed sigma; p_c NaN) or
        expressions of (y, u). The depth is the reference point's (CG), so that the trim's
        sigma is the configured one whatever its pitch (the cavitator is < 4 cm deeper).
        ``sigma``: a ventilated cavity's sigma given (the gas inventory's state, model/gas.py)
        instead of the steady balance with the gas flow."""
        c = self.cavitation
        if c is None:
            return self.sigma, float("nan")
        speed = self.cavitator_speed(y)
        p_inf = self.ambient_pressure(y)
        if sigma is not None:
            return sigma, p_inf - sigma * cavitation.dynamic_pressure(speed, self.rho)
        if c.cavity_pressure == "fixed":
            return (cavitation.cavitation_number(p_inf, self.cavity_pressure, speed, self.rho),
                    self.cavity_pressure)
        sigma_v = cavitation.cavitation_number(p_inf, c.vapour_pressure, speed, self.rho)
        c_q = u[self.control_index("ventilation")] / (
            speed * self.params.vehicle.cavitator_diameter**2)
        sigma = cavitation.sigma_from_ventilation(c_q, sigma_v, self.cd0, c.leakage_coefficient)
        return sigma, p_inf - sigma * cavitation.dynamic_pressure(speed, self.rho)

    def cavity_size(self, sigma):
        """(C_D(0), d_max, l_c) at sigma; the configured numbers when sigma is fixed."""
        if self.cavitation is None:
            return self.cavitator_cd, self.cavity_max_diameter, self.cavity_length
        d_n = self.params.vehicle.cavitator_diameter
        return (cavity.cavitator_drag_coefficient(sigma, self.cd0),
                cavity.cavity_max_diameter(d_n, sigma, self.cd0),
                cavity.cavity_length(d_n, sigma, self.cd0))

    # ------------------------------------------------------------------ delayed cavity
    # The stations whose cavity section has a memory (docs/cavity-physics.md, section 3):
    # the fin roots and the transom, by their distance aft of the cavitator.
    MEMORY_STATIONS = ("fins", "transom")

    def memory_lengths(self):
        """Distance aft of the cavitator (m) of each memory station."""
        fin_x = self.fins[0].root[0] if self.fins else self.geometry.r_transom[0]
        x_n = self.geometry.r_cavitator[0]
        return (float(x_n - fin_x), float(x_n - self.geometry.r_transom[0]))

    def delays(self, y):
        """Age (s) of the section at each memory station: L_k / |v_N(t)| (the section formed
        one advection time earlier, at the present speed)."""
        speed = self.cavitator_speed(y)
        return ca.vertcat(*[length / speed for length in self.memory_lengths()])

    def memory_quantities(self, y, u):
        """The memory quantities m (MEMORY: r_N, v_N inertial and sigma) of the cavitator at
        (y, u)."""
        r_nb = ca.DM(self.geometry.r_cavitator)
        rot = rotation_matrix(y[STATE.slices("attitude")])
        v, w = y[STATE.slices("velocity")], y[STATE.slices("rate")]
        sigma, _ = self.cavitation_state(y, u)
        return ca.vertcat(y[STATE.slices("position")] + rot @ r_nb,
                          rot @ (v + ca.cross(w, r_nb)), sigma)

    def virtual_cavitator(self, y, m, age):
        """The delayed cavity near a station as the model's own cavity shape: (virtual
        cavitator position and aft axis in body components rel. the CG, d_max, l_c) for the
        section formed ``age`` ago, from what it remembers, m = memory_quantities then.

        The section's centre is where the cavitator was, r_N(t - age); its axis the aft
        direction e of the cavitator's velocity then; its size the cavity's at the sigma of
        then. Placing a virtual cavitator at O = r_N(t - age) - |v_N(t - age)| age e puts that
        section at the equivalent distance |v_N| age behind it: in steady straight flight O
        is the cavitator itself and the cavity the quasi-steady one exactly."""
        pos, q4 = y[STATE.slices("position")], y[STATE.slices("attitude")]
        r_n, v_n, sigma_d = m[MEMORY.slices("r_N")], m[MEMORY.slices("v_N")], \
            m[MEMORY.index("sigma")]
        speed = ca.sqrt(ca.sumsqr(v_n) + 1e-12)
        e = -v_n / speed
        origin = r_n - speed * age * e
        rot_t = rotation_matrix(q4).T
        _, d_max, l_c = self.cavity_size(sigma_d)
        return rot_t @ (origin - pos), rot_t @ e, d_max, l_c

    def _risen(self, rot, v_n, cavity_at, delayed):
        """Each station's cavity moved up (inertial e3) by the rise of the section there
        (model/cavity.buoyant_rise). Its age is the advection time from the cavitator at the
        present speed, as ``delays`` has it; the section was formed at the present speed
        (quasi-steady) or at the cavitator's speed then (delayed), and ``cavity_at`` already
        holds its length (of then, for the delayed cavity)."""
        up = rot.T @ ca.DM([0.0, 0.0, 1.0])  # inertial up in body components
        speed = ca.sqrt(ca.sumsqr(v_n) + 1e-12)
        out = {}
        for k, name in enumerate(self.MEMORY_STATIONS):
            origin, axis, d_max, l_c = cavity_at[name]
            age = self.memory_lengths()[k] / speed
            formed_at = speed if delayed is None else \
                ca.sqrt(ca.sumsqr(delayed[k][MEMORY.slices("v_N")]) + 1e-12)
            rise = cavity.buoyant_rise(age, formed_at, l_c, self.g)
            out[name] = (origin + up * rise, axis, d_max, l_c)
        return out

    def loads(self, y, u, delayed=None, sigma=None, mass=None):
        """Forces (body components) and moments about the CG by component, plus diagnostics.
        ``delayed``: None for the quasi-steady cavity, or the memory_quantities at t -
        delays(y) per memory station for the delayed one (fins and transom see their own
        sections). ``sigma``: see cavitation_state. ``mass``: the vehicle's mass when it
        changes (the gas it has blown, model/gas.py), else the configured one."""
        geo = self.geometry
        v, omega, q4 = (y[sl] for sl in STATE.slices("velocity", "rate", "attitude"))
        rot = rotation_matrix(q4)
        thrust = u[self.control_index("thrust")]
        delta_n = u[self.control_index("cavitator")]

        out = {"force": {}, "moment": {}}
        out["sigma"], out["cavity_pressure"] = self.cavitation_state(y, u, sigma)
        cd, d_max, l_c = self.cavity_size(out["sigma"])

        def add(name, force, point=None):  # a force at a point (None: at the CG)
            m = ca.DM.zeros(3) if point is None else ca.cross(_vec(point), force)
            out["force"][name], out["moment"][name] = force, m

        add("thrust", ca.vertcat(thrust, 0, 0), geo.r_thrust)

        v_n = v + ca.cross(omega, ca.DM(geo.r_cavitator))
        add("cavitator", cavitator_force(v_n, delta_n, self.rho, geo.cavitator_area, cd),
            geo.r_cavitator)

        axis = -v_n / ca.sqrt(ca.sumsqr(v_n) + 1e-12)  # cavity axis t, towards the tail
        r_pn = ca.DM(geo.r_cavitator)
        cavity_at = {k: (r_pn, axis, d_max, l_c) for k in self.MEMORY_STATIONS}
        if delayed is not None:
            ages = self.delays(y)
            for k, name in enumerate(self.MEMORY_STATIONS):
                cavity_at[name] = self.virtual_cavitator(y, delayed[k], ages[k])
        if self.params.environment.buoyancy == "impulse":
            cavity_at = self._risen(rot, v_n, cavity_at, delayed)
        out["immersion"] = []
        for fin in self.fins:
            dbar = fins.fin_immersion(fin, *cavity_at["fins"])
            force, point, _ = fins.fin_force(fin, self.fin_deflection(fin, u), v, omega, dbar,
                                             self.rho, self.fin_coefficients)
            add(fin.name, force, point)
            out["immersion"].append(dbar)

        pl = self.planing
        r_pt, axis_t, d_max_t, l_c_t = cavity_at["transom"]
        force, moment, alpha_p, h_p = planing.planing_force(
            v, omega, axis_t, ca.DM(geo.r_transom), r_pt, geo.hull_radius, d_max_t, l_c_t,
            self.rho, self.nu, pl.activation_width, pl.max_wetted_length, viscous=pl.viscous,
            offset_smoothing=pl.offset_smoothing)
        if not pl.enabled:
            force, moment = 0 * force, 0 * moment
        out["force"]["planing"], out["moment"]["planing"] = force, moment
        out["alpha_p"], out["h_p"] = alpha_p, h_p

        mass = self.mass if mass is None else mass
        gravity = rot.T @ ca.vertcat(0, 0, -mass * self.g)
        add("gravity", gravity)  # acts at the CG: no moment
        return out

    def derivative(self, y, u, delayed=None, sigma=None, mass=None):
        """y' = z(y, u): Newton-Euler in body axes about the CG plus quaternion kinematics
        (``delayed``, ``sigma``, ``mass``: see loads; a changing mass leaves the CG and the
        inertia as configured)."""
        v, omega, q4 = (y[sl] for sl in STATE.slices("velocity", "rate", "attitude"))
        ld = self.loads(y, u, delayed, sigma, mass)
        force = sum(ld["force"].values(), ca.DM.zeros(3))
        moment = sum(ld["moment"].values(), ca.DM.zeros(3))
        inertia = ca.DM(self.inertia)
        v_dot = force / (self.mass if mass is None else mass) - ca.cross(omega, v)
        omega_dot = ca.DM(np.linalg.inv(self.inertia)) @ (moment - ca.cross(omega, inertia @ omega))
        r_dot = rotation_matrix(q4) @ v
        return ca.vertcat(v_dot, omega_dot, r_dot, quaternion_rate(q4, omega))

    # ------------------------------------------------------------------ CasADi functions
    def _build_functions(self):
        # The physics is scalar code: build it as SX, with common subexpressions merged
        # (the fin-table span selections share their comparisons), for fast derivatives.
        y = ca.SX.sym("y", len(STATE))
        u = ca.SX.sym("u", len(self.control_names))
        self.dynamics = ca.Function("dynamics", [y, u], [ca.cse(self.derivative(y, u))],
                                    ["y", "u"], ["ydot"])
        ld = self.loads(y, u)
        self.component_names = tuple(ld["force"])
        outputs = self._outputs(ld)
        self.breakdown = ca.Function("breakdown", [y, u], outputs, ["y", "u"],
                                     BREAKDOWN_OUTPUTS)
        self.contact = ca.Function("contact", [y, u], [ld["alpha_p"], ld["h_p"]], ["y", "u"],
                                   ["alpha_p", "h_p"])
        self.sigma_function = ca.Function("sigma", [y, u], [ld["sigma"]], ["y", "u"], ["sigma"])
        self.memory = None
        if self.params.environment.memory == "delayed":
            self._build_memory_functions(y, u)

    def _build_memory_functions(self, y, u):
        """The delayed-cavity model as functions of (y, u) and the memory quantities m per
        station: dynamics, transom contact, fin immersions; the delays and the quantities
        (docs/cavity-physics.md)."""
        n_m = len(MEMORY)
        hist = [ca.SX.sym(f"m_{name}", n_m) for name in self.MEMORY_STATIONS]
        names = [f"m_{name}" for name in self.MEMORY_STATIONS]
        flat = hist
        ld = self.loads(y, u, hist)
        self.memory = MemoryFunctions(
            dynamics=ca.Function("memory_dynamics", [y, u, *flat],
                                 [ca.cse(self.derivative(y, u, hist))], ["y", "u", *names],
                                 ["ydot"]),
            contact=ca.Function("memory_contact", [y, u, *flat], [ld["alpha_p"], ld["h_p"]],
                                ["y", "u", *names], ["alpha_p", "h_p"]),
            immersion=ca.Function("memory_immersion", [y, u, *flat],
                                  [ca.vertcat(*ld["immersion"])], ["y", "u", *names],
                                  ["immersion"]),
            breakdown=ca.Function("memory_breakdown", [y, u, *flat], self._outputs(ld),
                                  ["y", "u", *names], BREAKDOWN_OUTPUTS),
            delays=ca.Function("delays", [y], [self.delays(y)], ["y"], ["delays"]),
            quantities=ca.Function("memory_quantities", [y, u], [self.memory_quantities(y, u)],
                                   ["y", "u"], ["m"]),
            scale=np.array(MEMORY.scales),
            stations=self.MEMORY_STATIONS)

    def breakdown_at_sigma(self):
        """The breakdown (same outputs) with sigma an input: (y, u, sigma_in), for a flight
        whose sigma is a state (model/gas.py)."""
        y = ca.SX.sym("y", len(STATE))
        u = ca.SX.sym("u", len(self.control_names))
        s = ca.SX.sym("sigma")
        return ca.Function("breakdown_at_sigma", [y, u, s],
                           self._outputs(self.loads(y, u, sigma=s)), ["y", "u", "sigma_in"],
                           BREAKDOWN_OUTPUTS)

    def _outputs(self, ld):
        """The breakdown's outputs from loads(): forces and moments (components x 3), fin
        immersions, alpha_p, h_p, sigma, p_c."""
        names = list(ld["force"])
        return [ca.horzcat(*[ld["force"][n] for n in names]).T,
                ca.horzcat(*[ld["moment"][n] for n in names]).T,
                ca.vertcat(*ld["immersion"]),
                ld["alpha_p"], ld["h_p"], ld["sigma"], ld["cavity_pressure"]]

    def evaluate(self, y, u):
        """Numeric breakdown at one point: dict of numpy arrays."""
        res = self.breakdown(y=np.asarray(y, float), u=np.asarray(u, float))
        return {k: np.array(v.full()).squeeze() for k, v in res.items()}

    @property
    def n_states(self):
        return len(STATE)

    @property
    def n_controls(self):
        return len(self.control_names)

    def control_scales(self):
        """Half-range of every control (for normalized rates and NLP scaling)."""
        half = 0.5 * (self.control_upper - self.control_lower)
        return np.where(half > 0, half, 1.0)


def trajectory_outputs(model, states, controls_at_nodes, memory_inputs=None):
    """Forces, moments and derived outputs along a trajectory (numbers, one row per node).

    ``states`` is (N, 13), ``controls_at_nodes`` (N, n_u). Returns a dict of arrays:
    forces/moments {component: (N, 3)} in body components, and outputs
    {name: (N,)} for depth, the 3-2-1 Euler angles, alpha_p (+ critical) and fin immersions.
    """
    from supercav_cli.model.rotation import euler_321

    n = states.shape[0]
    if memory_inputs is None:
        res = model.breakdown.map(n)(y=states.T, u=controls_at_nodes.T)
    else:  # the delayed cavity: what each station's section remembers, (N, stations x 7)
        k = len(model.memory.stations)
        parts = np.split(np.asarray(memory_inputs, float), k, axis=1)
        names = [f"m_{s}" for s in model.memory.stations]
        res = model.memory.breakdown.map(n)(y=states.T, u=controls_at_nodes.T,
                                           **{a: b.T for a, b in zip(names, parts)})
    nc = len(model.component_names)
    # map() stacks the (n_comp, 3) blocks of successive nodes side by side
    forces = np.array(res["forces"].full()).reshape(nc, n, 3)
    moments = np.array(res["moments"].full()).reshape(nc, n, 3)
    q4 = ca.MX.sym("q", 4)
    euler = ca.Function("euler", [q4], [ca.vertcat(*euler_321(q4))]).map(n)
    quat = STATE.slices("attitude")
    psi_theta_phi = np.array(euler(states[:, quat].T).full())
    immersion = np.array(res["immersion"].full())
    outputs = {
        "depth": -states[:, STATE.index("z")],
        "psi": psi_theta_phi[0], "theta": psi_theta_phi[1], "phi": psi_theta_phi[2],
        "alpha_p": np.array(res["alpha_p"].full()).ravel(),
        "alpha_p_critical": np.full(n, model.alpha_p_critical),
        "h_p": np.array(res["h_p"].full()).ravel(),
        "quaternion_norm": np.linalg.norm(states[:, quat], axis=1),
        "sigma": np.array(res["sigma"].full()).ravel() * np.ones(n),
    }
    if model.cavitation is not None:
        outputs["cavity_pressure"] = np.array(res["cavity_pressure"].full()).ravel() * np.ones(n)
    for k, fin in enumerate(model.fins):
        outputs[f"immersion_{fin.name}"] = immersion[k]
    return {
        "forces": {c: forces[i] for i, c in enumerate(model.component_names)},
        "moments": {c: moments[i] for i, c in enumerate(model.component_names)},
        "outputs": outputs,
    }

