"""Library API behind the command line: each function does one command's work.

The CLI (cli.py) only parses options, prints and maps exceptions to exit codes.
"""

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from supercav_cli.config import load_model_config
from supercav_cli.config.loader import dump_config, load_maneuver_config, package_config
from supercav_cli.io import hdf5
from supercav_cli.model.vehicle import VehicleModel, trajectory_outputs
from supercav_cli.problem import maneuvers
from supercav_cli.problem.trim import solve_trim
from supercav_cli.solve.compiled import default_compiler
from supercav_cli.solve.continuation import continuation
from supercav_cli.solve.ocp_solver import OcpSolver
from supercav_cli.solve.transcription import geometric_grid, uniform_grid
from supercav_cli.solve.verify import Simulator, verify


def load_model(config=None, speed=None, sigma=None):
    cfg = load_model_config(config, speed=speed, sigma=sigma)
    return cfg, VehicleModel(cfg)


def trim(cfg, model, heading=0.0):
    """Solve the configured trim; raises TrimNotFound."""
    t = cfg.trim
    return solve_trim(model, t.speed, heading, t.extra_condition, math.radians(t.max_pitch_deg),
                      t.solver.model_dump())


def trim_summary(model, result):
    """The numbers `supercav trim` prints and stores, as (label, value, unit) rows."""
    der = trajectory_outputs(model, result.state[None, :], result.controls[None, :])
    out = {k: v[0] for k, v in der["outputs"].items()}
    u = dict(zip(model.control_names, result.controls))
    rows = [("speed", result.speed, "m/s"),
            ("thrust", u["thrust"], "N"),
            ("pitch theta (positive nose down)", math.degrees(out["theta"]), "deg"),
            ("angle of attack atan(w/u)", math.degrees(math.atan2(result.state[2],
                                                                  result.state[0])), "deg")]
    for name in model.control_names[1:]:
        rows.append((f"{name} angle", math.degrees(u[name]), "deg"))
    for fin in model.fins:
        rows.append((f"immersion {fin.name}", out[f"immersion_{fin.name}"], "-"))
    rows += [("cavity length", model.cavity_length, "m"),
             ("cavity max diameter", model.cavity_max_diameter, "m"),
             ("alpha_p (body vs cavity axis)", math.degrees(out["alpha_p"]), "deg"),
             ("alpha_p critical (contact)", math.degrees(model.alpha_p_critical), "deg"),
             ("contact margin alpha_p_crit - alpha_p",
              math.degrees(model.alpha_p_critical - out["alpha_p"]), "deg"),
             ("transom clearance -h_p", -out["h_p"], "m"),
             ("equilibrium residual, force", result.residual_force, "N"),
             ("equilibrium residual, moment", result.residual_moment, "N m"),
             ("IPOPT iterations", result.iterations, "-")]
    return rows


def write_trim(path, cfg, model, result, command_line, overwrite=False, extra=None):
    der = trajectory_outputs(model, result.state[None, :], result.controls[None, :])
    with hdf5.atomic_h5(path, overwrite) as h5:
        hdf5.write_root_attrs(h5, "trim", command_line, dump_config(cfg), result.status,
                              result.success, extra)
        hdf5.write_trajectory(h5, model, np.zeros(1), result.state[None, :],
                              result.controls[None, :], der)
        g = h5.create_group("solver")
        hdf5.write_attrs(g, {"status": result.status, "iterations": result.iterations,
                             "wall_time": result.wall_time,
                             "extra_condition": cfg.trim.extra_condition,
                             "residual_force": result.residual_force,
                             "residual_moment": result.residual_moment})


# ============================================================================ maneuvers
class ManeuverNotConverged(Exception):
    """The final solve failed; ``run`` holds the best iterate (written flagged)."""

    def __init__(self, message, run):
        super().__init__(message)
        self.run = run


