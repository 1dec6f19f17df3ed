"""Both vehicles of a design flown in a perturbed world (`supercav fly`'s study, docs/fly.md):
each leg's baseline and optimal plan flown ``runs`` times in the scenario with the same
seed, so that run k of both vehicles draws the same dispersions (scales of the vehicle's
own numbers), current, start and sensor errors."""

import tempfile
from dataclasses import dataclass
from pathlib import Path

from supercav_cli.config.loader import dump_config, load_scenario
from supercav_cli.fly.study import run_study, summary
from supercav_cli.results.maneuver import write_maneuver


@dataclass
class LegOdds:
    leg: str
    baseline: dict  # fly.study.summary of the baseline vehicle's runs
    optimal: dict


def fly_both(result, mission, design_dir, workers=1):
    """[LegOdds] of every leg (``mission.design.monte_carlo`` set)."""
    mc = mission.design.monte_carlo
    name = mc.scenario
    local = Path(design_dir) / name
    scenario, _ = load_scenario(local if local.exists() else name)
    scenario_yaml = dump_config(scenario, width=80)
    out = []
    with tempfile.TemporaryDirectory(prefix="supercav-design-fly-") as tmp:
        for k, leg in enumerate(mission.legs):
            odds = {}
            for which, ev in (("baseline", result.baseline), ("optimal", result.optimum)):
                plan = Path(tmp) / f"{leg.name}-{which}.h5"
                write_maneuver(plan, ev.cfg, ev.model, ev.legs[k].run, "supercav design")
                runs = run_study(plan, scenario_yaml, [mc.controller], mc.runs, mc.seed,
                                 workers)
                odds[which] = summary(runs[mc.controller])
            out.append(LegOdds(leg.name, odds["baseline"], odds["optimal"]))
    return out
