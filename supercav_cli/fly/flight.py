"""The closed-loop flight of one controller in one sampled world (fly/world.py).

The truth model is the plan's model built again from its parameters with the world's numbers
(fin force coefficients, C_D0, mass, inertia, CG, sigma); the commanded thrust is scaled by the
thrust efficiency. The water moves with a uniform current w (inertial): the state the truth
model integrates carries the body velocity *relative to the water*, which obeys the model's
own equations exactly (no added mass: m (v_rel' + omega x v_rel) = F(v_rel)), and the
position moves with r' = R v_rel + w. Before t = 0 the vehicle cruised in the current, so its
initial state (the plan's, plus the world's initial error) holds relative to the water: in a
steady current the flight relative to the water is the still-water one, and over ground every
position is moved by w t (the hand derivation of tests/fly). A random-walk step of the current at a sample changes
v_rel by -R^T dw (the vehicle's velocity over ground is continuous).

Commands: the plan's controls as stored (piecewise linear or constant in time: the
feedforward, played exactly as `verify` plays it) plus the controller's correction, computed
at the controller's samples from the measured state and held (zero-order hold), delayed by
the actuators' dead time. The actuators follow the command through a first-order lag, with
the model config's position and rate limits as hard saturation (without a lag only the
position limits). With the scenario's ``actuators.lead`` the feedforward leads the lag: on
a piece where the plan's control u ramps at the rate u', the command is u + tau u', whose
lagged response from u(0) is u itself (a' = (u + tau u' - a) / tau gives (a - u)' =
-(a - u) / tau).

The flight is integrated by CVODES piece by piece between breakpoints (every plan point,
every control knot, every sample), so that the controls are smooth inside each piece.
"""

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from supercav_cli import interrupt
from supercav_cli.fly import errors
from supercav_cli.fly.errors import N_ERROR
from supercav_cli.model.params import FinTableParams
from supercav_cli.model.states import STATE

POS, VEL, RATE, ATT = STATE.slices("position", "velocity", "rate", "attitude")


def truth_params(params, world_parameters, cavitation=None, memory=None):
    """ModelParams with a world's truth-model numbers (config/scenario.TruthParameters);
    ``cavitation``: the truth model's sigma law (model.params.CavitationParams) where the
    plan's has none (sigma fixed); ``memory``: the truth model's cavity ("delayed"; None:
    the plan's)."""
    p = world_parameters
    veh, env = params.vehicle, params.environment
    fc, k = veh.fin_coefficients, p["fin_force_scale"]
    if isinstance(fc, FinTableParams):
        fc = replace(fc, axial=fc.axial * k, side=fc.side * k, normal=fc.normal * k)
    else:
        fc = replace(fc, normal_slope=fc.normal_slope * k, axial=fc.axial * k)
    veh = replace(veh, mass=veh.mass * p["mass_scale"],
                  inertia=tuple(i * p["inertia_scale"] for i in veh.inertia),
                  cg_from_nose=veh.cg_from_nose + p["cg_shift"], fin_coefficients=fc)
    env = replace(env, cavitation_number=env.cavitation_number * p["sigma_scale"],
                  cavitator_drag_coefficient=env.cavitator_drag_coefficient
                  * p["cavitator_drag_scale"])
    if cavitation is not None and env.cavitation is None:
        env = replace(env, cavitation=cavitation)
    if memory is not None:
        env = replace(env, memory=memory)
    return replace(params, vehicle=veh, environment=env)


def ambient_cavitation(cfg):
    """The sigma law of the model config's ``environment.cavitation`` with model: ambient and
    a fixed cavity pressure (sigma from depth and speed; the trim at the configured sigma), for
    a truth model whose plan had sigma fixed (config/physics.model_params builds the same)."""
    from supercav_cli.model.params import CavitationParams

    c = cfg.environment.cavitation
    return CavitationParams("fixed", c.depth, c.atmospheric_pressure, c.vapour_pressure,
                            cfg.trim.speed, c.sigma_min, c.sigma_max,
                            c.ventilation.leakage_coefficient, c.min_submergence)


