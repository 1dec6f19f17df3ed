"""Library API behind the command line: each function does one command's work.

The CLI (cli.py) only parses options, prints and maps exceptions to exit codes.
"""

import math

import numpy as np

from supercav_cli.config import load_model_config
from supercav_cli.config.loader import dump_config
from supercav_cli.io import hdf5
from supercav_cli.model.vehicle import VehicleModel, trajectory_outputs
from supercav_cli.problem.trim import solve_trim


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


def write_trim(path, cfg, model, result, command_line, overwrite=False):
    der = trajectory_outputs(model, result.state[None, :], result.controls[None, :])
    with hdf5.atomic_h5(path, overwrite) as h5:
        hdf5.write_root_attrs(h5, "trim", command_line, dump_config(cfg), result.status,
                              result.success)
        hdf5.write_trajectory(h5, model, np.zeros(1), result.state[None, :],
                              result.controls[None, :], der)
        g = h5.create_group("solver")
        hdf5.write_attrs(g, {"status": result.status, "iterations": result.iterations,
                             "wall_time": result.wall_time,
                             "extra_condition": cfg.trim.extra_condition,
                             "residual_force": result.residual_force,
                             "residual_moment": result.residual_moment})
