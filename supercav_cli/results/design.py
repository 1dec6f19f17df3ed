"""Design files, the result of `supercav design` (docs/hdf5.md, "Design files").

    /                         kind = "design", the optimal model config, status, objective
    /design/variables         per variable (dimension ``variable``, the keys): baseline,
                              optimal, min, max, gradient dJ/dd, dJ*/d(min), dJ*/d(max)
    /design/constraints       per design constraint: limit, baseline and optimal value,
                              dJ*/d(limit)
    /design/legs              per leg: weight, baseline and optimal duration
    /design/history           the optimizer's iterates (objective, values)
    /design/monte_carlo       per leg: success rates of both vehicles in the fly scenario
    /baseline/<leg>, /optimal/<leg>   each leg as a maneuver file's root has it (trajectory,
                              solver, verification): the layout of every maneuver file
"""

import numpy as np

from supercav_cli.config.loader import dump_config
from supercav_cli.results import conventions
from supercav_cli.results.maneuver import maneuver_attrs, maneuver_summary, write_maneuver_group


def _write_legs(h5, name, evaluation):
    group = h5.create_group(name)
    for leg in evaluation.legs:
        g = group.create_group(leg.name)
        run = leg.run
        _, der = maneuver_summary(evaluation.model, run)
        conventions.write_attrs(g, {"family": run.family, **maneuver_attrs(run)})
        write_maneuver_group(g, evaluation.model, run, der)


def write_design(path, result, mission, command_line, overwrite=False):
    """The design result ``result`` (design/optimize.DesignResult) to ``path``."""
    base, best, sens = result.baseline, result.optimum, result.sensitivities
    variables, cons = mission.variables, mission.constraints
    with conventions.atomic_h5(path, overwrite) as h5:
        verified = all(leg.verified for leg in best.legs)
        conventions.write_root_attrs(h5, "design", command_line, dump_config(best.cfg),
                                     result.status, result.success and verified, {
                                         "objective_baseline": base.objective,
                                         "objective_optimal": best.objective,
                                         "optimizer_iterations": result.iterations,
                                         "evaluations": result.evaluations,
                                         "wall_time": result.wall_time,
                                         "verified": verified,
                                         "baseline_config": dump_config(base.cfg),
                                         "active": "\n".join(sens.active)})
        g = h5.create_group("design")
        vg = g.create_group("variables")
        conventions.write_columns(vg, [v.key for v in variables], {
            "baseline": (base.values, "1", "value at the start (the baseline, clipped into "
                         "[min, max])"),
            "optimal": (best.values, "1", "value at the optimum"),
            "min": ([v.min for v in variables], "1", "lower bound"),
            "max": ([v.max for v in variables], "1", "upper bound"),
            "gradient": (sens.gradient, "s", "dJ/dd at the optimum, per unit of the variable"),
            "sensitivity_min": (sens.lower, "s", "dJ*/d(min): the optimal objective's change "
                                "per unit the min is raised"),
            "sensitivity_max": (sens.upper, "s", "dJ*/d(max): the optimal objective's change "
                                "per unit the max is raised"),
        }, dim="variable")
        if cons:
            cg = g.create_group("constraints")
            conventions.write_columns(cg, [c.name for c in cons], {
                "limit": ([c.limit for c in cons], "1", "the constraint's limit"),
                "baseline": ([base.trim_figures[c.name] for c in cons], "1",
                             "value at the baseline's trim"),
                "optimal": ([best.trim_figures[c.name] for c in cons], "1",
                            "value at the optimum's trim"),
                "sensitivity": ([sens.constraints[c.name] for c in cons], "s",
                                "dJ*/d(limit) per unit of the limit"),
            }, dim="constraint")
            for c in cons:
                cg["constraint"].attrs[f"{c.name}_label"] = f"{c.label} [{c.unit}]"
        lg = g.create_group("legs")
        conventions.write_columns(lg, [leg.name for leg in mission.legs], {
            "weight": ([leg.weight for leg in mission.legs], "1", "weight in the objective"),
            "duration_baseline": (base.durations(), "s", "duration, baseline vehicle"),
            "duration_optimal": (best.durations(), "s", "duration, optimal vehicle"),
        }, dim="leg")
        if result.monte_carlo:
            mc = mission.design.monte_carlo
            mg = g.create_group("monte_carlo")
            columns = {}
            for which in ("baseline", "optimal"):
                for key, unit, what in (("success_rate", "1", "share of runs that met the end "
                                         "condition"),
                                        ("wilson_low", "1", "95 % Wilson interval, low"),
                                        ("wilson_high", "1", "95 % Wilson interval, high"),
                                        ("mean_miss", "1", "mean end-condition value")):
                    columns[f"{key}_{which}"] = ([getattr(o, which)[key]
                                                  for o in result.monte_carlo], unit,
                                                 f"{what}, {which} vehicle")
            conventions.write_columns(mg, [o.leg for o in result.monte_carlo], columns,
                                      dim="leg")
            conventions.write_attrs(mg, {"scenario": mc.scenario, "runs": mc.runs,
                                         "controller": mc.controller, "seed": mc.seed})
        rows = [[k, j, *values] for k, values, j in result.history]
        conventions.write_table(g, "history", rows, ("iteration", "objective",
                                                     *[v.key for v in variables]),
                                ("1", "s", *["1"] * len(variables)),
                                "the optimizer's iterates")
        _write_legs(h5, "baseline", base)
        _write_legs(h5, "optimal", best)
    return np.asarray(best.values)
