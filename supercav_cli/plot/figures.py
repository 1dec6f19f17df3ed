"""Figures of maneuver results: pure functions from reader dicts to matplotlib Figures.

No pyplot and no global state: every figure is a ``matplotlib.figure.Figure`` with its own
Agg canvas, so the module works without a display and the figures can be inspected (tests
read the plotted data back with ``Line2D.get_xdata/get_ydata``).

Every function takes a list of maneuver dicts (``results.plot_data.read_maneuver_group``), one
for a single maneuver and several for a family, overlaid. Lines are tagged with a ``gid``:
``"<case name>:<quantity>"`` for data, ``"bound:<control>:min|max"`` for actuator bounds,
``"critical:alpha_p"`` for the contact angle, ``"target:<case name>"`` for a target path.

Conventions of the plots (the stored states have e3 up): depth is plotted positive down
(axis inverted so that deeper is lower), thrust in kN, angles in deg, rates in deg/s.
"""

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)

from supercav_cli.families import FAMILIES, parameter_label
from supercav_cli.model.states import shown_name

LEGEND_MAX = 8  # more cases than this: a colour bar instead of a legend


def new_figure(width=10.0, height=6.0):
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def family_title(name):
    fam = FAMILIES.get(name)
    return fam.title if fam else (name or "maneuver")


def vertical_view(case):
    """True when the family draws a trajectory as depth vs distance (dives, climbs)."""
    fam = FAMILIES.get(case.get("family"))
    return fam is not None and fam.view == "vertical"


def case_label(case):
    if case.get("label"):  # a case that names itself (a design file: baseline, optimal)
        return case["label"]
    p, v = case.get("parameter"), case.get("value")
    fam = FAMILIES.get(case.get("family"))
    par = fam.sweep_parameter(p) if fam and p else None
    if par is not None and par is not fam.primary:
        unit = "" if par.unit in ("", "1") else f" {par.unit}"
        text = f"{par.label} = {v:g}{unit}"
    else:
        unit = case.get("unit") or (par.unit if par else "")
        text = f"{v:g}" + ("" if unit in ("", "1") else f" {unit}")
    return text + ("" if case.get("converged", True) else " (not converged)")


def _title(cases, what):
    fam = family_title(cases[0].get("family"))
    if len(cases) == 1:
        return f"{what}: {fam} {case_label(cases[0])}"
    return f"{what}: family of {len(cases)} {fam}s"