@dataclass
class ManeuverRun:
    family: str
    parameter: str
    unit: str
    target: float
    reached: float
    solution: object
    stages: list
    verification: object
    trim: object
    maneuver_config: object
    wall_time: float
    build_time: float
    extra: dict = field(default_factory=dict)

    @property
    def converged(self):
        return (self.solution.success and abs(self.reached - self.target) < 1e-9
                and self.finite)

    @property
    def finite(self):
        """No NaN/Inf in the solution or its re-simulation."""
        sol = self.solution
        return bool(np.isfinite(sol.t_final) and np.all(np.isfinite(sol.states))
                    and np.all(np.isfinite(sol.controls))
                    and np.all(np.isfinite(self.verification.states)))


def diagnose_run(solver, sol, verification, mcfg):
    """Plain-language reasons why ``sol`` (the last step of a continuation) failed, most severe
    first (supercav_cli/solve/diagnostics.py). Never raises: a diagnostic must not hide the
    failure it describes."""
    from supercav_cli.solve import diagnostics

    nc = mcfg.no_contact
    labels = {"no_contact": ("no-contact clearance", "m") if nc.kind == "clearance"
              else ("no-contact angle alpha_p", "rad"),
              "intercept": ("intercept (squared miss distance / target radius^2)", "")}
    if mcfg.family == "track":
        radius = mcfg.track.target_radius
        labels["intercept"] = ("intercept", "m", lambda value: (
            f"target missed: miss distance at the final time "
            f"{radius * math.sqrt(max(value, 0.0)):.3g} m, target radius {radius:g} m"))
    try:
        problem = solver.problem
        return diagnostics.diagnose(problem, sol.nlp.x, sol.nlp.g, problem.bounds(),
                                    p=problem.params(), status=sol.status,
                                    resimulated=verification.states, labels=labels)
    except Exception as exc:  # pragma: no cover - reported instead of a traceback
        from supercav_cli import interrupt

        interrupt.check()
        return [f"(diagnostics failed: {type(exc).__name__}: {exc})"]


def grid_nodes(grid):
    if grid.nodes is not None:
        return np.asarray(grid.nodes, float)
    if grid.spacing == "geometric":
        return geometric_grid(grid.intervals, grid.ratio)
    return uniform_grid(grid.intervals)


def load_maneuver(family, path=None, overrides=None, cfg=None):
    """The maneuver file of ``family`` (default: the shipped one), validated; with the model
    config ``cfg`` also checked against the vehicle (names, bounds at the start)."""
    path = Path(path) if path is not None else package_config(f"maneuvers/{family}.yaml")
    return load_maneuver_config(path, overrides, family=family, model_config=cfg)


def resample(solution, nodes):
    """A guess on another grid from a solution: states interpolated at the new nodes, controls
    sampled at the new interval mid-points (T, states, controls)."""
    s_old = solution.time / solution.t_final
    nodes = np.asarray(nodes, float)
    states = np.column_stack([np.interp(nodes, s_old, solution.states[:, i])
                              for i in range(solution.states.shape[1])])
    mids = 0.5 * (nodes[:-1] + nodes[1:])
    idx = np.clip(np.searchsorted(s_old, mids) - 1, 0, len(solution.controls) - 1)
    return solution.t_final, states, solution.controls[idx]


# Extra starts of a continuation step (turns: the previous turn as it is, after the stretched
# one) get a bounded budget: near the optimum they converge in ~20 iterations; measured on the
# 50 deg turn, the unstretched start wandered for 149 iterations and 55 s of inertia
# corrections while the stretched one converged in 17.
EXTRA_START_MAX_ITER = 60


