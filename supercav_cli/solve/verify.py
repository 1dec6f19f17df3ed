"""Fly the plan: re-integrate the dynamics with the controls exactly as they are stored, by an
adaptive stiff integrator (CVODES, BDF), and compare with the planned states (spec sections
9 and 10).

- ``fly`` integrates from the initial state through the whole maneuver (what a vehicle flying
  the stored controls open loop does); ``flight_check`` compares that flight with the plan at
  every state point against the maneuver's tolerances.
- ``local_errors`` restarts the integration from the planned state at the start of every
  mesh interval: the error the scheme makes in that interval alone, as a fraction of the
  tolerances, the estimate the mesh refinement acts on (solve/refine.py).

Inside a mesh interval the control is one linear piece (constant or linear, see
solve/controls.py), so one integrator call per interval gives the states at all its points.
"""

import os
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from supercav_cli import interrupt
from supercav_cli.model.states import STATE
from supercav_cli.problem.acceptance import EndCondition, Tolerances  # noqa: F401


@dataclass
class FlightCheck:
    states: np.ndarray  # (N, ny) flown states at the plan's points
    max_position_error: float  # m
    max_velocity_error: float  # m/s (body velocity)
    max_rate_error: float  # rad/s
    max_attitude_error_deg: float  # angle of the relative rotation
    quaternion_norm_drift: float  # max | |q| - 1 | of the plan
    simulated_norm_drift: float  # same, along the flight
    tolerances: Tolerances = field(default_factory=Tolerances)
    end: EndCondition = None
    path: list = field(default_factory=list)  # PathCheck of the path constraints flown

    ERRORS = (("position", "max_position_error", "position", "m"),
              ("attitude", "max_attitude_error_deg", "attitude_deg", "deg"),
              ("body velocity", "max_velocity_error", "velocity", "m/s"),
              ("body rate", "max_rate_error", "rate", "rad/s"))

    @property
    def finite(self):
        return bool(np.all(np.isfinite(self.states)))

    def failures(self):
        """Plain-words reasons why the flight is not within the tolerances (empty: it is)."""
        out = []
        if not self.finite:
            out.append("the flown trajectory is not finite (NaN/Inf)")
        for label, attr, tol, unit in self.ERRORS:
            value, limit = getattr(self, attr), getattr(self.tolerances, tol)
            if not value <= limit:  # NaN fails too
                out.append(f"flown {label} error {value:.3g} {unit} > {limit:.3g} {unit}")
        if self.end is not None and not self.end.ok:
            out.append(self.end.text())
        out += [p.text() for p in self.path if not p.ok]
        return out

    @property
    def verified(self):
        return not self.failures()

    def as_dict(self):
        out = {k: float(v) for k, v in self.__dict__.items()
               if k not in ("states", "tolerances", "end", "path")}
        out["verified"] = self.verified
        out["tolerances"] = {k: float(v) for k, v in self.tolerances.__dict__.items()}
        if self.end is not None:
            out["end_condition"] = {"name": self.end.name, "value": float(self.end.value),
                                    "limit": float(self.end.limit), "unit": self.end.unit,
                                    "ok": self.end.ok}
        if self.path:
            out["path_constraints"] = [p.as_dict() for p in self.path]
        return out


@dataclass
class PathCheck:
    """A path constraint of the plan checked on its flight: the worst flown value against
    the limit (``upper``: value <= limit, else value >= limit)."""

    key: str  # an identifier (file attributes, JSON)
    name: str
    value: float
    limit: float
    unit: str
    upper: bool = True

    @property
    def ok(self):
        return bool(np.isfinite(self.value) and (self.value <= self.limit if self.upper
                                                 else self.value >= self.limit))

    def text(self):
        unit = f" {self.unit}" if self.unit else ""
        return (f"flown {self.name} {self.value:.6g}{unit} "
                f"({'above' if self.upper else 'below'} {self.limit:.6g}{unit})")

    def as_dict(self):
        return {"key": self.key, "name": self.name, "value": float(self.value), "limit": float(self.limit),
                "unit": self.unit, "upper": self.upper, "ok": self.ok}