def decades(values):
    """True for positive values spanning more than a decade (e.g. a cost weight): drawn on a
    log scale."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    return bool(values.size and values.min() > 0 and values.max() > 10 * values.min())


def _colors(cases):
    if len(cases) == 1:
        return ["C0"], None
    values = np.array([c["value"] for c in cases], float)
    lo, hi = np.nanmin(values), np.nanmax(values)
    if decades(values):
        from matplotlib.colors import LogNorm

        norm = LogNorm(lo, hi if hi > lo else lo * 10)
    else:
        norm = Normalize(lo, hi if hi > lo else lo + 1)
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    # stop short of viridis' pale yellow end, which is hard to see on white
    colors = [cmap(0.9 * norm(v)) for v in values]
    return colors, (norm, cmap)



def _case_lines(ax, cases, colors, name, values, x=None, lw=1.5, **kw):
    """One line per case, ``values(case)`` against its time (or ``x(case)``), tagged
    "<case>:<name>" so that tests can read the plotted data back."""
    for c, col in zip(cases, colors):
        line, = ax.plot(c["time"] if x is None else x(c), values(c), color=col, lw=lw, **kw)
        line.set_gid(f"{_case_key(c)}:{name}")


def _case_key(case):
    return case.get("name") or "case"


def _key(cases, fig, axes):
    """A legend (few cases) or a colour bar (many) for the overlaid cases."""
    colors, scale = _colors(cases)
    if len(cases) == 1:
        return
    if len(cases) <= LEGEND_MAX:
        handles = [Line2D([], [], color=c, lw=2) for c in colors]
        fig.legend(handles, [case_label(c) for c in cases], loc="outside right upper",
                   title=cases[0].get("legend_title") or parameter_label(
                       cases[0]["family"], cases[0]["parameter"]), fontsize="small")
    else:
        norm, cmap = scale
        from matplotlib.colors import ListedColormap

        shown = ListedColormap(cmap(np.linspace(0, 0.9, 256)))
        sm = ScalarMappable(norm=norm, cmap=shown)
        fig.colorbar(sm, ax=list(np.ravel(axes)), label=parameter_label(
            cases[0]["family"], cases[0]["parameter"]), shrink=0.8)


def _flat_axis(ax, floor=1e-6):
    """An axis whose data are all zero up to round-off (e.g. the lateral states of a planar
    dive, ~1e-17) would show the round-off magnified; show it as the zero it is."""
    values = [np.asarray(line.get_ydata(), float) for line in ax.get_lines() if line.get_gid()
              and not line.get_gid().startswith(("bound:", "critical:"))]
    if values and max(np.max(np.abs(v)) if v.size else 0.0 for v in values) < floor:
        ax.set_ylim(-1.0, 1.0)
        ax.ticklabel_format(axis="y", useOffset=False, style="plain")


def _bound_lines(ax, lo, hi, scale, name):
    for value, side in ((lo, "min"), (hi, "max")):
        if value is not None and np.isfinite(value):
            line = ax.axhline(value * scale, color="0.35", ls="--", lw=1.0)
            line.set_gid(f"bound:{name}:{side}")


# ---------------------------------------------------------------------------- trajectory

def figure_trajectory(cases):
    """Dives: depth (positive down) vs horizontal distance, as paper Fig. 7 and 11.
    Turns and intercepts: 3-D path (depth down) and plan view, with the target path of an
    intercept (paper Fig. 12 and 16)."""
    colors, _ = _colors(cases)
    if vertical_view(cases[0]):
        fig = new_figure(10, 5)
        ax = fig.add_subplot()
        _case_lines(ax, cases, colors, "depth", lambda c: -c["states"]["z"],
                    x=lambda c: c["states"]["x"], lw=1.8)
        ax.set_xlabel("horizontal distance x [m]")
        ax.set_ylabel("depth [m] (positive down)")
        ax.invert_yaxis()
        ax.grid(True, alpha=0.3)
        fig.suptitle(_title(cases, "Trajectory"))
        _key(cases, fig, [ax])
        return fig
    fig = new_figure(13, 8.5)
    grid = fig.add_gridspec(2, 2, height_ratios=(3.0, 1.3), width_ratios=(1.2, 1.0))
    ax3 = fig.add_subplot(grid[0, 0], projection="3d")
    ax2 = fig.add_subplot(grid[0, 1])
    axd = fig.add_subplot(grid[1, :])
    for c, col in zip(cases, colors):
        s, o = c["states"], c["outputs"]
        line, = ax3.plot(s["x"], s["y"], -s["z"], color=col, lw=1.6)
        line.set_gid(f"{_case_key(c)}:path3d")
        line, = ax2.plot(s["x"], s["y"], color=col, lw=1.6)
        line.set_gid(f"{_case_key(c)}:plan")
        line, = axd.plot(c["time"], -s["z"], color=col, lw=1.6)
        line.set_gid(f"{_case_key(c)}:depth")
        if "target_x" in o:
            tx, ty, tz = o["target_x"], o["target_y"], o["target_z"]
            for ax, xyz in ((ax3, (tx, ty, -tz)), (ax2, (tx, ty)), (axd, (c["time"], -tz))):
                line, = ax.plot(*xyz, color=col, lw=1.2, ls="--")
                line.set_gid(f"target:{_case_key(c)}")
            ax2.plot(tx[-1], ty[-1], "o", color=col, ms=5, mfc="none")
    ax3.plot([0], [0], [0], "k^", ms=6)
    ax2.plot([0], [0], "k^", ms=6, label="start")
    exaggeration = _box_to_scale(ax3)
    ax3.set_xlabel("x [m]")
    ax3.set_ylabel("y [m]")
    ax3.set_zlabel("depth [m]")
    ax3.invert_zaxis()  # depth positive down: deeper is lower
    ax3.set_title("3-D path (depth positive down; x and y to scale, "
                  + ("depth too)" if exaggeration == 1 else
                     f"depth exaggerated {exaggeration:g}x)"), fontsize="medium")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("y [m]")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.grid(True, alpha=0.3)
    # the legend's lines are drawn as the paths are: in the case's colour for one case; for a
    # family (one colour per case, see the case legend) in grey
    key = colors[0] if len(cases) == 1 else "0.3"
    handles = [Line2D([], [], color="k", marker="^", ls="none"),
               Line2D([], [], color=key, lw=1.6)]
    labels = ["start", "vehicle"]
    if any("target_x" in c["outputs"] for c in cases):
        handles += [Line2D([], [], color=key, lw=1.2, ls="--"),
                    Line2D([], [], color=key, marker="o", mfc="none", ls="none")]
        labels += ["target path", "target at T"]
    ax2.legend(handles, labels, loc="best", fontsize="small")
    ax2.set_title("plan view (to scale)", fontsize="medium")
    axd.set_xlabel("time [s]")
    axd.set_ylabel("depth [m]\n(positive down)")
    axd.invert_yaxis()
    axd.grid(True, alpha=0.3)
    axd.set_title("depth", fontsize="medium")
    _flat_axis(axd)
    fig.suptitle(_title(cases, "Trajectory"))
    _key(cases, fig, [ax3, ax2, axd])
    return fig


def _box_to_scale(ax3, depth_share=0.25):
    """Give a 3-D axes' box the proportions of its data: x and y on one scale, and depth on it
    too unless its span is under ``depth_share`` of the horizontal one, in which case depth
    is stretched by the smallest 1-2-5 factor that makes it that tall (a 1 m weave in a 600 m
    turn would otherwise be a flat line, or, stretched to a cube, a coil spring). Returns the
    factor (1: to scale)."""
    spans = [hi - lo for lo, hi in (ax3.get_xlim3d(), ax3.get_ylim3d(), ax3.get_zlim3d())]
    horizontal = max(spans[0], spans[1], 1e-9)
    factor = 1.0
    if spans[2] < depth_share * horizontal:
        want = depth_share * horizontal / max(spans[2], 1e-9)
        steps = [m * 10.0 ** e for e in range(0, 7) for m in (1, 2, 5)]
        factor = next((f for f in steps if f >= want), steps[-1])
    ax3.set_box_aspect((spans[0], spans[1], spans[2] * factor), zoom=0.95)
    for axis, span in ((ax3.xaxis, spans[0]), (ax3.yaxis, spans[1])):
        # a short side of a box to scale is narrow: as few tick labels as it has room for
        axis.set_major_locator(MaxNLocator(max(2, round(5 * span / horizontal))))
    return factor


# ---------------------------------------------------------------------------- controls

def _control_scale(name):
    if name == "ventilation":
        return 1.0, "m^3/s"
    return (1e-3, "kN") if name == "thrust" else (np.degrees(1.0), "deg")


def control_order(case):
    """Thrust, cavitator, then the fin channels in the vehicle's actuator order."""
    names = list(case["controls"])
    known = [n for n in case["bounds"] if n in names]
    return known + [n for n in names if n not in known]


