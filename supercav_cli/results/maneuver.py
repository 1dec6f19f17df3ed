"""Trim and maneuver files: summaries, writing, reading them back, flying a stored plan again
(`supercav verify`), and what a file needs to be computed again (`supercav rerun`). A trim
file has a maneuver file's layout on one point. The layout is docs/hdf5.md; the netCDF-4 /
CF conventions are conventions.py's.
"""

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.loader import dump_config, maneuver_config_from_yaml, \
    model_config_from_yaml
from supercav_cli.config.physics import build_model, flight_path_check
from supercav_cli.families import FAMILIES
from supercav_cli.families import family as family_of
from supercav_cli.model.memory import delayed_cavity, memory_inputs, trajectory_history
from supercav_cli.model.states import STATE, shown_name
from supercav_cli.model.vehicle import trajectory_outputs
from supercav_cli.problem.acceptance import Tolerances
from supercav_cli.problem.trajectory import Trajectory
from supercav_cli.results import conventions
from supercav_cli.solve.refine import ROW_COLUMNS, ROW_UNITS
from supercav_cli.solve.verify import Simulator, flight_check

# the time axis of /continuation_solution: its own points, so its own name (netCDF groups see
# their parents' dimensions, and the root's ``time`` has other points)
CONTINUATION_TIME = "continuation_time"
FLIGHT_METHOD = ("CVODES (BDF, adaptive) from the initial state with the controls as stored "
                 "(controls@layout), compared at every point of time")
# with the delayed cavity the plan is flown as a delay-differential equation
# (solve/flight_memory.py)
DELAYED_FLIGHT_METHOD = ("RK4 (0.5 ms steps, halved when the flight turns non-finite) of the "
                         "delay-differential equation, the past from the flight itself and the "
                         "trimmed straight flight before t = 0, with the controls as stored "
                         "(controls@layout), compared at every point of time")


def flight_method(model):
    return FLIGHT_METHOD if model.memory is None else DELAYED_FLIGHT_METHOD


def trim_summary(model, result):
    """The numbers `supercav trim` prints and stores, as (label, value, unit) rows."""
    der = trajectory_outputs(model, result.state[None, :], result.controls[None, :])
    out = {k: v[0] for k, v in der["outputs"].items()}
    u = dict(zip(model.control_names, result.controls))
    rows = [("speed", result.speed, "m/s"),
            ("thrust", u["thrust"], "N"),
            ("pitch theta (positive nose down)", math.degrees(out["theta"]), "deg"),
            ("angle of attack atan(w/u)", math.degrees(math.atan2(
                result.state[STATE.index("w")], result.state[STATE.index("u")])), "deg")]
    for name in model.control_names[1:]:
        if name == "ventilation":
            rows.append(("ventilation gas flow", u[name], "m^3/s"))
        else:
            rows.append((f"{shown_name(name)} angle", math.degrees(u[name]), "deg"))
    if model.cavitation is not None:
        rows += [("cavitation number sigma", out["sigma"], "-"),
                 ("cavity pressure", out["cavity_pressure"], "Pa")]
    for fin in model.fins:
        rows.append((f"immersion {shown_name(fin.name)}", out[f"immersion_{fin.name}"], "-"))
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
    with conventions.atomic_h5(path, overwrite) as h5:
        conventions.write_root_attrs(h5, "trim", command_line, dump_config(cfg), result.status,
                                     result.success, extra)
        conventions.write_trajectory(h5, model, np.zeros(1), result.state[None, :],
                                     result.controls[None, :], der)
        g = h5.create_group("solver")
        conventions.write_attrs(g, {"status": result.status, "iterations": result.iterations,
                                    "wall_time": result.wall_time,
                                    "extra_condition": cfg.trim.extra_condition,
                                    "residual_force": result.residual_force,
                                    "residual_moment": result.residual_moment})