class Plan:
    """The stored plan a study flies: its trajectory, model, maneuver config and end
    condition."""

    def __init__(self, trajectory, cfg, mcfg, model):
        from supercav_cli.families import family

        self.trajectory, self.cfg, self.mcfg, self.model = trajectory, cfg, mcfg, model
        self.t_final = float(trajectory.t_final)
        self.family = family(mcfg.family)
        self.value = mcfg.section_value()
        self.y0 = np.asarray(trajectory.states[0], float)

    def reference(self, t):
        """(y_ref, u_ref) of the plan at time t."""
        s = np.clip(t / self.t_final, 0.0, 1.0)
        return (self.trajectory.states_at([s])[0], self.trajectory.controls_at([s])[0])

    def schedule(self, rate_hz, overrun=0.0):
        """What every flight at ``rate_hz`` reads of the plan, computed once: the sample
        times, the plan's states and controls there, the breakpoints and the stored
        controls at the ends of every piece. ``overrun``: the flight goes on for this
        fraction of the plan's duration past its end, the last commands held (an intercept
        may hit its target a little late)."""
        key = (float(rate_hz), float(overrun))
        if getattr(self, "_schedule", (None,))[0] != key:
            h = 1.0 / rate_hz
            n = max(1, int(np.ceil(self.t_final / h - 1e-9)))
            samples = np.arange(n) * h
            s = np.clip(samples / self.t_final, 0.0, 1.0)
            times = breakpoints(self, samples)
            ends = [self.feedforward(a, b) for a, b in zip(times[:-1], times[1:])]
            if overrun > 0:
                extra = self.t_final + h * np.arange(1, int(np.ceil(overrun * self.t_final
                                                                    / h)) + 1)
                last = self.trajectory.controls_at([1.0])[0]
                ends += [(last, last)] * len(extra)
                times = np.concatenate([times, extra])
            self._schedule = (key, Schedule(h, samples, self.trajectory.states_at(s),
                                            self.trajectory.controls_at(s), times,
                                            np.array([e[0] for e in ends]),
                                            np.array([e[1] for e in ends])))
        return self._schedule[1]

    def feedforward(self, a, b):
        """The stored controls at the ends of a piece [a, b] that no control knot splits."""
        tr = self.trajectory
        if tr.control_layout == "linear":
            ua, ub = tr.controls_at([a / self.t_final, b / self.t_final])
            return ua, ub
        u = tr.controls_at([0.5 * (a + b) / self.t_final])[0]
        return u, u

    def end_condition(self, state, tolerances, t=None):
        """The family's end condition of a flight in ``state`` at time ``t`` (default: the
        plan's end)."""
        return self.family.end_condition(self.mcfg, self.value, self.y0, state,
                                         self.t_final if t is None else t, tolerances)


@dataclass
class Schedule:
    h: float  # s, the controller's sample
    samples: np.ndarray  # (K,) sample times
    states: np.ndarray  # (K, 13) the plan at the samples
    controls: np.ndarray  # (K, nu)
    times: np.ndarray  # (N,) breakpoints
    start: np.ndarray  # (N - 1, nu) the stored controls at each piece's start
    end: np.ndarray  # (N - 1, nu) and end


@dataclass
class Flight:
    time: np.ndarray  # (N,) breakpoints
    states: np.ndarray  # (N, 13), the velocity over ground (as a plan's states)
    relative: np.ndarray  # (N, 13), the velocity relative to the water (what the loads see)
    commanded: np.ndarray  # (N, nu) the command at each breakpoint (piece start)
    applied: np.ndarray  # (N, nu) the actuator positions the vehicle felt
    corrections: np.ndarray  # (samples, nu) the controller's held corrections
    finite: bool = True
    sigma: np.ndarray = None  # (N,) the gas balance's sigma (a gas-inventory truth), else NaN