def control_line(case, name):
    """(t, u) of a control as it acts: linear between its values, or held from each value to
    the next (the last one to the final time)."""
    t, u = np.asarray(case["control_time"], float), np.asarray(case["controls"][name], float)
    if case.get("control_layout") == "linear":
        return t, u
    return np.append(t, case["time"][-1]), np.append(u, u[-1])


def figure_controls(cases):
    """Control histories (piecewise constant, as solved) with the actuator bounds dashed
    (paper Fig. 9, 18, 19)."""
    names = control_order(cases[0])
    ncol = 2 if len(names) > 1 else 1
    nrow = int(np.ceil(len(names) / ncol))
    fig = new_figure(12, 2.6 * nrow + 0.8)
    axes = fig.subplots(nrow, ncol, squeeze=False, sharex=True)
    colors, _ = _colors(cases)
    linear = cases[0].get("control_layout") == "linear"
    for k, name in enumerate(names):
        ax = axes.flat[k]
        scale, unit = _control_scale(name)
        _case_lines(ax, cases, colors, name,
                    lambda c, name=name, scale=scale: control_line(c, name)[1] * scale,
                    x=lambda c, name=name: control_line(c, name)[0],
                    drawstyle="default" if linear else "steps-post")
        lo, hi = cases[0]["bounds"].get(name, (None, None))
        _bound_lines(ax, lo, hi, scale, name)
        fixed = "" if name not in cases[0]["fixed"] else " (held fixed)"
        ax.set_ylabel(f"{shown_name(name)} [{unit}]")
        ax.set_title(shown_name(name) + fixed, fontsize="medium")
        ax.grid(True, alpha=0.3)
    for k in range(len(names), nrow * ncol):
        axes.flat[k].set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    for k in range(len(names), nrow * ncol):  # above an empty cell: the time axis shown
        axes.flat[k - ncol].xaxis.set_tick_params(labelbottom=True)
        axes.flat[k - ncol].set_xlabel("time [s]")
    fig.suptitle(_title(cases, "Controls") + "  (dashed: actuator bounds; "
                 + ("linear between the values, as flown)" if linear else
                    "piecewise constant, as flown)"))
    _key(cases, fig, axes)
    return fig


