"""Figures of a fly file (supercav fly): pure functions from readers' fly dict to Figures.

- ``fan``: the flown paths of every run over the plan, one panel per controller (dives and
  climbs: depth against distance; turns and intercepts: the horizontal path, with the
  target's), runs that missed in red;
- ``miss``: the empirical distribution of the end condition's value per controller, with
  its limit;
- ``controls``: each control's commands over time, the band of all runs and their median per
  controller, against the actuator's limits.

Lines carry a ``gid``: ``"<controller>:run:<k>"``, ``"plan"``, ``"target"``,
``"<controller>:ecdf"``, ``"limit"``, ``"bound:<control>:min|max"``.
"""

import warnings

import numpy as np

from supercav_cli.model.states import shown_name
from supercav_cli.plot.figures import _control_scale, family_title, new_figure

X, Y, Z = 6, 7, 8  # the position's states
MISSED, FLOWN, PLAN = "tab:red", "tab:blue", "black"
CONTROLLER_COLORS = ("tab:blue", "tab:orange", "tab:green", "tab:purple")


def _vertical(data):
    return data["family"] in ("dive", "climb")


def figure_fan(data):
    ctrls = data["controllers"]
    fig = new_figure(5.0 * len(ctrls), 4.5)
    axes = fig.subplots(1, len(ctrls), squeeze=False)[0]
    plan = data["plan"]
    vertical = _vertical(data)
    for ax, (name, c) in zip(axes, ctrls.items()):
        ok = np.asarray(c["figures"].get("success", []), bool)
        x_all, y_all = c["states"]["x"], (-c["states"]["z"] if vertical else c["states"]["y"])
        for k in range(x_all.shape[0]):
            good = k < len(ok) and ok[k]
            ax.plot(x_all[k], y_all[k], color=FLOWN if good else MISSED, lw=0.6,
                    alpha=0.35 if good else 0.8, gid=f"{name}:run:{k}")
        ax.plot(plan["x"], -plan["z"] if vertical else plan["y"], color=PLAN, lw=1.8,
                gid="plan", label="plan")
        if data.get("target") is not None and not vertical:
            t = np.asarray(data["target"])
            ax.plot(t[:, 0], t[:, 1], color="tab:green", lw=1.2, ls="--", gid="target",
                    label="target")
        s = c["summary"]
        ax.set_title(f"{name}: {s.get('successes', 0)} of {s.get('runs', 0)} succeed")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("depth [m] (positive down)" if vertical else "y [m]")
        if vertical:
            ax.invert_yaxis()
        else:
            ax.set_aspect("equal", adjustable="datalim")
        ax.plot([], [], color=FLOWN, lw=0.8, label="flown, succeeded")
        ax.plot([], [], color=MISSED, lw=0.8, label="flown, missed")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{family_title(data['family'])}: flights in the scenario's worlds")
    return fig


def figure_miss(data):
    fig = new_figure(7.0, 4.5)
    ax = fig.subplots()
    limit = None
    for color, (name, c) in zip(CONTROLLER_COLORS, data["controllers"].items()):
        v = np.sort(np.asarray(c["figures"]["end_value"], float))
        v = v[np.isfinite(v)]
        if v.size:
            ax.step(v, np.arange(1, v.size + 1) / v.size, where="post", color=color,
                    label=name, gid=f"{name}:ecdf")
        limit = c["summary"].get("end_limit", limit)
    if limit is not None:
        ax.axvline(limit, color="black", ls="--", lw=1, gid="limit",
                   label=f"limit {limit:g} {data['end_unit']}")
    name = next(iter(data["controllers"].values()))["summary"].get("end_condition", "end")
    ax.set_xlabel(f"{name} [{data['end_unit']}]")
    ax.set_ylabel("fraction of runs at or below")
    ax.set_ylim(0, 1.02)
    values = [v for c in data["controllers"].values() for v in c["figures"]["end_value"]
              if np.isfinite(v) and v > 0]
    if values and max(values) / min(values) > 100:
        ax.set_xscale("log")
    ax.legend(loc="lower right")
    ax.set_title("end condition of the flights in the truth model")
    return fig


def _band(u):
    """Per time (column): the smallest, the largest and the median value over the runs (rows),
    NaN where every run has already ended (runs are NaN after their end), without NumPy's
    warning for those all-NaN columns."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmin(u, axis=0), np.nanmax(u, axis=0), np.nanmedian(u, axis=0)


def figure_controls(data):
    ctrls = data["controllers"]
    first = next(iter(ctrls.values()))
    # the maneuver figures' order: thrust, cavitator, fins (HDF5 lists them alphabetically)
    names = [n for n in data["bounds"] if n in first["commanded"]]
    names += [n for n in first["commanded"] if n not in names]
    fig = new_figure(10.0, 2.2 * len(names) + 0.8)
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    t = data["time"]
    for ax, control in zip(axes, names):
        scale, unit = _control_scale(control)
        for color, (name, c) in zip(CONTROLLER_COLORS, ctrls.items()):
            u = np.asarray(c["commanded"][control], float) * scale
            lo, hi, median = _band(u)
            ax.fill_between(t, lo, hi, color=color, alpha=0.25, lw=0,
                            label=f"{name}: all runs")
            ax.plot(t, median, color=color, lw=1.0,
                    gid=f"{name}:median:{control}", label=f"{name}: median")
        if control in data["bounds"]:
            lo, hi = data["bounds"][control]
            for which, value in (("min", lo), ("max", hi)):
                if value is not None and np.isfinite(value):
                    ax.axhline(value * scale, color="black", ls=":", lw=1,
                               gid=f"bound:{control}:{which}")
        ax.set_ylabel(f"{shown_name(control)} [{unit}]")
    axes[0].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("commands of every run against the actuator limits (dotted)")
    return fig


FLY_FIGURES = {"fan": figure_fan, "miss": figure_miss, "controls": figure_controls}


def fly_figures(data):
    return {name: fn(data) for name, fn in FLY_FIGURES.items()}