class FamilySolver:
    """One maneuver family on one grid: the NLP built once, then ``solve_at`` (the step of the
    paper's continuation) re-solves it for any parameter value from a neighbouring solution,
    or from the family's kinematic first guess when there is none yet."""

    def __init__(self, model, trim_result, mcfg, source):
        self.model, self.trim, self.mcfg = model, trim_result, mcfg
        self.maneuver = maneuvers.BUILDERS[mcfg.family](model, trim_result, mcfg, source)
        self.nodes = grid_nodes(mcfg.grid)
        built = time.perf_counter()
        compiler = default_compiler(mcfg.compiled_code.enabled, mcfg.compiled_code.flags)
        self.solver = OcpSolver(self.maneuver.ocp, self.nodes, mcfg.transcription,
                                mcfg.solver.model_dump(), time_scale=mcfg.final_time.guess,
                                compiler=compiler)
        self.build_time = time.perf_counter() - built

    def first_guess(self, value):
        man = self.maneuver
        if man.first_guess is not None:
            return man.first_guess(self.nodes, value)
        return maneuvers.trim_guess(self.model, self.trim, self.nodes,
                                    self.mcfg.final_time.guess)

    def solve_at(self, value, base, base_value):
        """The best converged optimum over the starts adapted from ``base`` (a solution at
        ``base_value``; None: the first guess). Its iterations and wall time are those of all
        starts."""
        man = self.maneuver
        man.set_parameter(value)
        if base is None:
            guesses = self.first_guess(value)
        else:
            guesses = man.adapt_guess(base.time, base.states, base.controls, base_value, value)
        if not isinstance(guesses, list):
            guesses = [guesses]
        best, spent = None, (0, 0.0)
        for k, guess in enumerate(guesses):
            sol = self.solver.solve(*guess, max_iter=None if k == 0 else EXTRA_START_MAX_ITER)
            spent = (spent[0] + sol.nlp.iterations, spent[1] + sol.nlp.wall_time)
            better = sol.success and (best is None or not best.success
                                      or sol.nlp.objective < best.nlp.objective)
            if best is None or better:
                best = sol
        best.nlp.iterations, best.nlp.wall_time = spent  # the cost of all starts
        return best


def run_family(cfg, model, mcfg, source, values, on_stage=None, trim_result=None, seed=None,
               on_run=None):
    """Solve the family for each value in turn (the paper's continuation): one NLP build, a
    kinematic first guess, each solution seeding the next value. Returns a ManeuverRun per
    value; stops at the first value that does not converge (raising ManeuverNotConverged with
    the runs so far in ``exc.runs``). ``seed = (value, solution)`` starts the continuation from
    a known solution (any grid) instead of the first guess."""
    start = time.perf_counter()
    tr = trim_result or trim(cfg, model)
    family = FamilySolver(model, tr, mcfg, source)
    man, nodes = family.maneuver, family.nodes
    simulator = Simulator(model.dynamics, mcfg.verification.tol)  # one integrator per family

    c = mcfg.continuation
    runs, base, base_value = [], None, 0.0
    if seed is not None:
        base_value, seed_sol = seed
        t_s, y_s, u_s = resample(seed_sol, nodes)
        base = type("Seed", (), {"time": nodes * t_s, "states": y_s, "controls": u_s})()
    for target in values:
        t0 = time.perf_counter()
        sol, stages, reached = continuation(family.solve_at, target, base_value, c.first_step,
                                            c.step, c.min_step, on_stage, base=base)
        check = verify(model.dynamics, sol.time, sol.states, sol.controls,
                       simulator=simulator)
        run = ManeuverRun(mcfg.family, man.parameter_name, man.parameter_unit, target, reached,
                          sol, stages, check, tr, mcfg,
                          time.perf_counter() - (start if not runs else t0), family.build_time)
        if not run.converged:
            run.extra["diagnostics"] = diagnose_run(family.solver, sol, check, mcfg)
            exc = ManeuverNotConverged(
                f"{mcfg.family} to {man.parameter_name} {target:g} {man.parameter_unit} not "
                f"found: the last step ({stages[-1].value:g} {man.parameter_unit}) ended with "
                f"IPOPT {sol.status} after {sol.nlp.iterations} iterations; largest violation "
                f"{sol.max_violation:.3g} in '{sol.worst_group}'; continuation reached "
                f"{reached:g} {man.parameter_unit}", run)
            exc.runs = runs
            exc.diagnostics = run.extra["diagnostics"]
            raise exc
        runs.append(run)
        if on_run:
            on_run(run)
        base, base_value = sol, target
    return runs