# ---------------------------------------------------------------------------- states

def figure_velocities(cases):
    """Body velocity components and angular rates (paper Fig. 10)."""
    fig = new_figure(13, 6.5)
    axes = fig.subplots(2, 3, sharex=True)
    colors, _ = _colors(cases)
    spec = [("u", "u (b1, forward) [m/s]", 1.0), ("v", "v (b2, lateral) [m/s]", 1.0),
            ("w", "w (b3, up) [m/s]", 1.0), ("p", "roll rate p [deg/s]", np.degrees(1.0)),
            ("q", "pitch rate q [deg/s]", np.degrees(1.0)),
            ("r", "yaw rate r [deg/s]", np.degrees(1.0))]
    flown = [c for c in cases if c.get("flown")]
    for ax, (name, label, scale) in zip(axes.flat, spec):
        _case_lines(ax, cases, colors, name,
                    lambda c, name=name, scale=scale: c["states"][name] * scale)
        for c, col in zip(cases, colors):
            if c.get("flown"):
                line, = ax.plot(c["time"], c["flown"][name] * scale, color=col, lw=1.0,
                                ls=(0, (3, 2)))
                line.set_gid(f"flown:{_case_key(c)}:{name}")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        _flat_axis(ax)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(_title(cases, "Body velocities and rates")
                 + ("  (dashed: flown with the stored controls)" if flown else ""))
    _key(cases, fig, axes)
    return fig


def figure_euler(cases):
    """3-2-1 Euler angles from the quaternion (paper Fig. 13), and the depth."""
    fig = new_figure(12, 6.5)
    axes = fig.subplots(2, 2, sharex=True)
    colors, _ = _colors(cases)
    spec = [("psi", "heading psi [deg]"), ("theta", "pitch theta [deg] (+ = nose down)"),
            ("phi", "roll phi [deg]")]
    for ax, (name, label) in zip(axes.flat, spec):
        unwrap = np.unwrap if name == "psi" else (lambda y: y)
        _case_lines(ax, cases, colors, name,
                    lambda c, name=name, unwrap=unwrap: np.degrees(unwrap(c["outputs"][name])))
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        _flat_axis(ax)
    ax = axes.flat[3]
    _case_lines(ax, cases, colors, "depth", lambda c: c["outputs"]["depth"])
    ax.set_ylabel("depth [m] (positive down)")
    ax.invert_yaxis()
    ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(_title(cases, "Euler angles (3-2-1) and depth"))
    _key(cases, fig, axes)
    return fig


def _no_contact_margin(case):
    """The clearance the maneuver imposes on h_p (m), or None if it imposes none."""
    import yaml

    from supercav_cli.config.loader import parse_stored_yaml

    try:
        nc = (parse_stored_yaml(case.get("maneuver_config") or "") or {}).get("no_contact") or {}
    except (yaml.YAMLError, AttributeError):
        return None
    if not nc.get("enabled") or nc.get("kind", "clearance") != "clearance":
        return None
    return float(nc.get("margin") or 0.0)