def maneuver_summary(model, run):
    """Key figures of a maneuver run (JSON-serializable)."""
    sol = run.solution
    history = trajectory_history(sol.trajectory, sol.states[0], sol.controls_at_points[0])
    # the outputs with the cavity the plan was solved with (the delayed one reads the past)
    inputs = None if model.memory is None else memory_inputs(model, sol.time, history)
    der = trajectory_outputs(model, sol.states, sol.controls_at_points, inputs)
    out = der["outputs"]
    # the transom against the delayed (Logvinovich) cavity of the plan's own past, by the
    # exact closest-point evaluation (docs/cavity-physics.md): whatever the model solved with
    memory = delayed_cavity(model, sol.time, history)
    out["h_p_delayed"], out["alpha_p_delayed"] = memory.h_p, memory.alpha_p
    i_t = model.control_index("thrust")
    mesh = sol.mesh
    fam = family_of(run.family)
    summary = {
        "family": run.family,
        fam.primary.name: run.value,
        run.parameter: run.target,
        "converged": bool(run.converged),
        "verified": bool(run.verified),
        "status": sol.status,
        "duration_s": float(sol.t_final),
        "final_time_at_bound": final_time_at_bound(run) or None,
        "peak_thrust_N": float(sol.controls[:, i_t].max()),
        # with the cavity the plan was solved with (the delayed one with a memory)
        "peak_alpha_p_deg": float(np.degrees(np.abs(out["alpha_p"]).max())),
        "alpha_p_critical_deg": float(np.degrees(model.alpha_p_critical)),
        "contact": bool(np.any(out["h_p"] > 0)),
        "min_transom_clearance_m": float(np.min(-out["h_p"])),
        "min_transom_clearance_delayed_m": memory.min_clearance,
        "peak_planing_force_N": float(np.linalg.norm(der["forces"]["planing"], axis=1).max()),
        "transcription": run.transcription_label or run.maneuver_config.transcription.label(),
        "mesh": {"intervals": int(mesh.n), "points": int(len(sol.time)),
                 "min_degree": int(mesh.degrees.min()), "max_degree": int(mesh.degrees.max())},
        "refinements": max(len(run.refinement) - 1, 0),
        "iterations_final": int(sol.nlp.iterations),
        "iterations_total": run.iterations_total,
        "continuation_steps": len(run.stages),
        "solve_time_s": run.solve_time,
        "build_time_s": float(run.build_time),
        "wall_time_s": float(run.wall_time),
        "objective": float(sol.nlp.objective),
        "max_constraint_violation": float(sol.max_violation),
        # the same object as `supercav verify --json` prints (and [] when the plan flies)
        "verification": {**run.verification.as_dict(), "failures": run.verification.failures()},
    }
    if run.extra.get("diagnostics"):
        summary["diagnostics"] = list(run.extra["diagnostics"][:3])
    if model.cavitation is not None:
        summary["sigma_range"] = [float(out["sigma"].min()), float(out["sigma"].max())]
        if "ventilation" in model.control_names:
            gas_flow = sol.controls[:, model.control_index("ventilation")]
            summary["peak_ventilation_m3_s"] = float(gas_flow.max())
    summary.update(fam.summary(run.maneuver_config, run.value, sol, out, run.verification))
    return summary, der


# a final time within this fraction of a bound of final_time is held there
AT_BOUND = 1e-6


def final_time_at_bound(run):
    """'min' or 'max' when the solution's final time is held at that bound of the maneuver's
    final_time (not a minimum-time result), else ''."""
    ft, t = run.maneuver_config.final_time, float(run.solution.t_final)
    if ft.min == ft.max:  # a fixed final time: held by design
        return ""
    for name, bound in (("min", ft.min), ("max", ft.max)):
        if abs(t - bound) <= AT_BOUND * max(bound, 1.0):
            return name
    return ""


def maneuver_attrs(run):
    """Attributes that describe one maneuver case (root of a file, or a sweep group)."""
    return {"maneuver_config": dump_config(run.maneuver_config, width=80),
            "final_time_at_bound": final_time_at_bound(run),
            "parameter": run.parameter,
            "parameter_value": run.target,
            "parameter_reached": run.reached,
            "last_step_value": run.stages[-1].value,
            "last_step_parameter": (run.stage_parameter or (run.parameter,))[0],
            "parameter_unit": run.unit,
            "verified": bool(run.verified)}