def run_maneuver(cfg, model, mcfg, source, on_stage=None, trim_result=None):
    """Trim, continuation from the trim guess to the target, verification."""
    target = mcfg.target()
    return run_family(cfg, model, mcfg, source, [target], on_stage, trim_result)[0]


def maneuver_summary(model, run):
    """Key figures of a maneuver run (JSON-serializable)."""
    sol = run.solution
    der = trajectory_outputs(model, sol.states, np.vstack([sol.controls, sol.controls[-1:]]))
    out = der["outputs"]
    i_t = model.control_index("thrust")
    summary = {
        "family": run.family,
        run.parameter: run.target,
        "converged": bool(run.converged),
        "status": sol.status,
        "duration_s": float(sol.t_final),
        "peak_thrust_N": float(sol.controls[:, i_t].max()),
        "peak_alpha_p_deg": float(np.degrees(np.abs(out["alpha_p"]).max())),
        "alpha_p_critical_deg": float(np.degrees(model.alpha_p_critical)),
        "contact": bool(np.any(out["h_p"] > 0)),
        "iterations_final": int(sol.nlp.iterations),
        "iterations_total": int(sum(s.iterations for s in run.stages)),
        "continuation_steps": len(run.stages),
        "solve_time_s": float(sum(s.wall_time for s in run.stages)),
        "build_time_s": float(run.build_time),
        "wall_time_s": float(run.wall_time),
        "objective": float(sol.nlp.objective),
        "max_constraint_violation": float(sol.max_violation),
        "verification": run.verification.as_dict(),
    }
    if run.extra.get("diagnostics"):
        summary["diagnostics"] = list(run.extra["diagnostics"][:3])
    if run.family == "dive":
        summary["final_depth_error_m"] = float(abs(out["depth"][-1] - run.target))
    if run.family == "track":
        tgt = maneuvers.target_path(run.maneuver_config.track, run.target, sol.time)
        summary["miss_distance_m"] = float(np.linalg.norm(sol.states[-1, 6:9] - tgt[-1]))
        summary["target_radius_m"] = float(run.maneuver_config.track.target_radius)
    if run.family == "turn":
        turned = np.degrees(out["psi"][-1] - out["psi"][0])
        summary["final_heading_error_deg"] = float(abs((turned - run.target + 180) % 360 - 180))
        summary["peak_roll_deg"] = float(np.degrees(np.abs(out["phi"]).max()))
        summary["peak_pitch_deg"] = float(np.degrees(np.abs(out["theta"]).max()))
    return summary, der


def maneuver_attrs(run):
    """Attributes that describe one maneuver case (root of a file, or a sweep group)."""
    return {"maneuver_config": yaml.safe_dump(run.maneuver_config.model_dump(mode="json"),
                                              sort_keys=False),
            "parameter": run.parameter,
            "parameter_value": run.target,
            "parameter_reached": run.reached,
            "last_step_value": run.stages[-1].value,
            "parameter_unit": run.unit}


def write_maneuver_group(h5, model, run, der):
    """The trajectory layout of one maneuver into a file root or a sweep case group."""
    sol = run.solution
    extra = None
    if run.family == "track":
        tgt = maneuvers.target_path(run.maneuver_config.track, run.target, sol.time)
        extra = {f"target_{a}": (tgt[:, i], "m") for i, a in enumerate("xyz")}
    hdf5.write_trajectory(h5, model, sol.time, sol.states, sol.controls, der, extra)
    h5["controls"].attrs["layout"] = "piecewise constant: value i holds on [time[i], time[i+1])"
    h5["forces"].attrs["controls"] = "node i uses the control of interval i (last: n-1)"
    g = h5.create_group("solver")
    hdf5.write_attrs(g, {"status": sol.status, "converged": run.converged,
                         "iterations": sol.nlp.iterations,
                         "objective": sol.nlp.objective, "final_time": sol.t_final,
                         "wall_time": sol.nlp.wall_time, "build_time": run.build_time,
                         "total_wall_time": run.wall_time,
                         "max_constraint_violation": sol.max_violation,
                         "worst_constraint_group": sol.worst_group,
                         "cost_time_squared": sol.cost_time,
                         "cost_rate_integral": sol.cost_rates,
                         "transcription": run.maneuver_config.transcription,
                         "intervals": len(sol.controls)})
    if run.extra.get("diagnostics"):
        g.attrs["diagnostics"] = "\n".join(run.extra["diagnostics"])
    stages = np.array([(s.value, s.success, s.iterations, s.wall_time, s.t_final)
                       for s in run.stages], float)
    ds = g.create_dataset("continuation", data=stages)
    ds.attrs["columns"] = f"{run.parameter}, converged, iterations, wall_time, final_time"
    ds.attrs["units"] = f"{run.unit}, 1, 1, s, s"
    g = h5.create_group("verification")
    hdf5.write_attrs(g, run.verification.as_dict())
    g.attrs["method"] = "CVODES (BDF, adaptive), piecewise-constant optimal controls"
    hdf5.write_trajectory_states(g, model, run.verification.states)


