"""Figures of a design file (supercav design): pure functions from the reader's design dict
(results.plot_data) to Figures.

- ``durations``: each leg's duration, baseline against optimal vehicle, and the objective;
- ``sensitivities``: per variable, dJ/dd and the bound multipliers dJ*/d(min), dJ*/d(max),
  each times the variable's range (s per full range), so that variables of any unit compare;
- ``side_view``: hull, cavitator, fins and the cavity of straight flight, baseline and
  optimal vehicle;
- ``LEG-FIGURE``: every maneuver figure of each leg with both vehicles overlaid.

Bars (each patch) and lines carry a ``gid``: ``"duration:<which>"``, ``"sensitivity:<kind>"``,
``"<which>:hull"``, ``"<which>:cavity"``, ``"<which>:fin"``.
"""

import numpy as np

from supercav_cli.config.loader import parse_stored_yaml
from supercav_cli.plot.figures import MANEUVER_FIGURES, new_figure

WHICH = (("baseline", "silver"), ("optimal", "tab:blue"))


def figure_durations(data):
    fig = new_figure(8, 4.5)
    ax = fig.add_subplot()
    legs = list(data["legs"])
    x = np.arange(len(legs))
    table = data["leg_table"]
    for k, (which, color) in enumerate(WHICH):
        bars = ax.bar(x + (k - 0.5) * 0.38, table[f"duration_{which}"], 0.38, color=color,
                      label=f"{which} vehicle")
        for bar in bars:
            bar.set_gid(f"duration:{which}")
    ax.set_xticks(x, legs)
    ax.set_ylabel("duration T [s]")
    j0, j1 = data["objective"]
    ax.set_title(f"objective J: {j0:.4f} s -> {j1:.4f} s ({100 * (j1 / j0 - 1):+.2f} %)",
                 fontsize="medium")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("Mission durations")
    return fig


def figure_sensitivities(data):
    fig = new_figure(9, 4.5)
    ax = fig.add_subplot()
    t = data["variable_table"]
    span = np.where(t["max"] > t["min"], t["max"] - t["min"], 1.0)
    x = np.arange(len(data["variables"]))
    for k, (name, label) in enumerate((("gradient", "dJ/dd"),
                                       ("sensitivity_min", "dJ*/d(min)"),
                                       ("sensitivity_max", "dJ*/d(max)"))):
        bars = ax.bar(x + (k - 1) * 0.27, t[name] * span, 0.27, label=label)
        for bar in bars:
            bar.set_gid(f"sensitivity:{name}")
    ax.axhline(0, color="black", lw=0.8)
    ax.set_xticks(x, data["variables"], rotation=10, fontsize="small")
    ax.set_ylabel("change of J per full range of the variable [s]")
    ax.legend()
    ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle("Sensitivities of the objective at the optimum")
    return fig


def vehicle_outline(config_yaml):
    """(hull x, hull r, cavity x, cavity r, fin (x, r) segments, CG x) of a model config's
    vehicle in straight flight, stations aft of the nose (m), radii (m)."""
    from supercav_cli.model import cavity

    cfg = parse_stored_yaml(config_yaml)
    veh, env = cfg["vehicle"], cfg["environment"]
    length, radius = veh["length"], veh["diameter"] / 2
    d_n, x_n = veh["cavitator"]["diameter"], veh["cavitator"]["from_nose"]
    sigma, cd0 = env["cavitation_number"], env["cavitator_drag_coefficient"]
    d_max = float(cavity.cavity_max_diameter(d_n, sigma, cd0))
    l_c = float(cavity.cavity_length(d_n, sigma, cd0))
    xi = np.linspace(0, min(l_c, 1.3 * length), 200)
    r_c = np.array([float(cavity.cavity_diameter(v, d_max, l_c)) for v in xi]) / 2
    r_c[0] = d_n / 2
    root, span = veh["fins"]["root_from_nose"], veh["fins"]["span"]
    fin = ([root, root], [radius, radius + span])
    return (np.array([0, 0, length, length]), np.array([0, radius, radius, 0]), x_n + xi,
            r_c, fin, veh["cg_from_nose"])


def figure_side_view(data):
    fig = new_figure(10, 4.5)
    ax = fig.add_subplot()
    for which, color in WHICH:
        text = data["baseline_config" if which == "baseline" else "config"]
        hx, hr, cx, cr, fin, cg = vehicle_outline(text)
        # the baseline wide and pale underneath, the optimal narrow on top: where they
        # differ the baseline shows beside it
        wide = which == "baseline"
        for sign in (1, -1):
            line, = ax.plot(hx, sign * hr, color=color, lw=3.0 if wide else 1.2)
            line.set_gid(f"{which}:hull")
            line, = ax.plot(cx, sign * cr, color=color, lw=2.0 if wide else 0.8,
                            alpha=0.6 if wide else 0.9)
            line.set_gid(f"{which}:cavity")
            line, = ax.plot(fin[0], sign * np.array(fin[1]), color=color,
                            lw=6.0 if wide else 2.5)
            line.set_gid(f"{which}:fin")
        ax.plot([cg], [0], "o", color=color, label=f"{which} vehicle (CG dot)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("station aft of the nose [m]")
    ax.set_ylabel("radius [m]")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.suptitle("Vehicle and cavity (straight flight at the configured sigma)")
    return fig


DESIGN_FIGURES = {"durations": figure_durations, "sensitivities": figure_sensitivities,
                  "side_view": figure_side_view}


def design_figure_names(data):
    return list(DESIGN_FIGURES) + [f"{leg}-{name}" for leg in data["legs"]
                                   for name in MANEUVER_FIGURES]


def design_figures(data, legs=True):
    """{figure name: Figure} of a design dict (without ``legs``: the design's own figures,
    not each leg's maneuver figures)."""
    figs = {name: fn(data) for name, fn in DESIGN_FIGURES.items()}
    for leg, cases in (data["legs"].items() if legs else ()):
        for name, fn in MANEUVER_FIGURES.items():
            figs[f"{leg}-{name}"] = fn(cases)
    return figs
