"""A design file to a result: load and check it, refuse bounds without a trim, evaluate the
baseline, optimize (design/optimize.py). What the command line and the tests call."""

import math
from pathlib import Path

import numpy as np

from supercav_cli.config.loader import (_line_of, load_design, load_maneuver_config,
                                        load_model_config, resolve_path)
from supercav_cli.design import variables as dv
from supercav_cli.design.mission import LegSpec, Mission
from supercav_cli.design.optimize import DesignFailed, optimize
from supercav_cli.errors import ConfigError
from supercav_cli.problem.trim import TrimNotFound


def _relative(name, base):
    """A file named in the design file: relative to it when it exists there, else as given
    (a shipped name)."""
    here = resolve_path(name, base)
    return here if Path(here).exists() else name


def load_mission(path, workers=1):
    """(Mission, design path) of a design file, every name and number checked; ``workers``:
    processes for the legs' warm solves."""
    design, path, lines = load_design(path)

    def where(loc):
        return f"{path}:{_line_of(lines, loc)}"

    config = None if design.config is None else _relative(design.config, path.parent)
    cfg = load_model_config(config)
    dv.check_keys(design, cfg, where)
    legs = []
    for i, (leg, name) in enumerate(zip(design.mission, design.leg_names())):
        overrides = {key: (value, (f"{where(('mission', i, 'set', key))}",
                                   f"mission.{i}.set.{key}"))
                     for key, value in leg.set.items()}
        mcfg, source = load_maneuver_config(_relative(leg.maneuver, path.parent), overrides,
                                            model_config=cfg)
        legs.append(LegSpec(name, mcfg, str(source), leg.weight))
    mission = Mission(design, cfg, legs, workers)
    mission.where = where
    return mission, path


def start_values(mission):
    """The baseline's value of every variable, moved into its [min, max]."""
    return np.array([min(max(dv.baseline_value(mission.base_cfg, v.key), v.min), v.max)
                     for v in mission.variables])


def check_bounds(mission):
    """Each variable at its min and at its max (the others at the start) must give a vehicle
    that trims; refuse a bound that does not, in words."""
    start = start_values(mission)
    for i, var in enumerate(mission.variables):
        for side in ("min", "max"):
            values = start.copy()
            values[i] = getattr(var, side)
            try:
                mission.trim(values)
            except dv.DesignInvalid as exc:
                raise ConfigError(f"{mission.where(('variables', i, side))}: variables.{i}."
                                  f"{side}: {var.key} = {values[i]:g} makes no valid vehicle "
                                  f"({exc}); allowed: a {side} at which it is one") from None
            except TrimNotFound:
                raise ConfigError(
                    f"{mission.where(('variables', i, side))}: variables.{i}.{side}: with "
                    f"{var.key} = {values[i]:g} the vehicle has no level trim (the cavitator "
                    f"and fins cannot carry its weight and balance its moments within their "
                    f"limits); allowed: a {side} at which the vehicle still trims") from None


def evaluate_baseline(mission):
    """The start design, every leg solved as a single maneuver; raises DesignFailed when a
    leg does not converge or its plan does not fly."""
    baseline = mission.evaluate(start_values(mission))
    if not baseline.ok:
        raise DesignFailed(f"the baseline design gives no plan that flies: {baseline.failure}")
    if not math.isfinite(baseline.objective) or baseline.objective <= 0:
        raise DesignFailed(f"the baseline objective is {baseline.objective:g}; it must be > 0")
    return baseline


def solve(mission, path, on_iteration=None, journal=None, resume=False):
    """The DesignResult of a loaded, checked mission: the baseline, the optimizer, and with
    ``monte_carlo`` set both vehicles flown in its scenario (design/monte_carlo.py).
    ``journal`` (design/journal.Journal): the optimizer's evaluations kept in it as they are
    made; with ``resume`` those it already holds are replayed instead of solved."""
    from supercav_cli.design.journal import kept_evaluation

    kept = [] if journal is None else [kept_evaluation(row) for row in journal.open(resume)]
    try:
        result = optimize(mission, evaluate_baseline(mission), on_iteration, journal, kept)
    finally:
        mission.close()
    if mission.design.monte_carlo is not None:
        from supercav_cli.design.monte_carlo import fly_both

        result.monte_carlo = fly_both(result, mission, Path(path).parent, mission.workers)
    return result


def run_design(path, on_iteration=None, workers=1):
    """(DesignResult, Mission) of a design file; raises ConfigError (bad file, a bound
    without a trim) or DesignFailed (the baseline or the optimum gives no plan that flies)."""
    mission, path = load_mission(path, workers)
    check_bounds(mission)
    return solve(mission, path, on_iteration), mission