def flight_attrs(check):
    """The flight check as flat HDF5 attributes."""
    attrs = {k: v for k, v in check.as_dict().items() if not isinstance(v, (dict, list))}
    for key, value in check.tolerances.__dict__.items():
        attrs[f"tolerance_{key}"] = float(value)
    if check.end is not None:
        attrs.update({"end_condition": check.end.name, "end_condition_value": check.end.value,
                      "end_condition_limit": check.end.limit,
                      "end_condition_unit": check.end.unit, "end_condition_ok": check.end.ok})
    for p in check.path:  # the path constraints on the flight, one attribute set each
        key = f"path_{p.key}"
        attrs.update({f"{key}_value": p.value, f"{key}_limit": p.limit, f"{key}_ok": p.ok})
    attrs["failures"] = "\n".join(check.failures())
    return attrs


def write_maneuver_group(h5, model, run, der):
    """The trajectory layout of one maneuver into a file root or a sweep case group."""
    sol = run.solution
    extra = family_of(run.family).extra_outputs(run.maneuver_config, run.value, sol.time)
    layout = run.solver.problem.control_layout
    conventions.write_trajectory(h5, model, sol.time, sol.states, sol.controls, der, extra,
                                 control_time=sol.control_time, layout=layout.describe())
    h5["forces"].attrs["controls"] = "computed with the control that acts at each point"
    g = h5.create_group("solver")
    mcfg = run.maneuver_config
    conventions.write_attrs(g, {"status": sol.status, "converged": run.converged,
                                "iterations": sol.nlp.iterations,
                                "objective": sol.nlp.objective, "final_time": sol.t_final,
                                "wall_time": sol.nlp.wall_time, "build_time": run.build_time,
                                "total_wall_time": run.wall_time,
                                "max_constraint_violation": sol.max_violation,
                                "worst_constraint_group": sol.worst_group,
                                "cost_time_squared": sol.cost_time,
                                "cost_rate_integral": sol.cost_rates,
                                "transcription": sol.scheme,
                                "transcription_label": run.transcription_label
                                or mcfg.transcription.label(),
                                "control_layout": layout.name,
                                "intervals": int(sol.mesh.n),
                                "points": int(len(sol.time))})
    if run.extra.get("diagnostics"):
        g.attrs["diagnostics"] = "\n".join(run.extra["diagnostics"])
    stages = [(s.value, s.success, s.iterations, s.wall_time, s.t_final)
              for s in run.stages if not s.note]
    name, unit = run.stage_parameter or (run.parameter, run.unit)
    ds = conventions.write_table(g, "continuation", stages,
                                 (name, "converged", "iterations", "wall_time", "final_time"),
                                 (unit or "1", "1", "1", "s", "s"), f"continuation steps in {name}")
    cont = mcfg.continuation
    ds.attrs["transcription"] = (cont.transcription or mcfg.transcription).label()
    conventions.write_mesh(g, sol.mesh)
    if run.refinement:
        conventions.write_table(g, "refinement", [r.row() for r in run.refinement],
                                ROW_COLUMNS, ROW_UNITS, "meshes solved until the plan flies")
    g = h5.create_group("verification")
    conventions.write_attrs(g, flight_attrs(run.verification))
    g.attrs["method"] = flight_method(model)
    conventions.write_states(g, model, run.verification.states, sol.time)
    if run.step_solution is not None:
        write_continuation_solution(h5, model, run)


def write_continuation_solution(h5, model, run):
    """The continuation's own solution at the target (its transcription: the paper's
    midpoint rule in the shipped maneuvers) and its flight, in /continuation_solution."""
    sol, check = run.step_solution, run.step_check
    cont = run.maneuver_config.continuation
    g = h5.create_group("continuation_solution")
    label = (cont.transcription or run.maneuver_config.transcription).label()
    conventions.write_attrs(g, {"transcription": sol.scheme, "transcription_label": label,
                                "intervals": int(sol.mesh.n), "final_time": sol.t_final,
                                "objective": sol.nlp.objective, "status": sol.status,
                                "iterations": sol.nlp.iterations})
    layout = run.step_solver.problem.control_layout
    conventions.write_plan(g, model, sol.time, sol.states, sol.controls, sol.control_time,
                           layout.describe(), dim=CONTINUATION_TIME)
    v = g.create_group("verification")
    conventions.write_attrs(v, flight_attrs(check))
    v.attrs["method"] = flight_method(model)
    conventions.write_states(v, model, check.states, sol.time, dim=CONTINUATION_TIME)


