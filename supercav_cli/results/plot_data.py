"""Result files read into plain numpy dictionaries for the figures and the report (plot/).

A maneuver (a single-maneuver file, or one case of a sweep file) becomes a dict::

    {"name", "family", "parameter", "value", "unit", "converged", "time" (N,),
     "states": {name: (N,)}, "controls": {name: (M,)}, "control_time" (M,), "control_layout"
     ("constant": value i holds from control_time[i]; "linear": interpolated), "flown":
     {name: (N,)} (the re-simulated states), "outputs": {name: (N,)},
     "bounds": {control: (min, max)}, "rates": {control: max |rate|}, "fixed": {control:
     value} (all SI),
     "solver": {attr: value}, "verification": {attr: value}, "summary": dict or None}

A sweep file becomes ``{"kind": "sweep", "family", "parameter", "unit", "cases": [maneuver,
...] (file order), "summary": {column: (cases,) array}, "summary_cases": [names],
"converged", "cases_total", "cases_done", "sweep_text", "config" (the model config, YAML)}``.

A fly file (supercav fly) becomes ``{"kind": "fly", "family", "time" (N,), "plan": {state:
(N,)}, "controllers": {name: {"states": {state: (runs, N)}, "commanded": {control: (runs,
N)}, "figures": {figure: (runs,)}, "summary": {attr: value}}}, "bounds", "rates",
"target": (N, 3) or None, "end_unit"}``.

Every problem with the file is a ConfigError (exit code 2 on the command line).
"""

import json
from pathlib import Path

import h5py
import numpy as np
import yaml

from supercav_cli.config.loader import parse_stored_yaml
from supercav_cli.errors import ConfigError
from supercav_cli.families import FAMILIES, parameter_unit
from supercav_cli.model.states import STATE
from supercav_cli.results.conventions import open_h5


def _text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def _plain(value):
    """h5py attribute -> plain Python value."""
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _actuator_si(act):
    """(min, max, rate) in SI from an actuator mapping (min/max/rate or *_deg)."""
    if not act:
        return None
    if any(act.get(k) is not None for k in ("min", "max", "rate")):
        return act.get("min"), act.get("max"), act.get("rate")
    if any(act.get(k) is not None for k in ("min_deg", "max_deg", "rate_deg")):
        return tuple(None if act.get(k) is None else float(np.radians(act[k]))
                     for k in ("min_deg", "max_deg", "rate_deg"))
    return None


def control_bounds(config_yaml, maneuver_yaml):
    """({control: (min, max)}, {control: rate}, {control: fixed value}), SI: the vehicle's
    actuators, overridden by the maneuver's."""
    limits = {}
    try:
        cfg = parse_stored_yaml(config_yaml) if config_yaml else {}
        man = parse_stored_yaml(maneuver_yaml) if maneuver_yaml else {}
    except yaml.YAMLError:
        return {}, {}, {}
    vehicle = (cfg or {}).get("vehicle") or {}
    for source in (vehicle.get("actuators") or {}, (man or {}).get("actuators") or {}):
        for name, act in source.items():
            si = _actuator_si(act)
            if si:
                limits[name] = si
    bounds = {k: (v[0], v[1]) for k, v in limits.items()}
    rates = {k: v[2] for k, v in limits.items() if v[2] is not None}
    fixed = {k: float(v) for k, v in ((man or {}).get("fixed_controls") or {}).items()}
    return bounds, rates, fixed


def _datasets(group):
    """The data of a group, without its dimension scales (its ``time``, ``component``)."""
    return {name: item[()] for name, item in group.items()
            if isinstance(item, h5py.Dataset) and not item.is_scale}


def _controls(g, time_):
    """(controls, control_time, layout) of a group's /controls."""
    controls = _datasets(g["controls"])
    control_time = (g["controls/control_time"][()] if "control_time" in g["controls"]
                    else time_[:-1])
    layout_text = _plain(g["controls"].attrs.get("layout", "piecewise constant"))
    return controls, control_time, \
        "linear" if layout_text.startswith("piecewise linear") else "constant"


def _read_plan(g):
    """A stored plan without outputs (the continuation's solution of a case)."""
    time_ = g["continuation_time" if "continuation_time" in g else "time"][()]
    controls, control_time, layout = _controls(g, time_)
    return {"time": time_, "states": _datasets(g["states"]), "controls": controls,
            "control_time": control_time, "control_layout": layout,
            "attrs": {k: _plain(v) for k, v in g.attrs.items()},
            "verification": ({k: _plain(v) for k, v in g["verification"].attrs.items()}
                             if "verification" in g else {}),
            "flown": (_datasets(g["verification/states"]) if "verification/states" in g
                      else {})}