def figure_alpha_p(cases):
    """Angle alpha_p between body and cavity axes with its critical (contact) value (paper
    Fig. 14, 20), and the transom immersion h_p (> 0 is contact with the cavity wall)."""
    fig = new_figure(11, 6.5)
    ax, ax2 = fig.subplots(2, 1, sharex=True)
    colors, _ = _colors(cases)
    _case_lines(ax, cases, colors, "alpha_p",
                lambda c: np.degrees(np.abs(c["outputs"]["alpha_p"])))
    _case_lines(ax2, cases, colors, "h_p", lambda c: c["outputs"]["h_p"] * 1e3)
    crit = float(np.degrees(cases[0]["outputs"]["alpha_p_critical"][0]))
    line = ax.axhline(crit, color="k", ls=":", lw=1.5)
    line.set_gid("critical:alpha_p")
    ax.annotate(f"critical alpha_p = {crit:.2f} deg (afterbody touches the cavity)",
                xy=(0.01, crit), xycoords=("axes fraction", "data"), xytext=(0, 4),
                textcoords="offset points", fontsize="small")
    ax.set_ylim(0, max(crit * 1.25, ax.get_ylim()[1]))
    ax.set_ylabel("|alpha_p| [deg]")
    ax.grid(True, alpha=0.3)
    line = ax2.axhline(0.0, color="k", ls=":", lw=1.5)
    line.set_gid("critical:h_p")
    margin = _no_contact_margin(cases[0])
    if margin is not None:
        line = ax2.axhline(-margin * 1e3, color="0.35", ls="--", lw=1.0)
        line.set_gid("bound:h_p:max")
        ax2.annotate(f"no-contact constraint h_p <= -{margin * 1e3:g} mm", xy=(0.01, -margin * 1e3),
                     xycoords=("axes fraction", "data"), xytext=(0, 4),
                     textcoords="offset points", fontsize="small")
    ax2.set_ylabel("transom immersion h_p [mm]\n(> 0: contact)")
    ax2.set_xlabel("time [s]")
    ax2.grid(True, alpha=0.3)
    fig.suptitle(_title(cases, "Vehicle-cavity angle alpha_p"))
    _key(cases, fig, [ax, ax2])
    return fig


def figure_immersions(cases):
    """Non-dimensional wetted span of each fin (0: inside the cavity, 1: fully wetted)."""
    names = [n for n in cases[0]["outputs"] if n.startswith("immersion_")]
    ncol = 2 if len(names) > 1 else 1
    nrow = max(1, int(np.ceil(len(names) / ncol)))
    fig = new_figure(12, 2.6 * nrow + 0.8)
    axes = fig.subplots(nrow, ncol, squeeze=False, sharex=True, sharey=True)
    colors, _ = _colors(cases)
    for k, name in enumerate(names):
        ax = axes.flat[k]
        _case_lines(ax, cases, colors, name, lambda c, name=name: c["outputs"][name])
        ax.set_title(shown_name(name.replace("immersion_", "")), fontsize="medium")
        ax.set_ylabel("immersion [-]")
        ax.set_ylim(-0.03, 1.03)  # 0: inside the cavity, 1: fully wetted
        ax.grid(True, alpha=0.3)
    for k in range(len(names), nrow * ncol):
        axes.flat[k].set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(_title(cases, "Fin immersion (wetted span / span)"))
    _key(cases, fig, axes)
    return fig


# ---------------------------------------------------------------------------- families

def _summary_columns(sweep):
    """Per case (file order): value, converged, duration, solve time, position error."""
    s = sweep.get("summary") or {}
    if s:
        return (np.asarray(s["value"]), np.asarray(s["converged"]).astype(bool),
                np.asarray(s["duration_s"]), np.asarray(s["solve_time_s"]),
                np.asarray(s["max_position_error_m"]))
    cases = sweep["cases"]
    return (np.array([c["value"] for c in cases]), np.array([c["converged"] for c in cases]),
            np.array([c["solver"].get("final_time", np.nan) for c in cases]),
            np.array([(c["summary"] or {}).get("solve_time_s", np.nan) for c in cases]),
            np.array([c["verification"].get("max_position_error", np.nan) for c in cases]))