@dataclass(frozen=True)
class PathLimits:
    """The path constraints a flight must keep: the transom off the cavity wall (the wall
    itself: the plan's margin is the plan's safety, not the flight's) when the maneuver asks
    for no contact, with the cavity the model has (the delayed one of the flown past where
    the model has a memory); sigma inside its band (within ``sigma_slack``) and the CG below
    its highest position (within ``z_slack``) where sigma follows depth and speed
    (model.cavitation): a plan may ride those bounds, and its flight then leaves them by the
    flight's own error."""

    no_contact: str = None  # "clearance" (h_p <= 0), "angle" (alpha_p <= critical), None
    sigma_slack: float = 0.0  # how far sigma may leave its band
    z_slack: float = 0.0  # m, how far the CG may rise above its highest position
    # the maneuver's own constraints (DeclaredBound), each with the slack its flight may take
    declared: tuple = ()

    def checks(self, model, trajectory, flown):
        """[PathCheck] of the flown states (at the trajectory's points)."""
        from supercav_cli.model.memory import memory_inputs, trajectory_history
        from supercav_cli.model.vehicle import trajectory_outputs

        flown = np.asarray(flown, float)
        if not np.all(np.isfinite(flown)):
            return []  # the flight check reports a non-finite flight itself
        controls = trajectory.controls_at(trajectory.s)
        inputs = None
        if model.memory is not None:
            past = trajectory_history(trajectory.replace(states=flown), flown[0], controls[0])
            inputs = memory_inputs(model, trajectory.time, past)
        out = trajectory_outputs(model, flown, controls, inputs)["outputs"]
        checks = []
        if self.no_contact == "clearance":
            checks.append(PathCheck("transom_immersion", "transom immersion in the cavity wall h_p",
                                    float(np.max(out["h_p"])), 0.0, "m"))
        elif self.no_contact == "angle":
            checks.append(PathCheck("alpha_p", "alpha_p", float(np.degrees(np.max(np.abs(
                out["alpha_p"])))), float(np.degrees(model.alpha_p_critical)), "deg"))
        c = model.cavitation
        if c is not None:
            sigma = out["sigma"]
            checks.append(PathCheck("sigma_min", "lowest sigma", float(np.min(sigma)),
                                    c.sigma_min - self.sigma_slack, "", upper=False))
            checks.append(PathCheck("sigma_max", "highest sigma", float(np.max(sigma)),
                                    c.sigma_max + self.sigma_slack, ""))
            checks.append(PathCheck("z_max", "highest CG position z", float(np.max(
                flown[:, STATE.index("z")])), c.highest_z + self.z_slack, "m"))
        for bound in self.declared:
            checks += bound.checks(model, trajectory, flown, controls)
        return checks


@dataclass(frozen=True)
class DeclaredBound:
    """A path, event, integral or terminal constraint of the maneuver file (its ``section``
    and index ``k``) checked on the flight: the flown quantity (at every point; at s = ``s``
    for an event; at the end for a terminal one; its integral over the flight by the
    trapezoidal rule for an integral) within [lo - slack, hi + slack] (an integral's: slack
    per second of the flight). The slack is the flight's own error in that quantity's kind
    (config/physics.declared_bounds)."""

    section: str
    k: int
    quantity: str
    lo: float
    hi: float
    slack: float
    unit: str = ""
    s: float = None

    def checks(self, model, trajectory, flown, controls):
        from supercav_cli.problem.quantities import quantity_function

        fq = quantity_function(model, self.quantity).map(len(flown))
        values = np.array(fq(flown.T, controls.T).full()).ravel()
        time = np.asarray(trajectory.time, float)
        if self.section == "path":
            low, high = float(np.min(values)), float(np.max(values))
        else:
            if self.section == "integrals":
                value = float(np.sum(np.diff(time) * (values[1:] + values[:-1]) / 2))
            elif self.section == "events":
                value = float(np.interp(self.s * time[-1], time, values))
            else:
                value = float(values[-1])
            low = high = value
        what = f" at s = {self.s:g}" if self.section == "events" else \
            {"path": "", "integrals": " (integral)", "terminal": " at the end"}[self.section]
        key = f"{self.section}_{self.k}_{self.quantity}"
        unit = self.unit
        if self.section == "integrals":  # the unit of the quantity times a second
            unit = unit[:-2] if unit.endswith("/s") else f"{unit} s"
        slack = self.slack * time[-1] if self.section == "integrals" else self.slack
        out = []
        if np.isfinite(self.lo):
            out.append(PathCheck(f"{key}_min", f"lowest {self.quantity}{what}", low,
                                 self.lo - slack, unit.strip(), upper=False))
        if np.isfinite(self.hi):
            out.append(PathCheck(f"{key}_max", f"highest {self.quantity}{what}", high,
                                 self.hi + slack, unit.strip()))
        return out