def read_maneuver_group(g, config_yaml, name=""):
    """One maneuver (file root or sweep case group) -> dict (see module docstring)."""
    where = g.file.filename if g.name == "/" else f"{g.file.filename}[{g.name}]"
    for part in ("time", "states", "controls", "outputs"):
        if part not in g:
            raise ConfigError(f"{where}: no /{part} (not a supercav maneuver result, or a "
                              f"damaged one)")
    attrs = {k: _plain(v) for k, v in g.attrs.items()}
    maneuver_yaml = attrs.get("maneuver_config", "")
    bounds, rates, fixed = control_bounds(config_yaml, maneuver_yaml)
    family = attrs.get("kind")
    if family not in FAMILIES:
        try:
            family = (parse_stored_yaml(maneuver_yaml) or {}).get("family")
        except yaml.YAMLError:
            family = None
    parameter = attrs.get("parameter", "")
    value = attrs.get("sweep_value", attrs.get("parameter_value", np.nan))
    unit = attrs.get("parameter_unit", parameter_unit(family, parameter))
    summary = None
    if "summary" in attrs:
        try:
            summary = json.loads(attrs["summary"])
        except (TypeError, ValueError):
            summary = None
    time_ = g["time"][()]
    controls, control_time, control_layout = _controls(g, time_)
    data = {
        "name": name,
        "family": family,
        "parameter": parameter,
        "value": float(value),
        "unit": unit,
        "converged": bool(attrs.get("converged", False)),
        "time": time_,
        "states": _datasets(g["states"]),
        "controls": controls,
        "control_time": control_time,  # (M,) when each control value acts (from)
        "control_layout": control_layout,
        "flown": (_datasets(g["verification/states"]) if "verification/states" in g else {}),
        "outputs": _datasets(g["outputs"]),
        "bounds": bounds,
        "rates": rates,
        "fixed": fixed,
        "solver": {k: _plain(v) for k, v in g["solver"].attrs.items()} if "solver" in g else {},
        "verification": ({k: _plain(v) for k, v in g["verification"].attrs.items()}
                         if "verification" in g else {}),
        "summary": summary,
        "maneuver_config": maneuver_yaml,
    }
    if "solver" in g and "continuation" in g["solver"]:
        data["continuation"] = g["solver/continuation"][()]
    if "continuation_solution" in g:
        data["continuation_solution"] = _read_plan(g["continuation_solution"])
    if len(data["time"]) < 2:
        raise ConfigError(f"{name or g.file.filename}: holds a single point (a trim?), "
                          f"nothing to plot")
    _check_lengths(data, where)
    missing = [c for c in bounds if c not in data["controls"]]  # the vehicle's controls
    if missing:
        raise ConfigError(f"{where}: damaged supercav result file (no /controls/{missing[0]})")
    return data


def _check_lengths(data, where):
    """Every per-point dataset on its axis: a damaged file is refused, not half drawn."""
    missing = [q for q in STATE.names if q not in data["states"]]
    if missing:
        raise ConfigError(f"{where}: damaged supercav result file (no /states/{missing[0]})")
    n, m = len(data["time"]), len(data["control_time"])
    for part, length in (("states", n), ("outputs", n), ("flown", n), ("controls", m)):
        for key, values in data[part].items():
            if len(values) != length:
                raise ConfigError(f"{where}: damaged supercav result file (/{part}/{key} has "
                                  f"{len(values)} values, its axis {length})")


def read_result(path):
    """A maneuver or sweep file -> dict with "kind" = "maneuver" or "sweep"."""
    path = Path(path)
    try:
        return _read_result(path)
    except (KeyError, TypeError, ValueError, AttributeError, IndexError, OSError,
            RuntimeError) as exc:  # h5py: OSError/RuntimeError on damaged bytes
        text = " ".join(str(exc).split())[:200]
        raise ConfigError(f"{path}: damaged supercav result file ({text})") from None


def _read_result(path):
    with open_h5(path) as h5:
        kind = _plain(h5.attrs.get("kind", ""))
        if "supercav_version" not in h5.attrs or not kind:
            raise ConfigError(f"{path}: not a supercav result file (no supercav_version/kind)")
        config_yaml = _plain(h5.attrs.get("config", ""))
        if kind == "trim":
            raise ConfigError(f"{path}: a trim file holds a single point, nothing to plot")
        if kind == "sweep":
            return _read_sweep(h5, path, config_yaml)
        if kind == "design":
            return _read_design(h5, path, config_yaml)
        if kind == "fly":
            return _read_fly(h5, path, config_yaml)
        if kind not in FAMILIES:
            raise ConfigError(f"{path}: unknown result kind '{kind}'")
        data = read_maneuver_group(h5, config_yaml, name=path.stem)
        data["kind"] = "maneuver"
        data["file"] = str(path)
        return data


