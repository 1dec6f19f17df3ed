"""Sweep files (a sweep's output): the part file of each finished case, merged into one output.

Every finished case is written by the process that solved it to a part file (atomic) in
``<output>.parts/``; the main process merges the parts into the output, published atomically
after each new case (the new case appended to a copy) and rewritten once at the end, with a
labelled ``/summary`` table (one dataset per column on the ``case`` dimension). A sweep killed
at any moment leaves a readable output with the cases merged so far (layout: docs/hdf5.md).
``sweep`` arguments are the sweep file being run (sweep/config.SweepFile: its family,
parameter, ``swept()`` and ``cases()``); sweep/runner.py runs it.
"""

import json
import shutil
from pathlib import Path

import h5py
import numpy as np

from supercav_cli.config.loader import dump_config
from supercav_cli.errors import ConfigError
from supercav_cli.io.files import atomic_output
from supercav_cli.results import conventions, maneuver

# (summary-row key, units, long name) of the /summary columns
COLUMNS = (
    ("value", None, "swept parameter value"),
    ("converged", "1", "solver converged"),
    ("verified", "1", "converged and the plan flies"),
    ("duration_s", "s", "maneuver duration T"),
    ("iterations_total", "1", "IPOPT iterations, all steps"),
    ("solve_time_s", "s", "IPOPT wall time, all steps"),
    ("max_position_error_m", "m", "largest position error of the flown plan"),
    ("max_attitude_error_deg", "deg", "largest attitude error of the flown plan"),
    ("max_velocity_error_m_s", "m/s", "largest velocity error of the flown plan"),
    ("max_rate_error_rad_s", "rad/s", "largest body-rate error of the flown plan"),
    ("intervals", "1", "intervals of the final mesh"),
)


def part_path(parts_dir, name):
    return Path(parts_dir) / f"{name}.h5"


def write_part(parts_dir, name, value, cfg, model, run):
    """One solved case as a part file (attributes of the case group plus the model config)."""
    summary, der = maneuver.maneuver_summary(model, run)
    with conventions.atomic_h5(part_path(parts_dir, name), overwrite=True) as h5:
        conventions.write_attrs(h5, maneuver.maneuver_attrs(run))
        h5.attrs["converged"] = bool(run.converged)
        h5.attrs["sweep_value"] = value
        h5.attrs["summary"] = json.dumps(summary)
        h5.attrs["config"] = dump_config(cfg)
        maneuver.write_maneuver_group(h5, model, run, der)
    return name


def summary_row(summary, value):
    v = summary["verification"]
    row = {"value": value, "converged": summary["converged"],
           "verified": bool(summary.get("verified", False)),
           "duration_s": summary["duration_s"], "iterations_total": summary["iterations_total"],
           "solve_time_s": summary["solve_time_s"],
           "max_position_error_m": v["max_position_error"],
           "max_attitude_error_deg": v["max_attitude_error_deg"],
           "max_velocity_error_m_s": v["max_velocity_error"],
           "max_rate_error_rad_s": v["max_rate_error"],
           "intervals": summary.get("mesh", {}).get("intervals", 0)}
    if summary.get("final_time_at_bound"):
        row["final_time_at_bound"] = summary["final_time_at_bound"]
    failures = summary["verification"].get("failures")
    if failures:
        row["failures"] = failures
    if summary.get("diagnostics"):  # a failed case: why (top three lines)
        row["diagnostics"] = summary["diagnostics"]
    return row


def read_cases(output):
    """{case name: summary row} of the cases stored in an output file (empty if none)."""
    output = Path(output)
    if not output.exists():
        return {}
    try:
        with h5py.File(output, "r") as h5:
            return {name: json.loads(g.attrs["summary_row"]) for name, g in h5.items()
                    if name.startswith("case_")}
    except (OSError, KeyError, ValueError):
        raise ConfigError(f"{output}: exists but is not a readable sweep output (pass "
                          f"--overwrite to start again)") from None


def read_solution(output, name, model):
    """The stored plan of case ``name`` as a seed for the next case of its chain (an object
    with the ``trajectory`` a solver starts from); None if it cannot be read."""
    from types import SimpleNamespace

    try:
        with h5py.File(output, "r") as h5:
            return SimpleNamespace(trajectory=maneuver.read_trajectory(h5[name], model))
    except (OSError, KeyError, ValueError):
        return None