# part of the compiled flight library's cache key: change it when what it holds changes
FLIGHT_LIBRARY_VERSION = "2"


def forward_batch(dynamics):
    """The batch of forward directions the flight library holds besides one: the largest
    power of two up to the number of states (8 for 13). CasADi evaluates a function's
    directions in batches of the largest power of two (from 64 down) the function has a
    forward derivative of, so CVODES' Jacobian of the 13 states comes from one call of the
    8-direction derivative and five of the one-direction one instead of thirteen of the
    latter: the same operations on the same numbers, once instead of per direction for
    the shared nominal part (the figures: benchmarks/README.md, "Outside IPOPT")."""
    n = 1
    while 2 * n <= min(dynamics.size1_in(0), 64):
        n *= 2
    return n


def compiled_dynamics(dynamics):
    """``dynamics`` (an SX Function) as compiled code for CVODES, else ``dynamics`` itself.

    The library holds the function, the sparsity of its Jacobian and its forward
    derivatives in one and in ``forward_batch`` directions: CasADi then colours CVODES'
    Jacobian as it does for the interpreted function and assembles it from the same
    forward directions, so the flight is the same to the last bit (compiled code evaluates
    the same operations), about three times as fast as interpreted.
    Cached on disk by content like the transcription's blocks (solve/compiled.py); the
    interpreted function when compiled code is off (SUPERCAV_COMPILE=0), no compiler is
    found, the function is small, or the build fails."""
    from supercav_cli.solve import compiled

    compiler = compiled.default_compiler()
    if (compiler is None or not dynamics.is_a("SXFunction")
            or dynamics.n_instructions() < compiler.min_instructions):
        return dynamics
    name, batch = dynamics.name(), forward_batch(dynamics)
    key = compiler.key(dynamics, f"flight {FLIGHT_LIBRARY_VERSION}")
    library = compiler.directory / f"flight_{name}_{key}.so"

    def found():
        return library if library.exists() else None

    def build():
        with tempfile.TemporaryDirectory(dir=compiler.directory) as work:
            source = f"{library.stem}.c"
            gen = ca.CodeGenerator(source)
            gen.add(dynamics, True)  # with the Jacobian's sparsity
            gen.add(dynamics.forward(1))
            if batch > 1:
                gen.add(dynamics.forward(batch))
            gen.generate(work + os.sep)
            subprocess.run([compiler.cc, "-shared", "-fPIC", *compiler.flags, source, "-o",
                            library.name], cwd=work, check=True, capture_output=True)
            os.replace(Path(work) / library.name, library)  # never half a library
        return library

    try:
        return ca.external(name, str(compiled.made_once(library.with_suffix(".lock"), found,
                                                        build)))
    except (OSError, subprocess.CalledProcessError, RuntimeError):
        return dynamics