def write_maneuver(path, cfg, model, run, command_line, overwrite=False, extra=None):
    summary, der = maneuver_summary(model, run)
    with conventions.atomic_h5(path, overwrite) as h5:
        conventions.write_root_attrs(h5, run.family, command_line, dump_config(cfg),
                                     run.solution.status, run.converged,
                                     {**maneuver_attrs(run), **(extra or {})})
        write_maneuver_group(h5, model, run, der)
    return summary


def not_converged_path(path):
    path = Path(path)
    return path.with_name(path.stem + ".not-converged" + path.suffix)


def not_verified_path(path):
    """Where a converged plan that does not fly is written (never over ``path``)."""
    path = Path(path)
    return path.with_name(path.stem + ".not-verified" + path.suffix)


@dataclass
class StoredRun:
    """What a result file needs to be computed again: its kind and resolved configs."""

    path: Path
    kind: str
    cfg: object
    maneuver_config: object  # None for a trim and a sweep (see sweep.stored_sweep)
    command_line: str
    version: str


def design_file_refused(path):
    """The one line for a design file given where a single maneuver file is expected."""
    return (f"{path}: a design file (supercav design), not a single maneuver file (allowed: "
            f"a file of supercav dive, turn, track or climb); its legs, each already flown, "
            f"are its groups /baseline/LEG and /optimal/LEG, and `-c "
            f"{Path(path).with_suffix('.config.yaml')}` flies the optimal vehicle in any "
            f"command")


def load_stored_run(path):
    """The stored, fully resolved configs of a trim or maneuver file (not the paths named in
    its command line, which may have moved). ConfigError for anything else."""
    path = Path(path)
    try:
        with conventions.open_h5(path) as h5:
            attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in h5.attrs.items()}
    except (OSError, RuntimeError, KeyError, ValueError) as exc:  # damaged bytes
        raise ConfigError(f"{path}: damaged supercav result file "
                          f"({' '.join(str(exc).split())[:200]})") from None
    kind = str(attrs.get("kind", ""))
    if kind == "design":
        raise ConfigError(design_file_refused(path))
    if "config" not in attrs or kind not in ("trim", "sweep", *FAMILIES):
        raise ConfigError(f"{path}: not a supercav result file (no kind or config)")
    if kind == "sweep":  # its cases: results.sweep.stored_sweep
        cfg = model_config_from_yaml(attrs["config"], f"{path}[config]")
        return StoredRun(path, kind, cfg, None, str(attrs.get("command_line", "")),
                         str(attrs.get("supercav_version", "")))
    cfg = model_config_from_yaml(attrs["config"], f"{path}[config]")
    mcfg = None
    if kind != "trim":
        if "maneuver_config" not in attrs:
            raise ConfigError(f"{path}: a {kind} file without a stored maneuver_config")
        mcfg = maneuver_config_from_yaml(attrs["maneuver_config"], f"{path}[maneuver_config]")
    return StoredRun(path, kind, cfg, mcfg, str(attrs.get("command_line", "")),
                     str(attrs.get("supercav_version", "")))


def read_trajectory(h5, model):
    """The stored plan as a Trajectory, with the controls laid out as /controls@layout says
    (files written before the layout was stored: constant on the intervals of /time)."""
    time_ = h5[CONTINUATION_TIME if CONTINUATION_TIME in h5 else "time"][()]
    states = np.column_stack([h5["states"][n][()] for n in model.state_names])
    controls = np.column_stack([h5["controls"][n][()] for n in model.control_names])
    layout_text = str(h5["controls"].attrs.get("layout", "piecewise constant"))
    layout = "linear" if layout_text.startswith("piecewise linear") else "constant"
    t_final = float(time_[-1])
    if "control_time" in h5["controls"]:
        control_s = h5["controls/control_time"][()] / t_final
    else:
        control_s = time_[:-1] / t_final
    nodes = h5["solver/mesh_nodes"][()] if "solver/mesh_nodes" in h5 else None
    # a damaged file must not fly something else than what was stored
    if states.shape[0] != len(time_):
        raise ValueError(f"{states.shape[0]} state values for {len(time_)} time points")
    if not (len(control_s) == controls.shape[0] >= 1):
        raise ValueError(f"{controls.shape[0]} control values for {len(control_s)} control "
                         f"times")
    if not (t_final > 0 and np.all(np.diff(time_) > 0) and np.all(np.diff(control_s) > 0)):
        raise ValueError("time or control_time is not increasing from 0 to a positive end")
    return Trajectory(t_final, time_ / t_final, states, layout, control_s, controls, nodes)