def merge(output, sweep, sweep_path, parts_dir, command_line, ignore_old=False, extra=None,
          append=False):
    """Rewrite the output (atomically) with every case stored so far plus the new parts
    (``ignore_old``: only the parts, the old output is replaced).

    ``append``: the new output starts as a byte copy of the old one and only the parts and
    the summary are written into it; otherwise every stored case is copied group by group,
    which leaves no unused space in the file. A sweep appends after each case and rewrites
    once at its end: rewriting after every case made the merges grow with the square of the
    cases (11 % of the 18-case turn sweep's CPU, measured with py-spy)."""
    output = Path(output)
    parts = {p.stem: p for p in Path(parts_dir).glob("case_*.h5")}
    old = output if output.exists() and not ignore_old else None
    in_place = old is not None and append  # the old cases stay where the byte copy has them
    rows = {}
    with atomic_output(output, overwrite=True) as fobj:
        if in_place:
            with open(old, "rb") as src:
                shutil.copyfileobj(src, fobj)
            fobj.seek(0)
        with h5py.File(fobj, "r+" if in_place else "w") as h5:
            if in_place:
                _keep_cases(h5, parts, rows)
            h5.attrs.update(conventions.provenance())
            h5.attrs["kind"] = "sweep"
            h5.attrs["family"] = sweep.family
            h5.attrs["parameter"] = sweep.parameter
            h5.attrs["parameter_key"] = sweep.swept().key
            h5.attrs["parameter_unit"] = sweep.swept().unit
            h5.attrs["command_line"] = command_line
            h5.attrs["sweep"] = Path(sweep_path).read_text()
            h5.attrs["Conventions"] = "CF-1.8"
            for key, value in (extra or {}).items():
                h5.attrs[key] = value
            if old is not None and not in_place:
                _copy_cases(old, h5, parts, rows)
            for name, path in sorted(parts.items()):
                rows[name] = _add_part(h5, name, path)
            _write_summary(h5, sweep, rows)
    for path in parts.values():
        path.unlink()
    return {n: rows[n] for n, _, _ in sweep.cases() if n in rows}


def _keep_cases(h5, parts, rows):
    """In a byte copy of the old output: its cases stay (but those a part replaces), the
    summary goes (it is written again)."""
    for name in [n for n in h5 if n.startswith("case_")]:
        if name in parts:  # solved again: the part replaces it
            del h5[name]
        else:
            rows[name] = json.loads(h5[name].attrs["summary_row"])
    if "summary" in h5:
        del h5["summary"]


def _copy_cases(old, h5, parts, rows):
    """The old output's cases (but those a part replaces) and its config, group by group."""
    with h5py.File(old, "r") as src:
        for name in src:
            if name.startswith("case_") and name not in parts:
                conventions.copy_group(src[name], h5, name)
                rows[name] = json.loads(src[name].attrs["summary_row"])
        if "config" in src.attrs:
            h5.attrs["config"] = src.attrs["config"]


def _add_part(h5, name, path):
    """A part file as the case group ``name``; its summary row."""
    with h5py.File(path, "r") as src:
        g = conventions.copy_group(src["/"], h5, name)
        for key in list(g.attrs):  # the part's own attributes are written below
            del g.attrs[key]
        for key, value in src.attrs.items():
            if key != "config":
                g.attrs[key] = value
            else:
                h5.attrs["config"] = value
        row = summary_row(json.loads(src.attrs["summary"]), float(src.attrs["sweep_value"]))
        g.attrs["summary_row"] = json.dumps(row)
        return row


def _write_summary(h5, sweep, rows):
    """The /summary table and the sweep's totals."""
    names = [n for n, _, _ in sweep.cases() if n in rows]
    table = h5.create_group("summary")
    table.attrs["long_name"] = "one row per solved case, in the sweep file's order"
    unit = sweep.swept().unit or "1"
    conventions.write_columns(table, names, {
        key: (np.array([rows[n][key] for n in names],
                       bool if key in ("converged", "verified") else
                       np.int64 if key in ("iterations_total", "intervals") else float),
              units or unit, f"{long_name} ({sweep.parameter})" if key == "value"
              else long_name)
        for key, units, long_name in COLUMNS})
    h5.attrs["cases_total"] = len(sweep.cases())
    h5.attrs["cases_done"] = len(names)
    h5.attrs["converged"] = bool(len(names) == len(sweep.cases())
                                 and all(rows[n]["converged"] for n in names))
    h5.attrs["verified"] = bool(h5.attrs["converged"]
                                and all(rows[n].get("verified") for n in names))


