"""Library API behind the command line: loading, trim, and the solved maneuver families.

The CLI (cli.py) only parses options, prints and maps exceptions to exit codes; result files
are written and read by the results package (supercav_cli/results/); sweeps run chains of these calls (sweep/). The staged
solve itself (continuation, target solve, refinement, flight check, the delayed-cavity
fallbacks) is the run layer (supercav_cli/run/); its names are re-exported here, so callers
need one import.
"""

from pathlib import Path

from supercav_cli.config.loader import load_maneuver_config, load_model_config, package_config
from supercav_cli.config.physics import build_model
from supercav_cli.families import family as family_of
from supercav_cli.problem.trim import TrimNotFound
from supercav_cli.run.family_solver import (EXTRA_START_MAX_ITER, FamilySolver, build_maneuver,
                                            grid_mesh, tolerances)
from supercav_cli.run.sizes import NlpSize, nlp_sizes, trim_nlp_size
from supercav_cli.run.staged import (ManeuverNotConverged, ManeuverRun, diagnose_run,
                                     run_family, run_maneuver, trim)
from supercav_cli.run.values import with_value

__all__ = [
    "EXTRA_START_MAX_ITER", "FamilySolver", "ManeuverNotConverged", "ManeuverRun", "NlpSize",
    "TrimNotFound", "apply_options", "build_maneuver", "build_model", "diagnose_run",
    "family_of", "grid_mesh", "load_maneuver", "load_model", "load_model_config", "nlp_sizes",
    "package_config", "run_family", "run_maneuver", "tolerances", "trim", "trim_nlp_size",
    "with_value",
]


def load_model(config=None, speed=None, sigma=None):
    """(model config, VehicleModel) of the vehicle file ``config`` (default: the shipped one),
    with the speed and cavitation number replaced when given."""
    cfg = load_model_config(config, speed=speed, sigma=sigma)
    return cfg, build_model(cfg)


def load_maneuver(family, path=None, overrides=None, cfg=None):
    """The maneuver file of ``family`` (default: the shipped one), validated; with the model
    config ``cfg`` also checked against the vehicle (names, bounds at the start)."""
    path = Path(path) if path is not None else package_config(f"maneuvers/{family}.yaml")
    return load_maneuver_config(path, overrides, family=family, model_config=cfg)


def apply_options(mcfg, model, options):
    """mcfg with the family's command-line options ({name: value}, None: not given)."""
    fam = family_of(mcfg.family)
    for opt in fam.options:
        value = options.get(opt.name)
        if value is not None:
            mcfg = fam.apply_option(opt.name, value, mcfg, model)
    return mcfg