def stored_trajectory(path, model):
    """The plan stored in the maneuver file ``path`` as a Trajectory of ``model``; ConfigError
    for a damaged file (what `supercav fly` flies)."""
    try:
        with conventions.open_h5(path) as h5:
            return read_trajectory(h5, model)
    except (KeyError, ValueError, OSError, RuntimeError) as exc:
        raise ConfigError(f"{path}: damaged supercav result file "
                          f"({' '.join(str(exc).split())[:200]})") from None


def verify_file(path, tol=1e-9):
    """Fly a stored maneuver with its stored controls and config; returns the FlightCheck
    against the stored maneuver's tolerances and end condition. A damaged file (missing
    datasets or attributes, wrong lengths) is a ConfigError naming what is wrong."""
    path = Path(path)
    try:
        return _verify_file(path, tol)
    except (KeyError, ValueError, IndexError, TypeError, OSError, AttributeError,
            RuntimeError) as exc:  # h5py: OSError / RuntimeError on damaged bytes
        text = " ".join(str(exc).split()) or type(exc).__name__
        raise ConfigError(f"{path}: damaged supercav result file ({text[:200]})") from None


def _verify_file(path, tol):
    with conventions.open_h5(path) as h5:
        if h5.attrs.get("kind") == "sweep":
            raise ConfigError(f"{path}: a sweep file (allowed: a single maneuver file; each "
                              f"case of a sweep is verified when it is solved, see its "
                              f"/case_NNN/verification)")
        if h5.attrs.get("kind") == "design":
            raise ConfigError(design_file_refused(path))
        if "config" not in h5.attrs or "states" not in h5:
            raise ConfigError(f"{path}: not a supercav result file (no config or states)")
        kind = h5.attrs.get("kind")
        if kind not in FAMILIES:
            raise ConfigError(f"{path}: not a maneuver file (kind {kind!r}; allowed: "
                              f"{', '.join(FAMILIES)})")
        if "maneuver_config" not in h5.attrs:
            raise ConfigError(f"{path}: damaged supercav result file (no maneuver_config: its "
                              f"tolerances and end condition are unknown)")
        cfg = model_config_from_yaml(h5.attrs["config"], f"{path}[config]")
        model = build_model(cfg)
        if len(h5["time"]) < 2:
            raise ConfigError(f"{path}: holds a single point (a trim?), nothing to re-integrate")
        traj = read_trajectory(h5, model)
        if not (np.all(np.isfinite(traj.states)) and np.all(np.isfinite(traj.controls))):
            raise ConfigError(f"{path}: the stored plan holds NaN or Inf values (nothing to "
                              f"fly)")
        mcfg = None
        if "maneuver_config" in h5.attrs:
            mcfg = maneuver_config_from_yaml(h5.attrs["maneuver_config"],
                                             f"{path}[maneuver_config]")
    tol_ = mcfg.verification.tolerances() if mcfg is not None else Tolerances()
    end = None
    if mcfg is not None:
        fam, value, y0 = family_of(mcfg.family), mcfg.section_value(), traj.states[0]
        end = lambda state, t_final: fam.end_condition(  # noqa: E731
            mcfg, value, y0, state, t_final, tol_)
    path = flight_path_check(model, mcfg) if mcfg is not None else None
    return flight_check(traj, simulator_for(model, traj, tol), tol_, end, path)


def simulator_for(model, trajectory, tol=1e-9):
    """What flies a stored plan of ``model``: CVODES, or with the delayed cavity the
    delay-differential flight (the plan's first controls held before t = 0, as the trim's)."""
    if model.memory is None:
        return Simulator(model.dynamics, tol)
    from supercav_cli.solve.flight_memory import MemorySimulator

    mem = model.memory
    return MemorySimulator(mem.dynamics, mem.delays, mem.quantities,
                           trajectory.controls_at([0.0])[0])