class Simulator:
    """CVODES over one control piece, reused: the control varies linearly from ua to ub over
    the piece of length dt; the states are returned at the piece's output grid (fractions of
    dt). One integrator per output grid, built on first use. The dynamics are flown as
    compiled code where that can be had (compiled_dynamics: the same numbers)."""

    def __init__(self, dynamics, tol=1e-9, compiled=True):
        self.ny, self.nu = dynamics.size1_in(0), dynamics.size1_in(1)
        self.tol = tol
        if compiled:
            dynamics = compiled_dynamics(dynamics)
        self.dynamics = dynamics
        y = ca.MX.sym("y", self.ny)
        p = ca.MX.sym("p", 2 * self.nu + 1)
        sigma = ca.MX.sym("t")
        ua, ub, dt = p[:self.nu], p[self.nu:2 * self.nu], p[2 * self.nu]
        self._dae = {"x": y, "p": p, "t": sigma,
                     "ode": dt * dynamics(y, ua + sigma * (ub - ua))}
        self._integrators = {}

    def _integrator(self, grid):
        key = tuple(np.round(grid, 15))
        if key not in self._integrators:
            self._integrators[key] = ca.integrator(
                "flight", "cvodes", self._dae, 0.0, list(key),
                {"abstol": self.tol, "reltol": self.tol, "max_num_steps": 100000,
                 # a flight that fails is reported by the check (NaN from there on); CVODES'
                 # own warnings ("t + h = t") would print past --quiet
                 "disable_internal_warnings": True, "show_eval_warnings": False})
        return self._integrators[key]

    def piece(self, y0, ua, ub, dt, grid):
        """States (len(grid), ny) at the fractions ``grid`` of the piece; NaN if CVODES fails
        or the start is not finite."""
        if not np.all(np.isfinite(y0)):
            return np.full((len(grid), self.ny), np.nan)
        try:
            res = self._integrator(grid)(x0=y0, p=np.concatenate([ua, ub, [dt]]))
            out = np.array(res["xf"].full()).T
        except RuntimeError:  # CVODES failed (e.g. a non-finite derivative): NaN from here
            interrupt.check()
            return np.full((len(grid), self.ny), np.nan)
        interrupt.check()  # CasADi turns a signal inside CVODES into an error
        return out

    def run(self, y0, controls, steps):
        """Piecewise-constant controls over consecutive steps (no interior points): the states
        at the step ends, y0 first."""
        out = [np.asarray(y0, float)]
        for u, h in zip(controls, steps):
            out.append(self.piece(out[-1], u, u, h, [1.0])[0])
        return np.array(out)


def _pieces(trajectory):
    """(start point, end point, ua, ub, dt, grid) of every mesh interval of a trajectory."""
    s = np.asarray(trajectory.s, float)
    t_final = trajectory.t_final
    out = []
    for idx in trajectory.interval_slices():
        a, b = s[idx[0]], s[idx[-1]]
        if trajectory.control_layout == "linear":
            ua, ub = trajectory.controls_at([a, b])
        else:
            ua = ub = trajectory.controls_at([0.5 * (a + b)])[0]
        grid = (s[idx[1:]] - a) / (b - a)
        out.append((idx[0], idx[1:], ua, ub, (b - a) * t_final, grid))
    return out


def fly(trajectory, simulator, local=False, extra=None):
    """The flown states (N, ny) at the trajectory's points. ``local``: every interval starts
    from the planned state at its start (per-interval errors) instead of the flown one.
    ``extra``: the start of states the plan does not have, after its own (a simulator of a
    richer world, e.g. model/gas.py's sigma): flown along, returned as further columns."""
    if getattr(simulator, "memory", False):  # a delay-differential flight (flight_memory.py)
        return simulator.fly(trajectory, local)
    states = np.asarray(trajectory.states, float)
    extra = np.zeros(0) if extra is None else np.atleast_1d(np.asarray(extra, float))
    out = np.empty((states.shape[0], states.shape[1] + extra.size))
    out[0] = np.concatenate([states[0], extra])
    for start, rest, ua, ub, dt, grid in _pieces(trajectory):
        y0 = np.concatenate([states[start], out[start, states.shape[1]:]]) if local \
            else out[start]
        out[rest] = simulator.piece(y0, ua, ub, dt, grid)
    return out