class TruthActuators:
    """What every truth flight shares: the actuators between a command and the vehicle (a
    first-order lag as states after the vehicle's, the model config's position and rate
    limits as hard saturation) and the thrust efficiency's gain. The quasi-steady cavity's
    flight is TruthFlight, the delayed one's fly/delayed.DelayedTruth."""

    memory = False  # the flight remembers its past (the delayed cavity)

    def __init__(self, model, scenario, eta_index):
        act = scenario.actuators
        self.model, self.scenario, self.act = model, scenario, act
        self.ny, self.nu = model.n_states, model.n_controls
        self.lag = act.time_constant > 0
        self.saturation = act.saturation
        self.lower = np.asarray(model.control_lower, float)
        self.upper = np.asarray(model.control_upper, float)
        self.eta_index = eta_index
        self.actuators = slice(self.ny, self.ny + (self.nu if self.lag else 0))  # lag only

    def actuator_inputs(self, cmd, u_lagged, eta):
        """(the controls the vehicle feels, the lag's rates or an empty vector) of the
        command ``cmd`` (SX), the lag's states ``u_lagged`` and the thrust efficiency."""
        lo, hi, rate = self.lower, self.upper, np.asarray(self.model.control_rate, float)
        if self.saturation:
            cmd = ca.fmin(ca.fmax(cmd, ca.DM(np.where(np.isfinite(lo), lo, -1e30))),
                          ca.DM(np.where(np.isfinite(hi), hi, 1e30)))
        if self.lag:
            du = (cmd - u_lagged) / self.act.time_constant
            if self.saturation:
                r = ca.DM(np.where(np.isfinite(rate), rate, 1e30))
                du = ca.fmin(ca.fmax(du, -r), r)
            u_in = u_lagged
        else:
            u_in, du = cmd, ca.SX(0, 1)
        gain = ca.SX(np.ones(self.nu))
        gain[self.eta_index] = eta
        return u_in * gain, du, u_in

    def saturate(self, u):
        """The actuator position of a command without a lag."""
        return np.clip(u, self.lower, self.upper) if self.saturation else np.asarray(u, float)

    def begin(self, z0, u0):
        """A flight starts (nothing to remember without the delayed cavity)."""


class TruthFlight(TruthActuators):
    """A truth model with the quasi-steady cavity and its integrator, built once per world's
    parameters."""

    def __init__(self, model, scenario, eta_index, gas=None):
        """``gas``: a model/gas.GasInventory of ``model``: sigma (and the gas blown, with a
        supply) are then states of the flight, after the vehicle's states and the actuators'
        (from ``sigma_index``)."""
        super().__init__(model, scenario, eta_index)
        self.gas = gas
        ny, nu = self.ny, self.nu
        nz = self.actuators.stop
        self.sigma_index = nz if gas is not None else None
        nz += 0 if gas is None else gas.n_extra
        z = ca.SX.sym("z", nz)
        p = ca.SX.sym("p", 2 * nu + 5)
        s = ca.SX.sym("s")
        ua, ub, dt, w, eta = p[:nu], p[nu:2 * nu], p[2 * nu], p[2 * nu + 1:2 * nu + 4], \
            p[2 * nu + 4]
        y = z[:ny]
        u_in, du, _ = self.actuator_inputs(ua + s * (ub - ua), z[self.actuators], eta)
        if gas is None:
            ydot = model.dynamics(y, u_in)
        else:  # the vehicle flies with the gas balance's sigma, which it drives
            both = gas.dynamics(ca.vertcat(y, z[self.sigma_index:]), u_in)
            ydot, sdot = both[:ny], both[ny:]
        ydot = ca.vertcat(ydot[:POS.start], ydot[POS] + w, ydot[POS.stop:])
        rhs = ca.vertcat(ydot, du)
        if gas is not None:
            rhs = ca.vertcat(rhs, sdot)
        integ = scenario.integration
        if integ.method == "cvodes":
            tol = integ.tolerance
            self.integrator = ca.integrator(
                "truth", "cvodes", {"x": z, "p": p, "t": s, "ode": dt * rhs}, 0.0, [1.0],
                {"abstol": tol, "reltol": tol, "max_num_steps": 100000,
                 "disable_internal_warnings": True, "show_eval_warnings": False})
        else:  # classical Runge-Kutta, substeps of at most integ.step over the longest piece
            substeps = max(1, int(np.ceil(1.0 / (scenario.sensors.rate_hz * integ.step)
                                          - 1e-9)))
            f = ca.Function("truth_rhs", [z, s, p], [dt * rhs])
            x, ds = z, 1.0 / substeps
            for k in range(substeps):
                t0 = k * ds
                k1 = f(x, t0, p)
                k2 = f(x + ds / 2 * k1, t0 + ds / 2, p)
                k3 = f(x + ds / 2 * k2, t0 + ds / 2, p)
                k4 = f(x + ds * k3, t0 + ds, p)
                x = x + ds / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            step = ca.Function("truth_step", [z, p], [x], ["x0", "p"], ["xf"])
            self.integrator = step

    def step(self, z0, ua, ub, dt, current, eta):
        p = np.concatenate([ua, ub, [dt], current, [eta]])
        try:
            out = self.integrator(x0=z0, p=p)["xf"].full().ravel()
        except RuntimeError:  # CVODES failed: the flight is lost from here on
            interrupt.check()
            return np.full_like(z0, np.nan)
        interrupt.check()
        return out


