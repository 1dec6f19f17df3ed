"""The result file of `supercav fly` (layout: docs/hdf5.md, "fly files").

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
import pickle
from pathlib import Path

import numpy as np

from supercav_cli.config.loader import dump_config
from supercav_cli.config.scenario import TruthParameters
from supercav_cli.io import hdf5
from supercav_cli.model.states import STATE, control_unit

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


def write_study(path, plan_path, plan, scenario_yaml, seed, results, summaries, command_line,
                overwrite=False, gains=None):
    """Write a finished study: ``results`` {controller: [RunResult by run]}; ``gains``: the
    LQR's (fly/lqr.Gains), stored under /lqr_gains."""
    controllers = list(results)
    first = results[controllers[0]]
    n, time = len(first), first[0].time
    with hdf5.atomic_h5(path, overwrite) as h5:
        hdf5.write_root_attrs(h5, "fly", command_line, dump_config(plan.cfg), "", True, extra={
            "plan": str(plan_path), "family": plan.mcfg.family,
            "maneuver_config": dump_config(plan.mcfg), "scenario": scenario_yaml, "seed": int(seed),
            "runs": n, "controllers": ", ".join(controllers), "summary": json.dumps(summaries)})
        hdf5.index_scale(h5, "run", n, "run of the study (its world: seed, run)")
        hdf5.time_scale(h5, time, long_name="time since the start of the maneuver")
        par = h5.create_group("parameters")
        hdf5.index_scale(par, "run", n, "run of the study")
        for name in TruthParameters.NAMES:
            hdf5._dataset(par, name, [r.parameters[name] for r in first],
                          PARAMETER_UNITS.get(name, "1"), f"truth model: {name}", ("run",))
        plan_group = h5.create_group("plan").create_group("states")
        hdf5.time_scale(plan_group, time)
        ref = plan.trajectory.states_at(np.clip(np.asarray(time) / plan.t_final, 0, 1))
        for i, name in enumerate(STATE.names):
            hdf5._dataset(plan_group, name, ref[:, i], STATE.unit(name), f"planned {name}")
        for controller, runs in results.items():
            _write_controller(h5.create_group(controller), plan, runs, summaries[controller])
        if gains is not None:
            _write_gains(h5.create_group("lqr_gains"), plan, gains)


def _write_gains(group, plan, gains):
    """The tracker's gains K_k (du = -K_k s_k; s: the 12 tracking errors of fly/errors.py,
    then the actuator deviations and the corrections under way when the design has them)."""
    from supercav_cli.fly.errors import ERROR_NAMES

    k = np.asarray(gains.gains)
    hdf5.time_scale(group, gains.times, name="sample", long_name="controller sample time")
    hdf5.index_scale(group, "control", k.shape[1], "control: " +
                     ", ".join(plan.model.control_names))
    hdf5.index_scale(group, "design_state", k.shape[2], "design state: " +
                     ", ".join(ERROR_NAMES) + " (then actuator deviations, past corrections)")
    hdf5._dataset(group, "gains", k, "control unit per state unit",
                  "LQR gain K_k of each sample: du = -K_k s", ("sample", "control",
                                                              "design_state"))


def _write_controller(group, plan, runs, summary):
    time, n = runs[0].time, len(runs)
    for key, value in summary.items():
        group.attrs[key] = value
    for what, attr in (("states", "states"), ("commanded", "commanded"),
                       ("applied", "applied")):
        sub = group.create_group(what)
        hdf5.index_scale(sub, "run", n, "run of the study")
        hdf5.time_scale(sub, time)
        names = STATE.names if what == "states" else plan.model.control_names
        data = np.stack([getattr(r, attr) for r in runs])  # (run, time, k)
        for i, name in enumerate(names):
            unit = STATE.unit(name) if what == "states" else control_unit(name)
            hdf5._dataset(sub, name, data[:, :, i], unit, f"{what} {name}", ("run", "time"))
    hdf5.index_scale(group, "run", n, "run of the study")
    for name, (long_name, unit) in FIGURES.items():
        values = np.array([getattr(r, name) for r in runs], float)
        hdf5._dataset(group, name, values, unit or runs[0].extra.get("end_unit", "1"),
                      long_name, ("run",))
    group.attrs["end_unit"] = runs[0].extra.get("end_unit", "")
    if "replans" in runs[0].extra:  # the replan controller: its solves per run
        for name, unit, long_name in REPLAN_FIGURES:
            hdf5._dataset(group, name, [r.extra[name] for r in runs], unit, long_name,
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


def digest(path):
    """SHA-256 of a file's bytes (a resumed study must fly the same plan)."""
    import hashlib

    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


class RunParts:
    """The finished runs of a study kept next to its output (``<output>.parts/``) until the
    output is written, so that an interrupted study resumes with them (--resume). Each run is
    a file of its own, written atomically; ``manifest.json`` holds what the runs depend on
    (plan, scenario, seed, controllers), and a resume with anything else is refused."""

    def __init__(self, output, manifest):
        self.folder = Path(output).with_name(Path(output).name + ".parts")
        self.manifest = manifest

    def open(self, resume):
        """{run: {controller: RunResult}} kept from before (resume), else {} (old parts
        removed)."""
        from supercav_cli.errors import ConfigError
        from supercav_cli.io.files import atomic_output

        found = self.folder / "manifest.json"
        if resume and found.exists():
            old = json.loads(found.read_text())
            if old != self.manifest:
                changed = sorted(k for k in set(old) | set(self.manifest)
                                 if old.get(k) != self.manifest.get(k))
                raise ConfigError(f"{self.folder}: its runs were flown with another "
                                  f"{', '.join(changed)}; --resume needs the same plan, "
                                  f"scenario, seed and controllers (or remove the folder)")
            return self._load()
        self.remove()
        self.folder.mkdir(parents=True, exist_ok=True)
        with atomic_output(found, overwrite=True) as fh:
            fh.write(json.dumps(self.manifest, sort_keys=True).encode())
        return {}

    def _load(self):
        out = {}
        for path in sorted(self.folder.glob("run_*.pkl")):
            with open(path, "rb") as fh:
                out[int(path.stem.split("_")[1])] = pickle.load(fh)
        return out

    def save(self, k, result):
        from supercav_cli.io.files import atomic_output

        with atomic_output(self.folder / f"run_{k:06d}.pkl", overwrite=True) as fh:
            pickle.dump(result, fh, protocol=pickle.HIGHEST_PROTOCOL)

    def remove(self):
        if self.folder.exists():
            for path in self.folder.iterdir():
                if path.name == "manifest.json" or path.name.startswith("run_"):
                    path.unlink()
            try:
                self.folder.rmdir()
            except OSError:
                pass

