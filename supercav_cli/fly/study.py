"""A dispersion study: many runs of several controllers, each run in its own sampled world.

Every controller of a study flies the same worlds (fly/world.py: run k's world depends only on
(seed, k)), so they compare run by run. A run is judged on its flight in the truth model:

- success: the family's end condition (intercept: the flown end inside the plan's target
  sphere; dive and climb: the final depth within scenario.success.position; turn: the final
  heading within success.attitude_deg);
- recorded beside it: the smallest transom clearance with the truth model's cavity (m, < 0:
  the transom in the wall) and the largest planing force, the time a command spent beyond
  its actuator's limits, the time sigma spent outside the environment's band.

The summary per controller gives the success rate with its 95 % Wilson score interval.
"""

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from supercav_cli.config.scenario import CONTROLLERS
from supercav_cli.fly import current, lqr
from supercav_cli.fly.errors import VEL
from supercav_cli.fly.flight import (Plan, TruthFlight, ambient_cavitation, error_of, fly,
                                     rotation, truth_params)
from supercav_cli.fly.world import sample
from supercav_cli.model.states import STATE
from supercav_cli.problem.acceptance import Tolerances

ATTITUDE = STATE.slices("attitude")
WILSON_Z = 1.959963984540054  # the two-sided 95 % normal quantile


def wilson_interval(successes, n, z=WILSON_Z):
    """The Wilson score interval of a binomial proportion (Wilson 1927)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (max(0.0, centre - half), min(1.0, centre + half))


def load_plan(path):
    """The stored maneuver of a result file as a Plan (ConfigError for anything else)."""
    from supercav_cli import results
    from supercav_cli.config.physics import build_model
    from supercav_cli.errors import ConfigError

    stored = results.load_stored_run(path)
    if stored.kind in ("trim", "sweep"):
        hint = "; --case NAME flies one case of a sweep" if stored.kind == "sweep" else ""
        raise ConfigError(f"{path}: a {stored.kind} file (allowed: a single maneuver file, "
                          f"e.g. written by supercav dive, turn, track or climb{hint})")
    model = build_model(stored.cfg)
    trajectory = results.stored_trajectory(path, model)
    if not (np.all(np.isfinite(trajectory.states)) and np.all(np.isfinite(trajectory.controls))):
        raise ConfigError(f"{path}: the stored plan holds NaN or Inf values (nothing to fly)")
    return Plan(trajectory, stored.cfg, stored.maneuver_config, model)


# ----------------------------------------------------------------------------- controllers
class OpenLoop:
    """The stored controls, nothing added."""

    name = "open-loop"

    def __init__(self, nu):
        self.nu = nu

    def correction(self, k, t, x_hat, y_hat, u_ref, actuators):
        return np.zeros(self.nu)


class LqrTracker:
    """c_k = -K_k (x_hat_k, a_k, c_k-1 .. c_k-d), the time-varying LQR about the plan
    (fly/lqr.py). The actuator deviation a_k from the plan's controls (with a lag) is read
    from the actuators' position sensors; the corrections still on their way through the
    dead time are the controller's own. A correction that would take the command past its
    actuator's position limits is cut at the limit (and remembered cut).

    A minimum-time plan rides its actuators' limits (thrust at its maximum, rates at theirs),
    which leaves a tracker no authority: with a 10 ms lag a correction that the rate limit
    cuts makes the loop diverge. Plans meant to be tracked keep a margin (docs/fly.md)."""

    name = "lqr"

    def __init__(self, gains, nu, time_constant, delay, lower, upper):
        self.gains, self.nu, self.delay = gains, nu, delay
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.lagged = time_constant > 0
        self.actuator = np.zeros(nu)
        self.past = [np.zeros(nu) for _ in range(delay)]  # c_k-1 first

    def correction(self, k, t, x_hat, y_hat, u_ref, actuators):
        return self.about(k, x_hat, u_ref, actuators)

    def about(self, k, x_hat, u_ref, actuators):
        """The correction for the tracking error ``x_hat`` against a reference whose
        controls are ``u_ref`` now."""
        if self.lagged:  # the actuators' position sensors
            self.actuator = actuators - u_ref
        parts = [x_hat] + ([self.actuator] if self.lagged else []) + self.past
        c = -self.gains.at(k) @ np.concatenate(parts)
        c = np.clip(u_ref + c, self.lower, self.upper) - u_ref
        if self.delay:
            self.past = [c] + self.past[:-1]
        return c


class WaterTracker(LqrTracker):
    """The LQR fed the velocity relative to the water: the measured velocity over ground less
    the current that a Kalman filter estimates along the plan (fly/current.py). The position
    stays over ground, so a cross-current is met by crabbing, not by sideslip (docs/fly.md)."""

    name = "lqr-water"

    def __init__(self, gains, filter_gains, *args):
        super().__init__(gains, *args)
        self.estimate = current.CurrentEstimate(filter_gains)
        self.deviation = np.zeros(self.nu)  # the actuators' deviation over the last sample

    def correction(self, k, t, x_hat, y_hat, u_ref, actuators):
        if self.lagged:  # the actuators moved over the last sample: the mean of its two ends
            now = actuators - u_ref
            acting, self.deviation = 0.5 * (self.deviation + now), now
        else:  # without lag the correction of dead-time samples ago acted over the last one
            acting = self.deviation
        w = self.estimate.update(k, x_hat, acting)
        x = np.array(x_hat, float)
        x[VEL] -= rotation(y_hat[ATTITUDE]).T @ w
        acts_next = self.past[-1] if self.delay else None  # c_k-delay acts over this sample
        c = self.about(k, x, u_ref, actuators)
        if not self.lagged:
            self.deviation = c if acts_next is None else acts_next
        return c

    def figures(self, t_final):
        """The current's estimate at the last sample, m/s (inertial x, y, z)."""
        return dict(zip(("current_estimate_x", "current_estimate_y", "current_estimate_z"),
                        map(float, self.estimate.current)))