def figure_family_summary(sweep):
    """Duration, solve time and verification error across a family (paper Fig. 17)."""
    value, ok, duration, solve, err = _summary_columns(sweep)
    order = np.argsort(value)
    value, ok, duration, solve, err = (a[order] for a in (value, ok, duration, solve, err))
    fig = new_figure(13, 4.5)
    axes = fig.subplots(1, 3)
    xlabel = parameter_label(sweep["family"], sweep["parameter"])
    ax = axes[0]
    line, = ax.plot(value, duration, "o-", color="C0", label="converged")
    line.set_gid("summary:duration")
    if np.any(~ok):
        ax.plot(value[~ok], duration[~ok], "x", color="C3", ms=10, mew=2, label="not converged")
        ax.legend(fontsize="small")
    ax.set_ylabel("maneuver duration T [s]")
    ax = axes[1]
    line, = ax.plot(value, solve, "s-", color="C1")
    line.set_gid("summary:solve_time")
    ax.set_ylabel("solve time (all continuation steps) [s]")
    ax = axes[2]
    line, = ax.plot(value, err, "d-", color="C2")
    line.set_gid("summary:position_error")
    if np.all(err[np.isfinite(err)] > 0) and np.any(np.isfinite(err)):
        ax.set_yscale("log")
    ax.set_ylabel("re-simulation position error [m]")
    for ax in axes:
        ax.set_xlabel(xlabel)
        ax.grid(True, alpha=0.3)
        if decades(value):
            ax.set_xscale("log")
    fam = family_title(sweep["family"])
    fig.suptitle(f"Family summary: {sweep['name']} ({len(value)} {fam}s)")
    return fig