def _read_sweep(h5, path, config_yaml):
    names = [n for n in h5 if n.startswith("case_")]
    if not names:
        raise ConfigError(f"{path}: a sweep file without any solved case")
    cases = [read_maneuver_group(h5[n], config_yaml, name=n) for n in sorted(names)]
    summary, summary_cases = {}, []
    if "summary" in h5 and "case" in h5["summary"]:
        table = h5["summary"]
        summary = _datasets(table)
        summary_cases = [_plain(c) for c in table["case"][()]]
    parameter = _plain(h5.attrs.get("parameter", ""))
    family = _plain(h5.attrs.get("family", ""))
    unit = _plain(h5.attrs.get("parameter_unit", parameter_unit(family, parameter)))
    for c in cases:  # the sweep's parameter (e.g. alpha), not the case's (depth)
        c["family"] = c["family"] or family
        c["parameter"] = parameter
        c["unit"] = unit
    return {
        "kind": "sweep",
        "file": str(path),
        "name": path.stem,
        "family": family,
        "parameter": parameter,
        "unit": unit,
        "cases": cases,
        "summary": summary,
        "summary_cases": summary_cases,
        "converged": bool(h5.attrs.get("converged", False)),
        "cases_total": int(h5.attrs.get("cases_total", len(cases))),
        "cases_done": int(h5.attrs.get("cases_done", len(cases))),
        "sweep_text": _plain(h5.attrs.get("sweep", "")),
        "config": config_yaml,
    }


def _read_design(h5, path, config_yaml):
    """A design file: each leg's baseline and optimal plan (maneuver dicts labelled
    "baseline" and "optimal"), the variables and legs tables, both model configs."""
    baseline_yaml = _plain(h5.attrs.get("baseline_config", ""))
    legs = {}
    for name in h5["optimal"]:
        pair = []
        for which, yaml_text in (("baseline", baseline_yaml), ("optimal", config_yaml)):
            case = read_maneuver_group(h5[f"{which}/{name}"], yaml_text, name=which)
            case.update(label=f"{which} vehicle", legend_title="design",
                        value=float(which == "optimal"))
            pair.append(case)
        legs[name] = pair
    variables = _datasets(h5["design/variables"])
    mc = None
    if "design/monte_carlo" in h5:
        g = h5["design/monte_carlo"]
        mc = {"table": _datasets(g), "attrs": {k: _plain(v) for k, v in g.attrs.items()}}
    return {"kind": "design", "file": str(path), "name": path.stem, "legs": legs,
            "variables": [_plain(k) for k in h5["design/variables/variable"][()]],
            "variable_table": variables, "leg_table": _datasets(h5["design/legs"]),
            "leg_names": [_plain(k) for k in h5["design/legs/leg"][()]], "monte_carlo": mc,
            "active": _plain(h5.attrs.get("active", "")),
            "config": config_yaml, "baseline_config": baseline_yaml,
            "objective": (float(h5.attrs["objective_baseline"]),
                          float(h5.attrs["objective_optimal"]))}


def _read_fly(h5, path, config_yaml):
    attrs = {k: _plain(v) for k, v in h5.attrs.items()}
    names = [c.strip() for c in str(attrs.get("controllers", "")).split(",") if c.strip()]
    if not names or "time" not in h5 or "plan" not in h5:
        raise ConfigError(f"{path}: a damaged fly file (no controllers, /time or /plan)")
    maneuver_yaml = attrs.get("maneuver_config", "")
    bounds, rates, _ = control_bounds(config_yaml, maneuver_yaml)
    time_ = h5["time"][()]
    controllers = {}
    for name in names:
        g = h5[name]
        controllers[name] = {
            "states": _datasets(g["states"]),
            "commanded": _datasets(g["commanded"]),
            "figures": {k: v[()] for k, v in g.items() if isinstance(v, h5py.Dataset)
                        and v.ndim == 1 and k != "run"},
            "summary": {k: _plain(v) for k, v in g.attrs.items()}}
    family = attrs.get("family")
    target = None
    if family == "track":
        from supercav_cli.families.track import target_path

        man = parse_stored_yaml(maneuver_yaml) or {}
        from supercav_cli.families.track import TrackSection

        section = TrackSection.model_validate(man["track"])
        target = target_path(section, section.angle_deg, time_)
    return {"kind": "fly", "file": str(path), "family": family, "time": time_,
            "plan": _datasets(h5["plan/states"]), "controllers": controllers,
            "bounds": bounds, "rates": rates, "target": target,
            "end_unit": controllers[names[0]]["summary"].get("end_unit", ""),
            "scenario": attrs.get("scenario", "")}