def tracker_gains(plan, scenario):
    """The LQR gains of a plan under a scenario's weights and controller rate."""
    w, model = scenario.lqr, plan.model
    ranges = w.control_fraction * (np.asarray(model.control_upper, float)
                                   - np.asarray(model.control_lower, float))
    q, r = lqr.bryson((w.position, w.attitude_deg, w.velocity, w.rate), ranges)
    return lqr.plan_gains(model.dynamics, plan.reference, plan.t_final, scenario.sensors.rate_hz,
                          q, r, w.final_factor * q, scenario.actuators.time_constant,
                          dead_samples(scenario))


TRACKED = {"lqr", "lqr-water", "replan"}  # the controllers that track with the LQR's gains


def stored_gains(plan, scenario, controllers):
    """The tracker's gains a fly file stores (tracker_gains, as the workers made them), None
    when no controller of the study tracks with them."""
    return tracker_gains(plan, scenario) if TRACKED & set(controllers) else None


def current_filter_gains(plan, scenario, gains):
    """The lqr-water controller's filter along the plan (fly/current.py), at the samples of
    the LQR's ``gains``."""
    times = gains.times
    steps = np.diff(np.append(times, plan.t_final))
    attitudes = np.array([plan.reference(t)[0][ATTITUDE] for t in times])
    p0, q, r = current.noise_variances(scenario.current_filter, scenario.sensors,
                                       scenario.initial_errors,
                                       scenario.current.random_walk)
    return current.filter_gains(gains.a, gains.b, attitudes, steps, p0, q, r)


def dead_samples(scenario):
    """The actuators' dead time in whole controller samples (rounded up)."""
    return int(np.ceil(scenario.actuators.dead_time * scenario.sensors.rate_hz - 1e-9))


