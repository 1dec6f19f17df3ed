"""A design result as printed lines and as the --json object (docs/commands.md)."""

from supercav_cli.design.optimize import bound_held
from supercav_cli.tables import number, table


def summary(result, mission):
    """The JSON-serializable figures of a design result."""
    base, best, sens = result.baseline, result.optimum, result.sensitivities
    return {
        "status": result.status, "converged": result.success,
        "verified": all(leg.verified for leg in best.legs),
        "iterations": result.iterations, "evaluations": result.evaluations,
        "failed_evaluations": result.failed_evaluations,
        "replayed_evaluations": result.replayed_evaluations,
        "wall_time_s": result.wall_time,
        "objective": {"baseline": base.objective, "optimal": best.objective},
        "variables": [{"key": v.key, "min": v.min, "max": v.max,
                       "baseline": float(b), "optimal": float(o), "gradient": float(g),
                       "sensitivity_min": float(lo), "sensitivity_max": float(hi)}
                      for v, b, o, g, lo, hi in zip(mission.variables, base.values,
                                                    best.values, sens.gradient, sens.lower,
                                                    sens.upper)],
        "legs": [{"name": leg.name, "weight": leg.weight, "duration_baseline_s": b.duration,
                  "duration_optimal_s": o.duration, "verified": o.verified}
                 for leg, b, o in zip(mission.legs, base.legs, best.legs)],
        "trim": {k: {"baseline": base.trim_figures[k], "optimal": best.trim_figures[k]}
                 for k in best.trim_figures},
        "constraints": [{"name": c.name, "limit": c.limit, "unit": c.unit,
                         "optimal": best.trim_figures[c.name],
                         "sensitivity": sens.constraints[c.name]}
                        for c in mission.constraints],
        "active": sens.active,
        "monte_carlo": [{"leg": o.leg, "baseline": o.baseline, "optimal": o.optimal}
                        for o in result.monte_carlo],
    }


def _where(var, value):
    if var.fixed:
        return "held"
    held = bound_held(value, var.min, var.max, var.typical_step())
    return f"at {held}" if held else ""


def lines(result, mission):
    """The printed summary of a design result."""
    base, best, sens = result.baseline, result.optimum, result.sensitivities
    rows = [(v.key, number(b, ".6g"), number(o, ".6g"), f"[{v.min:g}, {v.max:g}]",
             _where(v, o), number(g, ".3g"))
            for v, b, o, g in zip(mission.variables, base.values, best.values, sens.gradient)]
    out = table(("variable", "baseline", "optimal", "bounds", "", "dJ/dd [s/unit]"), rows,
                "<>>><>")
    rows = [(leg.name, f"{leg.weight:g}", f"{b.duration:.4f}", f"{o.duration:.4f}",
             "flies" if o.verified else "DOES NOT FLY")
            for leg, b, o in zip(mission.legs, base.legs, best.legs)]
    out += table(("leg", "weight", "baseline s", "optimal s", "flight"), rows, "<>>><")
    change = 100 * (best.objective / base.objective - 1)
    out.append(f"objective J: {base.objective:.5f} s -> {best.objective:.5f} s "
               f"({change:+.2f} %)")
    tb, to = base.trim_figures, best.trim_figures
    out.append(f"trim: thrust {tb['trim_thrust']:.0f} -> {to['trim_thrust']:.0f} N, pitch "
               f"{tb['trim_pitch_deg']:.3f} -> {to['trim_pitch_deg']:.3f} deg, cruise margin "
               f"{tb['cruise_margin']:.3f} -> {to['cruise_margin']:.3f}")
    for c in mission.constraints:
        unit = "" if c.unit == "1" else f" {c.unit}"
        per = "per unit" if c.unit == "1" else f"per {c.unit}"
        out.append(f"constraint {c.label}: {to[c.name]:.4g} (limit {c.limit:g}{unit}), "
                   f"dJ*/d(limit) = {sens.constraints[c.name]:.3g} s {per}")
    for k, v in enumerate(mission.variables):
        for side, value in (("min", sens.lower[k]), ("max", sens.upper[k])):
            if value:
                out.append(f"held by {v.key} {side}: dJ*/d({side}) = {value:.3g} s per unit")
    if result.monte_carlo:
        mc = mission.design.monte_carlo
        out.append(f"flown {mc.runs} times in {mc.scenario} ({mc.controller}):")
        for o in result.monte_carlo:
            b, p = o.baseline, o.optimal
            out.append(f"  {o.leg}: success {b['successes']}/{b['runs']} baseline "
                       f"[{b['wilson_low']:.2f}, {b['wilson_high']:.2f}], "
                       f"{p['successes']}/{p['runs']} optimal "
                       f"[{p['wilson_low']:.2f}, {p['wilson_high']:.2f}]")
    failed = (f", {result.failed_evaluations} of them without a plan (stepped back)"
              if result.failed_evaluations else "")
    if result.replayed_evaluations:
        failed += f", {result.replayed_evaluations} replayed from the journal"
    out.append(f"optimizer: {result.status} ({result.iterations} iterations, "
               f"{result.evaluations} evaluations{failed}, {result.wall_time:.0f} s)")
    return out