def breakpoints(plan, samples):
    """Every mesh node, control knot and controller sample in [0, T], sorted, merged: inside
    the pieces between them the stored controls are one straight piece (or constant)."""
    tr = plan.trajectory
    t = np.concatenate([tr.nodes * plan.t_final, tr.control_time, samples,
                        [0.0, plan.t_final]])
    t = np.unique(np.clip(t, 0.0, plan.t_final))
    keep = np.concatenate([[True], np.diff(t) > 1e-12 * max(1.0, plan.t_final)])
    return t[keep]


def rotation(q4):
    """Body-to-inertial rotation of a quaternion (numbers; model/rotation.rotation_matrix),
    written out: the controller's inner loop calls it at every sample."""
    q0, q1, q2, q3 = np.asarray(q4[:4], float).tolist()
    return np.array([
        [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
        [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3]])


def _ground(z, current, ny):
    """The plan-like state (velocity over ground) of a truth state (velocity rel. water)."""
    y = np.array(z[:ny], float)
    y[VEL] = y[VEL] + rotation(y[ATT]).T @ current
    return y


def _product(a, b):
    """Hamilton product of two quaternions (numbers; fly/errors.quaternion_product)."""
    a0, a1, a2, a3 = np.asarray(a, float).tolist()
    b0, b1, b2, b3 = np.asarray(b, float).tolist()
    return np.array([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
                     a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
                     a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
                     a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0])


def error_of(y, y_ref):
    """fly/errors.error in numbers, for one state (the controller's inner loop)."""
    q_ref = np.asarray(y_ref[ATT], float)
    dq = _product(np.concatenate([[q_ref[0]], -q_ref[1:]]), np.asarray(y[ATT], float))
    d = np.asarray(y, float) - np.asarray(y_ref, float)
    return np.concatenate([d[VEL], d[RATE], d[POS],
                           2 * (1.0 if dq[0] >= 0 else -1.0) * dq[1:]])


def compose_numeric(x, y_ref):
    """fly/errors.compose in numbers: the state whose error against ``y_ref`` is ``x`` (NaN
    for an attitude error past the map's range, |dtheta| > 2)."""
    x = np.asarray(x, float)
    y = np.array(y_ref, float)
    half = x[errors.ATT] / 2
    s = half @ half
    dq = np.concatenate([[np.sqrt(1.0 - s) if s <= 1.0 else np.nan], half])
    y[VEL] += x[errors.VEL]
    y[RATE] += x[errors.RATE]
    y[POS] += x[errors.POS]
    y[ATT] = _product(y_ref[ATT], dq)
    return y


def fly(plan, truth, world, controller, scenario):
    """The flight of ``controller`` (fly/study.py: correction(k, x_hat) -> du) in ``world``."""
    sens = scenario.sensors
    plan_at = plan.schedule(sens.rate_hz, scenario.success.overrun
                            if plan.family.end_at_any_time else 0.0)
    h, samples, times = plan_at.h, plan_at.samples, plan_at.times
    n_samples = len(samples)
    delay = int(np.ceil(scenario.actuators.dead_time * sens.rate_hz - 1e-9))
    lead = scenario.actuators.time_constant if truth.lag and scenario.actuators.lead else 0.0
    ny, nu = truth.ny, truth.nu
    rng = np.random.default_rng(world.rng.integers(2**63))  # this flight's noise
    current = np.array(world.current, float)
    eta = world.parameters["thrust_efficiency"]
    # before t = 0 the vehicle cruised in the current: its trim holds relative to the water
    z = compose_numeric(world.initial_error, plan.y0)
    u_start = plan_at.start[0]
    if truth.lag:
        z = np.concatenate([z, u_start])
    truth.begin(z, u_start)
    if truth.gas is not None:  # the cavity's gas in balance with the trim's flow at the start
        z = np.concatenate([z, truth.gas.start(z[:ny], u_start)])
    sigma = np.full(len(times), np.nan)
    states, relative = np.empty((len(times), ny)), np.empty((len(times), ny))
    commanded, applied = np.empty((len(times), nu)), np.empty((len(times), nu))
    corrections = np.zeros((n_samples, nu))
    noise_scale = np.repeat([sens.noise.velocity, sens.noise.rate, sens.noise.position,
                             np.radians(sens.noise.attitude_deg)], 3)
    k = -1
    for i, (a, b) in enumerate(zip(times[:-1], times[1:])):
        sample = min(int(np.floor(a / h + 1e-9)), n_samples - 1)  # held past the end
        while k < sample:  # a new sample: the current's walk, then measure and command
            k += 1
            if k > 0 and world.current_walk > 0:
                dw = world.current_walk * np.sqrt(h) * rng.standard_normal(3)
                z[VEL] -= rotation(z[ATT]).T @ dw
                current = current + dw
            y_true = _ground(z, current, ny)
            y_ref, u_ref = plan_at.states[k], plan_at.controls[k]
            x = error_of(y_true, y_ref)
            x_hat = x + world.sensor_bias + noise_scale * rng.standard_normal(N_ERROR)
            actuators = z[truth.actuators] if truth.lag else None
            if np.all(np.isfinite(x_hat)):
                y_hat = compose_numeric(x_hat, y_ref)  # the measured state
                corrections[k] = controller.correction(k, samples[k], x_hat, y_hat, u_ref,
                                                       actuators)
            else:
                corrections[k] = np.nan
        du = corrections[k - delay] if k - delay >= 0 else np.zeros(nu)
        ua, ub = plan_at.start[i] + du, plan_at.end[i] + du
        if lead and b > a:  # the plan's controls ramp linearly over the piece
            ahead = lead * (plan_at.end[i] - plan_at.start[i]) / (b - a)
            ua, ub = ua + ahead, ub + ahead
        states[i], relative[i] = _ground(z, current, ny), z[:ny]
        commanded[i] = ua
        applied[i] = z[truth.actuators] if truth.lag else truth.saturate(ua)
        if truth.gas is not None:
            sigma[i] = z[truth.sigma_index]
        z = truth.step(z, ua, ub, b - a, current, eta)
        if not np.all(np.isfinite(z)):
            for a_ in (states, relative, commanded, applied):
                a_[i + 1:] = np.nan
            return Flight(times, states, relative, commanded, applied, corrections,
                          finite=False, sigma=sigma)
    states[-1], relative[-1] = _ground(z, current, ny), z[:ny]
    commanded[-1] = commanded[-2]
    applied[-1] = z[truth.actuators] if truth.lag else truth.saturate(ub)
    if truth.gas is not None:
        sigma[-1] = z[truth.sigma_index]
    return Flight(times, states, relative, commanded, applied, corrections, sigma=sigma)