class ReplanTracker:
    """Receding-horizon re-planning (solve/replan.py) every 1 / replan.rate_hz seconds from
    the measured state, the LQR tracking the newest plan in between (with the stored plan's
    gains: the plans stay close to it). The real solve time counts: a new plan is used from
    the first sample after its measured solve time (or the latency, if longer) has passed in
    simulated time; one solve runs at a time; a failed solve, or one slower than the re-plan
    period (late), keeps the previous plan. The flight ends at the stored plan's duration."""

    name = "replan"

    def __init__(self, lqr, replanner, plan, scenario):
        self.lqr, self.replanner, self.plan = lqr, replanner, plan
        r = scenario.replan
        self.period, self.latency, self.stop = 1.0 / r.rate_hz, r.latency, r.stop_before_end
        self.next_at = self.period
        self.active = None  # (start time, Trajectory) of the plan flown; None: the stored one
        self.pending = None  # (ready at, start time, Trajectory)
        self.log = []  # one dict per solve: requested, solve_time, ready, applied, outcome
        self.last_command = None

    def correction(self, k, t, x_hat, y_hat, u_ref, actuators):
        if self.pending is not None and t >= self.pending[0] - 1e-12:
            self.active = self.pending[1:]
            self.log[-1]["applied"] = t
            self.pending = None
        if t >= self.next_at - 1e-12 and t < self.plan.t_final - self.stop:
            while self.next_at <= t + 1e-12:
                self.next_at += self.period
            if self.pending is None:
                now = actuators if actuators is not None else self.last_command
                replan = self.replanner.solve(y_hat, t, now)
                ready = t + max(replan.wall_time, self.latency)
                entry = {"requested": t, "solve_time": replan.wall_time, "ready": ready,
                         "applied": math.nan, "iterations": replan.iterations,
                         "outcome": "ok" if replan.success else "failed"}
                if replan.success and replan.wall_time > self.period:
                    entry["outcome"] = "late"
                self.log.append(entry)
                if entry["outcome"] == "ok":
                    self.pending = (ready, t, replan.solution.trajectory)
        if self.active is None:
            c = self.lqr.about(k, x_hat, u_ref, actuators)
        else:
            start, traj = self.active
            s = np.clip((t - start) / traj.t_final, 0.0, 1.0)
            y_new, u_new = traj.states_at([s])[0], traj.controls_at([s])[0]
            c = u_new - u_ref + self.lqr.about(k, error_of(y_hat, y_new), u_new, actuators)
        self.last_command = u_ref + c
        return c

    def figures(self, t_final):
        n = len(self.log)
        applied = sum(np.isfinite(e["applied"]) for e in self.log)
        times = [e["solve_time"] for e in self.log]
        return {"replans": n, "replans_applied": int(applied),
                "replan_rate_hz": applied / t_final if t_final > 0 else 0.0,
                "late": sum(e["outcome"] == "late" for e in self.log),
                "failed": sum(e["outcome"] == "failed" for e in self.log),
                "solve_time_median": float(np.median(times)) if times else math.nan,
                "solve_time_max": float(np.max(times)) if times else math.nan}


def build_replanner(plan, scenario):
    """The maneuver's NLP built once for re-planning (solve/replan.Replanner): the plan's
    scheme on replan.intervals intervals, from the plan's own trim, IPOPT's options of a solve
    from a neighbouring solution."""
    from supercav_cli import api
    from supercav_cli.solve.compiled import default_compiler
    from supercav_cli.solve.ocp_solver import OcpSolver
    from supercav_cli.solve.replan import Replanner

    mcfg, model = plan.mcfg, plan.model
    trim = api.trim(plan.cfg, model)
    man = api.build_maneuver(model, trim, mcfg, "the plan's maneuver config")
    man.set_parameter(plan.value)
    if man.set_stage is not None:
        man.set_stage(True)
    tr = mcfg.transcription
    mesh = api.grid_mesh(mcfg.grid, tr, scenario.replan.intervals)
    options = {**mcfg.solver.for_final_solve(), "tol": scenario.replan.tolerance}
    solver = OcpSolver(man.ocp, mesh, tr.scheme, options,
                       time_scale=mcfg.final_time.guess,
                       compiler=default_compiler(mcfg.compiled_code.enabled,
                                                 mcfg.compiled_code.flags),
                       controls=tr.control_layout)
    return Replanner(solver, plan.trajectory, plan.family.shift_parameters,
                     scenario.replan.max_iter)


def make_controller(name, plan, gains, scenario, replanner=None, filter_gains=None):
    m = plan.model
    if name == "open-loop":
        return OpenLoop(m.n_controls)
    args = (m.n_controls, scenario.actuators.time_constant, dead_samples(scenario),
            m.control_lower, m.control_upper)
    if name == "lqr-water":
        return WaterTracker(gains, filter_gains, *args)
    lqr_ = LqrTracker(gains, *args)
    if name == "lqr":
        return lqr_
    if name == "replan":
        replanner.reset()
        return ReplanTracker(lqr_, replanner, plan, scenario)
    raise ValueError(f"unknown controller {name!r} (allowed: {', '.join(CONTROLLERS)})")