def attitude_error_deg(q_a, q_b):
    """Rotation angle between two attitudes (rows of unit quaternions), deg."""
    dot = np.abs(np.sum(q_a * q_b, axis=1)) / (np.linalg.norm(q_a, axis=1)
                                               * np.linalg.norm(q_b, axis=1))
    return np.degrees(2 * np.arccos(np.clip(dot, -1, 1)))


def compare(plan_states, flown, tolerances=None, end=None):
    quat = STATE.slices("attitude")
    with np.errstate(invalid="ignore"):
        e = _group_errors(plan_states, flown)
        return FlightCheck(
            states=flown,
            max_position_error=_max(e["position"]),
            max_velocity_error=_max(e["velocity"]),
            max_rate_error=_max(e["rate"]),
            max_attitude_error_deg=_max(e["attitude_deg"]),
            quaternion_norm_drift=_max(np.abs(np.linalg.norm(plan_states[:, quat], axis=1)
                                              - 1)),
            simulated_norm_drift=_max(np.abs(np.linalg.norm(flown[:, quat], axis=1) - 1)),
            tolerances=tolerances or Tolerances(), end=end)


def _max(values):
    """The largest value, NaN if any is NaN (a NaN must not hide behind a finite maximum)."""
    values = np.asarray(values, float)
    return float("nan") if np.any(np.isnan(values)) else float(values.max())


def flight_check(trajectory, simulator, tolerances=None, end_condition=None, path=None):
    """Fly the trajectory and compare; ``end_condition(flown_final_state, T)`` returns an
    EndCondition (or None); ``path(trajectory, flown_states)`` the PathChecks of the path
    constraints on the flight (PathLimits.checks with its model)."""
    flown = fly(trajectory, simulator)
    end = end_condition(flown[-1], trajectory.t_final) if end_condition else None
    check = compare(np.asarray(trajectory.states, float), flown, tolerances, end)
    if path is not None:
        check.path = path(trajectory, flown)
    return check


def local_errors(trajectory, simulator, tolerances):
    """Per mesh interval: the interval alone flown from its planned start, its largest error
    at the interval's points as a fraction of the flight tolerances (position, attitude, body
    velocity, body rates; the worst of the four). The flown trajectory's error is, roughly,
    these local errors carried forward, so an interval whose own error is a fair share of
    the tolerance is where the mesh is too coarse."""
    states = np.asarray(trajectory.states, float)
    local = fly(trajectory, simulator, local=True)
    check = _group_errors(states, local)
    ratio = np.max([check[k] / getattr(tolerances, k) for k in check], axis=0)
    ratio = np.where(np.isnan(ratio), np.inf, ratio)
    return np.array([ratio[idx[1:]].max() for idx in trajectory.interval_slices()])


def _group_errors(plan, flown):
    """{tolerance name: (N,) error} at every point."""
    d = flown - plan
    pos, vel, rate, quat = STATE.slices("position", "velocity", "rate", "attitude")
    return {"position": np.linalg.norm(d[:, pos], axis=1),
            "attitude_deg": attitude_error_deg(flown[:, quat], plan[:, quat]),
            "velocity": np.linalg.norm(d[:, vel], axis=1),
            "rate": np.linalg.norm(d[:, rate], axis=1)}


# kept for the old call form: verify(dynamics, time, states, controls) with piecewise-constant
# controls on the intervals between the state points
def verify(dynamics, time, states, controls, tol=1e-9, simulator=None):
    from supercav_cli.problem.trajectory import Trajectory

    time = np.asarray(time, float)
    traj = Trajectory(float(time[-1]), time / time[-1], np.asarray(states, float), "constant",
                      time[:-1] / time[-1], np.asarray(controls, float))
    return flight_check(traj, simulator or Simulator(dynamics, tol))
