"""Fly files, the result of `supercav fly` (layout: docs/hdf5.md, "Fly files").

    /                       kind = "fly", the plan's path, family and maneuver config, the
                            scenario (YAML), seed, controllers, command line, provenance
    /run                    the run index (dimension scale)
    /time                   the flight's time points (dimension scale; the same in every run)
    /parameters/NAME        (run) the drawn truth-model parameters, the current
    /plan/states/NAME       (time) the plan at the flight's time points
    /CONTROLLER/states/NAME (run, time) the flown states (velocity over ground)
    /CONTROLLER/commanded/NAME, /CONTROLLER/applied/NAME  (run, time) the controls
    /CONTROLLER/FIGURE      (run) end_value, success, min_clearance, peak_planing_force,
                            saturation_time, sigma_out_of_band_time, finite
    /CONTROLLER@...         the summary (success rate, Wilson interval, miss, clearance)

xarray: ``xr.open_dataset(f, engine="h5netcdf", group="lqr/states")`` gives the flown states
on (run, time).
"""

import json

import numpy as np

from supercav_cli.config.loader import dump_config
from supercav_cli.config.scenario import TruthParameters
from supercav_cli.model.states import STATE, control_unit
from supercav_cli.results.conventions import atomic_h5, index_scale, time_scale, \
    write_dataset, write_root_attrs

FIGURES = {
    "end_value": ("the end condition's flown value (its unit: @end_unit)", None),
    "success": ("1: the end condition met in the truth model", "1"),
    "min_clearance": ("smallest transom clearance with the truth model's cavity (< 0: in "
                      "the wall)", "m"),
    "peak_planing_force": ("largest planing force on the afterbody", "N"),
    "saturation_time": ("time a command spent beyond its actuator's position limits", "s"),
    "sigma_out_of_band_time": ("time sigma spent outside [sigma_min, sigma_max]", "s"),
    "finite": ("1: the flight stayed finite", "1"),
}
PARAMETER_UNITS = {"cg_shift": "m"}


def write_study(path, plan_path, plan, scenario_yaml, seed, flown, summaries, command_line,
                overwrite=False, gains=None, tracking_errors=()):
    """Write a finished study: ``plan`` the fly.study.Plan flown, ``flown`` {controller:
    [RunResult by run]}, ``summaries`` {controller: summary}; ``gains``: the LQR's
    (fly/lqr.Gains), stored under /lqr_gains, whose design states start with the
    ``tracking_errors`` (their names: fly/errors.ERROR_NAMES)."""
    controllers = list(flown)
    first = flown[controllers[0]]
    n, time = len(first), first[0].time
    with atomic_h5(path, overwrite) as h5:
        write_root_attrs(h5, "fly", command_line, dump_config(plan.cfg), "", True, extra={
            "plan": str(plan_path), "family": plan.mcfg.family,
            "maneuver_config": dump_config(plan.mcfg), "scenario": scenario_yaml, "seed": int(seed),
            "runs": n, "controllers": ", ".join(controllers), "summary": json.dumps(summaries)})
        index_scale(h5, "run", n, "run of the study (its world: seed, run)")
        time_scale(h5, time, long_name="time since the start of the maneuver")
        par = h5.create_group("parameters")
        index_scale(par, "run", n, "run of the study")
        for name in TruthParameters.NAMES:
            write_dataset(par, name, [r.parameters[name] for r in first],
                          PARAMETER_UNITS.get(name, "1"), f"truth model: {name}", ("run",))
        plan_group = h5.create_group("plan").create_group("states")
        time_scale(plan_group, time)
        ref = plan.trajectory.states_at(np.clip(np.asarray(time) / plan.t_final, 0, 1))
        for i, name in enumerate(STATE.names):
            write_dataset(plan_group, name, ref[:, i], STATE.unit(name), f"planned {name}")
        for controller, runs in flown.items():
            _write_controller(h5.create_group(controller), plan, runs, summaries[controller])
        if gains is not None:
            _write_gains(h5.create_group("lqr_gains"), plan, gains, tracking_errors)


def _write_gains(group, plan, gains, tracking_errors):
    """The tracker's gains K_k (du = -K_k s_k; s: the 12 ``tracking_errors``, then the
    actuator deviations and the corrections under way when the design has them)."""
    k = np.asarray(gains.gains)
    time_scale(group, gains.times, name="sample", long_name="controller sample time")
    index_scale(group, "control", k.shape[1], "control: " +
                ", ".join(plan.model.control_names))
    index_scale(group, "design_state", k.shape[2], "design state: " +
                ", ".join(tracking_errors) + " (then actuator deviations, past corrections)")
    write_dataset(group, "gains", k, "control unit per state unit",
                  "LQR gain K_k of each sample: du = -K_k s", ("sample", "control",
                                                              "design_state"))


def _write_controller(group, plan, runs, summary):
    time, n = runs[0].time, len(runs)
    for key, value in summary.items():
        group.attrs[key] = value
    for what, attr in (("states", "states"), ("commanded", "commanded"),
                       ("applied", "applied")):
        sub = group.create_group(what)
        index_scale(sub, "run", n, "run of the study")
        time_scale(sub, time)
        names = STATE.names if what == "states" else plan.model.control_names
        data = np.stack([getattr(r, attr) for r in runs])  # (run, time, k)
        for i, name in enumerate(names):
            unit = STATE.unit(name) if what == "states" else control_unit(name)
            write_dataset(sub, name, data[:, :, i], unit, f"{what} {name}", ("run", "time"))
    index_scale(group, "run", n, "run of the study")
    for name, (long_name, unit) in FIGURES.items():
        values = np.array([getattr(r, name) for r in runs], float)
        write_dataset(group, name, values, unit or runs[0].extra.get("end_unit", "1"),
                      long_name, ("run",))
    group.attrs["end_unit"] = runs[0].extra.get("end_unit", "")
    # a controller's own figures per run: replan's solves, lqr-water's filter at the end
    for table in (REPLAN_FIGURES, WATER_FIGURES):
        if table[0][0] in runs[0].extra:
            for name, unit, long_name in table:
                write_dataset(group, name, [r.extra[name] for r in runs], unit, long_name,
                              ("run",))


REPLAN_FIGURES = (
    ("replans", "1", "re-plans requested"),
    ("replans_applied", "1", "re-plans whose plan was flown"),
    ("replan_rate_hz", "Hz", "plans applied per second of flight"),
    ("late", "1", "re-plans solved slower than the re-plan period (not used)"),
    ("failed", "1", "re-plans that did not converge (not used)"),
    ("solve_time_median", "s", "median solve time of the run's re-plans"),
    ("solve_time_max", "s", "longest solve time of the run's re-plans"),
)
WATER_FIGURES = tuple((f"current_estimate_{axis}", "m/s",
                       f"the estimated current at the end of the flight, inertial {axis}")
                      for axis in "xyz")