def swept(output):
    """The family and the swept parameter of a sweep output (its root attributes):
    {"family": ..., "parameter": {"name": ..., "key": ..., "unit": ...}}."""
    with conventions.open_h5(output) as h5:
        a = h5.attrs
        return {"family": str(a.get("family", "")),
                "parameter": {"name": str(a.get("parameter", "")),
                              "key": str(a.get("parameter_key", "")),
                              "unit": str(a.get("parameter_unit", ""))}}


def stored_sweep(output):
    """What `supercav rerun` needs from a sweep output: the sweep file's text and the resolved
    model and maneuver configs (of its first case; the sweep sets each case's value)."""
    with conventions.open_h5(output) as h5:
        cases = sorted(n for n in h5 if n.startswith("case_"))
        if "sweep" not in h5.attrs or "config" not in h5.attrs or not cases:
            raise ConfigError(f"{output}: a sweep output without a stored case; run its sweep "
                              f"again with `supercav sweep`")
        if "maneuver_config" not in h5[cases[0]].attrs:
            raise ConfigError(f"{output}: {cases[0]} has no stored maneuver_config")
        return {"sweep": str(h5.attrs["sweep"]), "config": str(h5.attrs["config"]),
                "maneuver": str(h5[cases[0]].attrs["maneuver_config"]),
                "command_line": str(h5.attrs.get("command_line", "")),
                "version": str(h5.attrs.get("supercav_version", ""))}


def describe_saved(rows, total, output):
    if not rows:
        return f"none of the {total} cases was finished, so {output} holds no new case"
    names = ", ".join(sorted(rows))
    if len(rows) >= total:
        return f"all {total} cases are saved in {output} ({names})"
    return (f"{len(rows)} of {total} cases are saved in {output} ({names}); run the same "
            f"command with --resume to continue")


# the attributes of a case group that only a sweep has
_SWEEP_CASE_ATTRS = ("sweep_value", "summary_row")


def write_case_as_maneuver(output, name, path, command_line, overwrite=False):
    """Case ``name`` of the sweep output ``output`` as a maneuver file of its own at ``path``
    (what `supercav dive` etc. would have written for it: the same groups and case
    attributes under the root, with the sweep's model config), so that a command that reads
    one maneuver (fly, verify, plot) reads it."""
    with conventions.open_h5(output) as src:
        if name not in src:
            raise ConfigError(f"{output}: no case {name!r} (allowed: "
                              f"{', '.join(n for n in src if n.startswith('case_'))})")
        case = src[name]
        status = str(case["solver"].attrs.get("status", "")) if "solver" in case else ""
        extra = {k: v for k, v in case.attrs.items() if k not in _SWEEP_CASE_ATTRS}
        with conventions.atomic_h5(path, overwrite) as h5:
            conventions.write_root_attrs(h5, str(src.attrs.get("family", "")), command_line,
                                         src.attrs["config"], status,
                                         bool(case.attrs.get("converged", False)), extra)
            conventions.copy_members(case, h5)
    return Path(path)


def resolve_case(output, case):
    """The group name of a sweep output's case given as its name (``case_003``) or its swept
    value (``90``); ConfigError naming the cases otherwise."""
    with conventions.open_h5(output) as h5:
        values = {n: float(h5[n].attrs.get("sweep_value", np.nan)) for n in h5
                  if n.startswith("case_")}
    if case in values:
        return case
    try:
        wanted = float(case)
    except ValueError:
        wanted = None
    found = [n for n, v in values.items() if wanted is not None and v == wanted]
    if len(found) == 1:
        return found[0]
    listed = ", ".join(f"{n} ({v:g})" for n, v in sorted(values.items())) or "none"
    raise ConfigError(f"{output}: --case {case}: no such case (allowed: a case name or its "
                      f"swept value: {listed})")