# ----------------------------------------------------------------------------- one run
@dataclass
class RunResult:
    run: int
    controller: str
    parameters: dict
    time: np.ndarray
    states: np.ndarray
    commanded: np.ndarray
    applied: np.ndarray
    end_name: str
    end_value: float
    end_limit: float
    success: bool
    min_clearance: float  # m
    peak_planing_force: float  # N
    saturation_time: float  # s
    sigma_out_of_band_time: float  # s
    finite: bool
    extra: dict = field(default_factory=dict)


def _durations(time):
    """The length of time each breakpoint's piece lasts (the last point: 0)."""
    return np.append(np.diff(time), 0.0)


def judge(plan, truth, scenario, flight):
    """The figures of one flight in the ``truth`` flight's model (the module docstring)."""
    m = truth.model
    tol = Tolerances(position=scenario.success.position,
                     attitude_deg=scenario.success.attitude_deg)
    if plan.family.end_at_any_time:  # the best moment of the flight (overrun included)
        ends = [plan.end_condition(y, tol, t) for y, t in zip(flight.states, flight.time)]
        end = min(ends, key=lambda e: e.value if np.isfinite(e.value) else np.inf)
    else:
        at_end = int(np.argmin(np.abs(flight.time - plan.t_final)))
        end = plan.end_condition(flight.states[at_end], tol)
    figures = {"end_name": end.name, "end_value": float(end.value),
               "end_limit": float(end.limit), "finite": bool(flight.finite),
               "extra": {"end_unit": end.unit}}
    if not flight.finite:
        return {**figures, "success": False, "min_clearance": math.nan,
                "peak_planing_force": math.nan, "saturation_time": math.nan,
                "sigma_out_of_band_time": math.nan}
    # the truth model's contact and loads at the flown states relative to the water: the
    # cavity moves with it (velocities only matter here, the current is uniform)
    n = len(flight.time)
    applied = flight.applied
    if truth.memory:  # the delayed cavity: the loads read the flight's own past
        res = truth.breakdown(flight.time)
    elif flight.sigma is not None and np.all(np.isfinite(flight.sigma)):  # a gas-inventory world
        res = m.breakdown_at_sigma().map(n)(y=flight.relative.T, u=applied.T,
                                            sigma_in=flight.sigma)
    else:
        res = m.breakdown.map(n)(y=flight.relative.T, u=applied.T)
    h_p = np.array(res["h_p"].full()).ravel()
    nc = len(m.component_names)
    forces = np.array(res["forces"].full()).reshape(nc, n, 3)
    planing = np.linalg.norm(forces[m.component_names.index("planing")], axis=1)
    dt = _durations(flight.time)
    lo, hi = np.asarray(m.control_lower, float), np.asarray(m.control_upper, float)
    slack = 1e-6 * np.where(np.isfinite(hi - lo), hi - lo, 1.0)  # IPOPT's relaxed bounds
    beyond = np.any((flight.commanded < lo - slack) | (flight.commanded > hi + slack), axis=1)
    sigma_out = 0.0
    if m.cavitation is not None:
        sigma = np.array(res["sigma"].full()).ravel() * np.ones(n)
        c = m.cavitation
        sigma_out = float(np.sum(dt[(sigma < c.sigma_min) | (sigma > c.sigma_max)]))
    return {**figures, "success": bool(end.ok), "min_clearance": float(-h_p.max()),
            "peak_planing_force": float(planing.max()), "saturation_time": float(np.sum(dt[beyond])),
            "sigma_out_of_band_time": sigma_out}