def figure_duration_comparison(families):
    """Duration vs parameter of several families on one axes, e.g. free vs fixed thrust
    dives (paper Fig. 8). ``families``: list of (label, sweep dict)."""
    fig = new_figure(8, 5)
    ax = fig.add_subplot()
    for k, (label, sweep) in enumerate(families):
        value, ok, duration, _, _ = _summary_columns(sweep)
        order = np.argsort(value)
        line, = ax.plot(value[order], duration[order], "os^dv"[k % 5] + "-", color=f"C{k}",
                        label=label)
        line.set_gid(f"duration:{label}")
        if np.any(~ok):
            ax.plot(value[~ok], duration[~ok], "x", color="C3", ms=10, mew=2)
    ax.set_xlabel(parameter_label(families[0][1]["family"], families[0][1]["parameter"]))
    ax.set_ylabel("maneuver duration T [s]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.suptitle("Maneuver durations")
    return fig


def _quaternions(states):
    return np.column_stack([states[n] for n in ("q0", "q1", "q2", "q3")])


def flight_errors(case):
    """(position error m, attitude error deg, body-rate error rad/s) along the plan's points:
    the flown trajectory (re-simulated with the stored controls) against the planned one."""
    s, f = case["states"], case["flown"]
    pos = np.sqrt(sum((f[n] - s[n]) ** 2 for n in ("x", "y", "z")))
    rate = np.sqrt(sum((f[n] - s[n]) ** 2 for n in ("p", "q", "r")))
    qa, qb = _quaternions(s), _quaternions(f)
    dot = np.abs(np.sum(qa * qb, axis=1)) / (np.linalg.norm(qa, axis=1)
                                             * np.linalg.norm(qb, axis=1))
    return pos, np.degrees(2 * np.arccos(np.clip(dot, -1, 1))), rate


# the flown errors' axes show this many decades below the tolerance: the exact zero at t = 0
# (both start from the stored initial state) and round-off would otherwise stretch them down
# to 1e-12 and squeeze what matters, the errors near their tolerance, into the top
ERROR_DECADES = 5


def error_floor(tolerance, errors):
    """The lower limit of a flown-error axis: ERROR_DECADES below the tolerance (or below the
    largest error without one), rounded down to a power of ten."""
    errors = np.asarray(errors, float)
    errors = errors[np.isfinite(errors)]
    top = tolerance if tolerance is not None and np.isfinite(tolerance) and tolerance > 0 \
        else (errors.max() if errors.size and errors.max() > 0 else 1.0)
    return 10.0 ** (np.floor(np.log10(top)) - ERROR_DECADES)


def figure_flown(cases):
    """The plan against its flight: the path as planned (solid) and as flown with the stored
    controls (dashed), and the flown errors along the maneuver against their tolerances (log
    axes from ERROR_DECADES below the tolerance; smaller errors are drawn at the bottom)."""
    cases = [c for c in cases if c.get("flown")]
    fig = new_figure(13, 7)
    if not cases:
        fig.suptitle("no flown trajectory stored")
        return fig
    axes = fig.subplots(2, 2)
    colors, _ = _colors(cases)
    ax = axes[0, 0]
    dive = vertical_view(cases[0])
    for c, col in zip(cases, colors):
        for kind, ls, key in (("plan", "-", "states"), ("flown", (0, (3, 2)), "flown")):
            s = c[key]
            line, = ax.plot(s["x"], -s["z"] if dive else s["y"], color=col, ls=ls,
                            lw=1.6 if kind == "plan" else 1.1)
            line.set_gid(f"{kind}:{_case_key(c)}:path")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("depth [m] (positive down)" if dive else "y [m]")
    if dive:
        ax.invert_yaxis()
    key = colors[0] if len(cases) == 1 else "0.3"  # a family: the case legend gives colours
    ax.legend([Line2D([], [], color=key, lw=1.6), Line2D([], [], color=key, lw=1.1,
                                                         ls=(0, (3, 2)))],
              ["planned", "flown with the stored controls"], loc="best", fontsize="small")
    ax.set_title("path", fontsize="medium")
    ax.grid(True, alpha=0.3)
    panels = [(axes[0, 1], 0, "position error", "m", "position"),
              (axes[1, 0], 1, "attitude error", "deg", "attitude_deg"),
              (axes[1, 1], 2, "body-rate error", "rad/s", "rate")]
    for ax, k, what, unit, tol_key in panels:
        tol = cases[0]["verification"].get(f"tolerance_{tol_key}")
        errors = [flight_errors(c)[k] for c in cases]
        floor = error_floor(tol, np.concatenate(errors))
        for c, col, err in zip(cases, colors, errors):
            # both start from the stored initial state: the error at t = 0 is zero by
            # construction, and on a log axis a drop to the bottom that says nothing
            start = 1 if err[0] == 0 else 0
            line, = ax.plot(c["time"][start:], np.maximum(err[start:], floor), color=col,
                            lw=1.4)
            line.set_gid(f"{_case_key(c)}:error_{tol_key}")
        if tol is not None and np.isfinite(tol):
            line = ax.axhline(tol, color="0.35", ls="--", lw=1.0,
                              label=f"tolerance {tol:g} {unit}")
            line.set_gid(f"bound:{tol_key}:max")
            ax.legend(loc="lower right", fontsize="small")
        ax.set_yscale("log")
        ax.set_ylim(bottom=floor)
        ax.set_ylabel(f"{what} [{unit}]")
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    verdict = ", ".join(sorted({"verified" if c["verification"].get("verified") else
                                "NOT VERIFIED" for c in cases}))
    fig.suptitle(_title(cases, "Flown with the stored controls") + f"  ({verdict})")
    _key(cases, fig, axes)
    return fig


MANEUVER_FIGURES = {
    "trajectory": figure_trajectory,
    "controls": figure_controls,
    "velocities": figure_velocities,
    "euler": figure_euler,
    "alpha_p": figure_alpha_p,
    "immersions": figure_immersions,
    "flown": figure_flown,
}


def figures_for(data):
    """{figure name: Figure} for a maneuver or a sweep dict (results.plot_data.read_result)."""
    cases = data["cases"] if data["kind"] == "sweep" else [data]
    figs = {name: fn(cases) for name, fn in MANEUVER_FIGURES.items()}
    if data["kind"] == "sweep":
        figs["summary"] = figure_family_summary(data)
    return figs