def write_maneuver(path, cfg, model, run, command_line, overwrite=False, extra=None):
    summary, der = maneuver_summary(model, run)
    with hdf5.atomic_h5(path, overwrite) as h5:
        hdf5.write_root_attrs(h5, run.family, command_line, dump_config(cfg),
                              run.solution.status, run.converged,
                              {**maneuver_attrs(run), **(extra or {})})
        write_maneuver_group(h5, model, run, der)
    return summary


def not_converged_path(path):
    path = Path(path)
    return path.with_name(path.stem + ".not-converged" + path.suffix)


@dataclass
class StoredRun:
    """What a result file needs to be computed again: its kind and resolved configs."""

    path: Path
    kind: str
    cfg: object
    maneuver_config: object  # None for a trim; for a sweep the dict of sweep.stored_sweep
    command_line: str
    version: str


def load_stored_run(path):
    """The stored, fully resolved configs of a trim or maneuver file (not the paths named in
    its command line, which may have moved). ConfigError for anything else."""
    from supercav_cli.config.loader import (ConfigError, maneuver_config_from_yaml,
                                            model_config_from_yaml)

    path = Path(path)
    with hdf5.open_result(path) as h5:
        attrs = dict(h5.attrs)
    kind = str(attrs.get("kind", ""))
    if "config" not in attrs or kind not in ("trim", "dive", "turn", "track", "sweep"):
        raise ConfigError(f"{path}: not a supercav result file (no kind or config)")
    if kind == "sweep":
        from supercav_cli.sweep import stored_sweep

        stored = stored_sweep(path)
        cfg = model_config_from_yaml(stored["config"], f"{path}[config]")
        return StoredRun(path, kind, cfg, stored, stored["command_line"], stored["version"])
    cfg = model_config_from_yaml(attrs["config"], f"{path}[config]")
    mcfg = None
    if kind != "trim":
        if "maneuver_config" not in attrs:
            raise ConfigError(f"{path}: a {kind} file without a stored maneuver_config")
        mcfg = maneuver_config_from_yaml(attrs["maneuver_config"], f"{path}[maneuver_config]")
    return StoredRun(path, kind, cfg, mcfg, str(attrs.get("command_line", "")),
                     str(attrs.get("supercav_version", "")))


def verify_file(path, tol=1e-9):
    """Re-integrate a stored maneuver with its stored config; returns the figures."""
    from supercav_cli.config.loader import ConfigError, model_config_from_yaml

    path = Path(path)
    with hdf5.open_result(path) as h5:
        if "config" not in h5.attrs or "states" not in h5:
            raise ConfigError(f"{path}: not a supercav result file (no config or states)")
        cfg = model_config_from_yaml(h5.attrs["config"], f"{path}[config]")
        model = VehicleModel(cfg)
        time_ = h5["time"][()]
        if len(time_) < 2:
            raise ConfigError(f"{path}: holds a single point (a trim?), nothing to re-integrate")
        states = np.column_stack([h5["states"][n][()] for n in model.state_names])
        controls = np.column_stack([h5["controls"][n][()] for n in model.control_names])
    return verify(model.dynamics, time_, states, controls, tol)