class Study:
    """A plan, a scenario and the controllers, set up once (per worker process): the LQR
    gains once per plan; a truth model once per distinct set of truth parameters."""

    def __init__(self, plan, scenario, controllers):
        self.plan, self.scenario, self.names = plan, scenario, tuple(controllers)
        self.gains = stored_gains(plan, scenario, self.names)
        self.filter_gains = current_filter_gains(plan, scenario, self.gains) \
            if "lqr-water" in self.names else None
        self.replanner = build_replanner(plan, scenario) if "replan" in self.names else None
        self._truth = {}
        # sigma from depth and speed in the truth model (scenario.physics.sigma: ambient)
        self.cavitation = ambient_cavitation(plan.cfg) \
            if scenario.physics.sigma == "ambient" else None
        self.gas = scenario.physics.gas == "inventory"
        # the delayed cavity in the truth model: the plan's own, or the scenario's choice
        self.delayed = scenario.physics.cavity == "delayed" or \
            plan.cfg.environment.cavitation.memory == "delayed"
        from supercav_cli.errors import ConfigError

        if self.gas and self.delayed:
            raise ConfigError("scenario physics.gas: inventory with the delayed cavity is not "
                              "offered (allowed: gas: inventory with a quasi-steady plan and "
                              "physics.cavity: as_plan, or the delayed cavity with gas: "
                              "as_plan)")
        if self.gas and not plan.cfg.environment.cavitation.ventilated:
            raise ConfigError("scenario physics.gas: inventory needs a plan with a ventilated "
                              "cavity (allowed for this plan: as_plan; a ventilated plan is "
                              "made with -c ventilated.yaml)")

    def truth(self, world_parameters):
        from supercav_cli.model.vehicle import VehicleModel

        key = tuple(sorted(world_parameters.items()))
        if key not in self._truth:
            if len(self._truth) > 4:  # dispersed worlds rarely repeat: keep few
                self._truth.clear()
            model = VehicleModel(truth_params(self.plan.model.params, world_parameters,
                                              self.cavitation,
                                              "delayed" if self.delayed else None))
            eta = model.control_index("thrust")
            if self.delayed:
                from supercav_cli.fly.delayed import DelayedTruth

                self._truth[key] = DelayedTruth(model, self.scenario, eta)
            else:
                gas = None
                if self.gas:
                    from supercav_cli.model.gas import GasInventory

                    gas = GasInventory(model, supply=self.scenario.physics.gas_supply)
                self._truth[key] = TruthFlight(model, self.scenario, eta, gas)
        return self._truth[key]

    def run(self, seed, k):
        """{controller: RunResult} of run k; the same world for every controller."""
        out = {}
        for name in self.names:
            world = sample(self.scenario, seed, k)  # drawn afresh: the same noise for each
            truth = self.truth(world.parameters)
            controller = make_controller(name, self.plan, self.gains, self.scenario,
                                         self.replanner, self.filter_gains)
            flight = fly(self.plan, truth, world, controller, self.scenario)
            figures = judge(self.plan, truth, self.scenario, flight)
            if hasattr(controller, "figures"):  # replan's and lqr-water's own figures
                figures["extra"].update(controller.figures(self.plan.t_final))
            if isinstance(controller, ReplanTracker):
                figures["extra"]["replan_log"] = controller.log
            out[name] = RunResult(k, name, world.parameters, flight.time, flight.states,
                                  flight.commanded, flight.applied, **figures)
        return out


def summary(results):
    """The figures of one controller's runs (a list of RunResult)."""
    n = len(results)
    ok = sum(r.success for r in results)
    miss = np.array([r.end_value for r in results], float)
    clearance = np.array([r.min_clearance for r in results], float)
    low, high = wilson_interval(ok, n)
    finite_miss = miss[np.isfinite(miss)]
    return {"runs": n, "successes": int(ok), "success_rate": ok / n if n else math.nan,
            "wilson_low": low, "wilson_high": high,
            "end_condition": results[0].end_name if results else "",
            "end_limit": results[0].end_limit if results else math.nan,
            "end_unit": results[0].extra.get("end_unit", "") if results else "",
            "mean_miss": float(finite_miss.mean()) if finite_miss.size else math.nan,
            "p95_miss": float(np.percentile(finite_miss, 95)) if finite_miss.size else math.nan,
            "worst_miss": float(miss.max()) if np.all(np.isfinite(miss)) else math.inf,
            "worst_clearance": float(np.nanmin(clearance)) if np.any(np.isfinite(clearance))
            else math.nan,
            "lost_flights": int(sum(not r.finite for r in results)),
            "saturation_time_max": float(max((r.saturation_time for r in results), default=0.0)),
            **_replan_summary(results)}


def _replan_summary(results):
    """The re-planning figures of a replan controller's runs (none for the others)."""
    runs = [r.extra for r in results if "replans" in r.extra]
    if not runs:
        return {}
    solves = sum(r["replans"] for r in runs)
    times = [e["solve_time"] for r in runs for e in r["replan_log"]]
    return {"replan_rate_hz": float(np.mean([r["replan_rate_hz"] for r in runs])),
            "replan_solves": int(solves),
            "late_share": sum(r["late"] for r in runs) / solves if solves else 0.0,
            "failed_share": sum(r["failed"] for r in runs) / solves if solves else 0.0,
            "solve_time_median": float(np.median(times)) if times else math.nan,
            "solve_time_p95": float(np.percentile(times, 95)) if times else math.nan}


# ----------------------------------------------------------------------------- the study
_WORKER = {}  # per process: the Study of (plan path, scenario YAML, controllers)


def _study(plan_path, scenario_yaml, controllers):
    from supercav_cli.config.loader import scenario_from_yaml

    key = (str(plan_path), scenario_yaml, tuple(controllers))
    if _WORKER.get("key") != key:
        _WORKER["key"] = key
        _WORKER["study"] = Study(load_plan(plan_path), scenario_from_yaml(scenario_yaml),
                                 controllers)
    return _WORKER["study"]


def fly_runs(plan_path, scenario_yaml, controllers, seed, runs):
    """[{controller: RunResult}] of the given runs (a worker's task; the Study is built once
    per process)."""
    study = _study(plan_path, scenario_yaml, controllers)
    return [study.run(seed, k) for k in runs]


def _chunks(todo, workers):
    """The runs in tasks small enough that parts are saved and progress heard often."""
    size = max(1, len(todo) // (workers * 8))
    return [todo[i:i + size] for i in range(0, len(todo), size)]


def _fly_on_dask(client, plan_path, scenario_yaml, controllers, seed, todo, record):
    """The runs as tasks on a Dask cluster (the workers read the plan by its absolute path:
    the same machine or a shared file system); cancelled when interrupted."""
    from distributed import as_completed

    from supercav_cli import interrupt

    workers = max(1, len(client.scheduler_info().get("workers", {})))
    with client:
        futures = {client.submit(fly_runs, str(Path(plan_path).resolve()), scenario_yaml,
                                 controllers, seed, chunk, pure=False): chunk
                   for chunk in _chunks(todo, workers)}
        try:
            for future in as_completed(list(futures)):
                for k, result in zip(futures[future], future.result()):
                    record(k, result)
        except BaseException:
            with interrupt.deferred():
                client.cancel(list(futures))
            raise


def run_study(plan_path, scenario_yaml, controllers, runs, seed=0, workers=1, on_run=None,
              done=None, client=None):
    """{controller: [RunResult by run]} of runs 0 .. runs-1, on ``workers`` processes, or on
    the Dask cluster of ``client`` (a connected distributed.Client; sweep.runner.dask_client).
    ``on_run(k, {controller: RunResult})`` hears each finished run (in any order); ``done``:
    the runs finished before ({run: {controller: RunResult}}, a resumed study), not flown
    again. Run k's world depends only on (seed, k), so where a run is flown changes nothing."""
    from supercav_cli.sweep.runner import new_pool, terminate_pool

    done = dict(done or {})
    todo = [k for k in range(runs) if k not in done]

    def record(k, result):
        done[k] = result
        if on_run:
            on_run(k, result)

    if client is not None:
        _fly_on_dask(client, plan_path, scenario_yaml, controllers, seed, todo, record)
    elif workers <= 1 or len(todo) < 2:
        for k in todo:
            record(k, fly_runs(plan_path, scenario_yaml, controllers, seed, [k])[0])
    else:
        chunks = _chunks(todo, workers)
        pool = new_pool(min(workers, len(chunks)))
        try:
            from concurrent.futures import as_completed

            futures = {pool.submit(fly_runs, str(plan_path), scenario_yaml, controllers, seed,
                                   chunk): chunk for chunk in chunks}
            for future in as_completed(futures):
                for k, result in zip(futures[future], future.result()):
                    record(k, result)
        except BaseException:
            terminate_pool(pool)
            raise
        pool.shutdown(wait=True)
    return {name: [done[k][name] for k in range(runs)] for name in controllers}
