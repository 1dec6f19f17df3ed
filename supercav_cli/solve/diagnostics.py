"""Why a transcribed problem did not converge, in plain words and physical units.

``diagnose`` is a pure function of the transcribed problem, the last iterate of the NLP
(decision vector ``x`` and constraint values ``g``) and the bounds the solve used; it returns
lines such as ``"dynamics defect 0.2 m/s in u at t = 1.1 s"``, ``"thrust rate bound active on
40% of the grid"``, ``"no-contact clearance violated by 4 mm at t = 0.31 s"``, ordered by
severity, one line per constraint group:

1. non-finite values (NaN/Inf), naming the quantity, the state derivative or constraint group
   and the node that produced them (nothing else is reported then);
2. violated constraint groups, by their largest violation in the scaled units the NLP sees
   (rows divided by the scale of the quantity they constrain, see transcription.py), so that
   groups compare; the line gives the worst row in physical units and where it is;
3. the final time at one of its bounds (with violations: the likely cause);
4. where the returned controls really lead: the re-simulated end state against the terminal
   conditions;
5. bounds that are merely active (saturated controls, rate limits, path limits), by the share
   of the grid they cover;
6. the IPOPT status in words.
"""

import math

import casadi as ca
import numpy as np

from supercav_cli.model.states import STATE, control_unit
from supercav_cli.problem.quantities import DERIVED

TOL = 1e-6  # scaled violation below which a row counts as satisfied
ACTIVE = 1e-3  # relative distance to a bound below which the bound counts as active

STATUS_WORDS = {
    "Maximum_Iterations_Exceeded": "IPOPT stopped at its iteration limit (solver.max_iter)",
    "Maximum_WallTime_Exceeded": "IPOPT stopped at its wall-time limit (solver.max_wall_time)",
    "Maximum_CpuTime_Exceeded": "IPOPT stopped at its CPU-time limit (solver.max_cpu_time)",
    "Infeasible_Problem_Detected": "IPOPT found the constraints locally infeasible",
    "Restoration_Failed": "IPOPT's feasibility restoration failed (no feasible point nearby)",
    "Invalid_Number_Detected": "IPOPT met a NaN or Inf in a function or derivative value",
    "Error_In_Step_Computation": "IPOPT could not compute a step (singular system)",
    "Search_Direction_Becomes_Too_Small": "IPOPT's steps became too small to make progress",
    "Diverging_Iterates": "IPOPT's iterates diverged (unbounded variables)",
    "NonIpopt_Exception_Thrown": "a function evaluation raised an error inside IPOPT",
}

SECTIONS = ("path", "events", "integrals", "terminal")


def _state_units(names):
    return [STATE.unit(n) if n in STATE.names else "" for n in names]


def _control_units(names):
    return [control_unit(n) for n in names]


def fmt(value, unit):
    """A physical value with its unit; radians in degrees, small lengths in mm."""
    if unit == "rad":
        return f"{math.degrees(value):.3g} deg"
    if unit == "rad/s":
        return f"{math.degrees(value):.3g} deg/s"
    if unit == "m" and abs(value) < 0.1:
        return f"{value * 1000:.3g} mm"
    if unit in ("", "1"):
        return f"{value:.3g}"
    return f"{value:.3g} {unit}"


def fmt_time(t):
    return f"t = {t:.3g} s"


def _quantity(name, state_names, control_names):
    """(label, unit) of a named quantity (problem/quantities.py)."""
    if name in state_names:
        return name, _state_units(state_names)[list(state_names).index(name)]
    if name in control_names:
        return name, _control_units([name])[0]
    return name, DERIVED.get(name, "")


def _group_kind(name):
    """(section, quantity) of a declared constraint group, e.g. path_depth_0 -> (path, depth)."""
    for section in SECTIONS:
        if name.startswith(section + "_"):
            rest = name[len(section) + 1:]
            quantity = rest.rsplit("_", 1)[0] if rest.rsplit("_", 1)[-1].isdigit() else rest
            return section, quantity
    return None, None


class _Context:
    """The numbers every check needs: mesh, times, unpacked iterate, scales, names, units."""

    def __init__(self, problem, x, p):
        ocp = problem.ocp
        self.problem, self.ocp = problem, ocp
        self.x = np.asarray(x, float)
        self.p = np.asarray(problem.params() if p is None else p, float)
        self.t_final, self.states, self.controls = problem.unpack(self.x)
        t = self.t_final if np.isfinite(self.t_final) else float(ocp.final_time[1])
        self.t_safe = t
        self.node_times = problem.nodes * t
        self.point_times = problem.points * t
        self.control_times = np.asarray(problem.control_knots, float) * t
        self.n = problem.mesh.n
        self.state_names, self.control_names = list(ocp.state_names), list(ocp.control_names)
        self.state_units = _state_units(self.state_names)
        self.control_units = _control_units(self.control_names)
        self.active_states = [i for i in range(ocp.n_states) if i not in ocp.frozen_states]
        self.rated = list(problem.rated)
        pairs = problem.rate_pairs
        self.rate_dt = pairs.dt * t  # time of each control change (s)
        self.change_times = self.control_times[pairs.next]

    def row_time(self, name, row, size):
        """Time of row ``row`` of group ``name`` (None when it has no single time)."""
        section, _ = _group_kind(name)
        if name == "no_contact" or section == "path":
            return self.point_times[min(row, len(self.point_times) - 1)]
        if section == "events":
            for c in self.ocp.events:
                if c.name == name:
                    k = int(np.argmin(np.abs(self.problem.nodes - c.s)))
                    return self.node_times[k]
        if section == "terminal" or name == "intercept":
            return self.node_times[-1]
        return None


# ============================================================================ checks
def _dynamics(ctx, name, viol, g_rows):
    times, states = ctx.problem.row_info[name]
    if len(viol) == 0:
        return []
    scale = ctx.ocp.state_scale
    worst = int(np.argmax(viol))
    if viol[worst] <= TOL:
        return []
    i = int(states[worst])
    defect = float(g_rows[worst]) * scale[i]
    bad = np.unique(np.clip(np.searchsorted(ctx.problem.nodes, times[viol > TOL], "right") - 1,
                            0, ctx.n - 1))
    share = len(bad) / ctx.n
    text = (f"dynamics defect {fmt(abs(defect), ctx.state_units[i])} in {ctx.state_names[i]} "
            f"at {fmt_time(times[worst] * ctx.t_safe)}")
    if share > 0:
        text += f" (the dynamics are not met on {share:.0%} of the intervals)"
    return [((3, float(viol[worst])), text)]


def _rates(ctx, name, viol, g_rows, lbg, ubg):
    nr = len(ctx.rated)
    if nr == 0 or len(viol) == 0:
        return []
    worst = int(np.argmax(viol))
    if viol[worst] <= TOL:
        return []
    i = ctx.rated[worst % nr]
    j = min(worst // nr, len(ctx.rate_dt) - 1)
    excess = float(viol[worst]) * ctx.ocp.control_scale[i] / ctx.rate_dt[j]
    unit = ctx.control_units[i]
    side = "upper" if name == "rate_upper" else "lower"
    return [((3, float(viol[worst])),
             f"{ctx.control_names[i]} rate bound ({side}) exceeded by "
             f"{fmt(excess, unit)}/s at {fmt_time(ctx.change_times[j])}")]


def _declared(ctx, name, viol, g_rows, lbg, ubg, labels):
    worst = int(np.argmax(viol))
    if viol[worst] <= TOL:
        return []
    section, quantity = _group_kind(name)
    label, unit, describe = (tuple(labels.get(name, ())) + (None, None, None))[:3]
    if describe is not None:  # the caller knows what the row means physically
        return [((3, float(viol[worst])), describe(float(g_rows[worst])))]
    if label is None:
        if section is not None:
            q_label, unit = _quantity(quantity, ctx.state_names, ctx.control_names)
            label = {"path": f"path constraint on {q_label}",
                     "events": f"event constraint on {q_label}",
                     "integrals": f"integral constraint on {q_label}",
                     "terminal": f"terminal {q_label}"}[section]
            if section == "integrals":
                unit = f"{unit} s".strip()
        else:
            label, unit = f"constraint '{name}'", ""
    amount = float(viol[worst])
    where = ctx.row_time(name, worst, len(viol))
    bound = ubg[worst] if g_rows[worst] > ubg[worst] else lbg[worst]
    side = "max" if g_rows[worst] > ubg[worst] else "min"
    if section == "terminal":
        text = f"{label} off by {fmt(amount, unit)} ({side} {fmt(bound, unit)})"
    else:
        text = f"{label} violated by {fmt(amount, unit)}"
        if where is not None and section != "integrals":
            text += f" at {fmt_time(where)}"
        if np.isfinite(bound):
            text += f" ({side} {fmt(bound, unit)})"
    share = float(np.mean(viol > TOL))
    if len(viol) > 2 and share > 0:
        text += f", on {share:.0%} of the grid"
    return [((3, amount / max(abs(bound), 1.0) if np.isfinite(bound) else amount), text)]


def _variable_bounds(ctx, lbx, ubx):
    """Bounds violated by the iterate itself (IPOPT keeps them, except on failure)."""
    out = []
    x = ctx.x
    viol = np.maximum(np.maximum(lbx - x, x - ubx), 0)
    if not np.any(viol > TOL):
        return out
    k = int(np.argmax(viol))
    problem = ctx.problem
    lay = problem.layout
    if k < lay.state_start:
        out.append(((3, float(viol[k])), f"final time outside its bounds by "
                                    f"{viol[k] * problem.time_scale:.3g} s"))
    elif k < lay.control_start:
        i, point = (k - lay.state_start) % lay.ny, (k - lay.state_start) // lay.ny
        i = problem.local_states[i]
        val = viol[k] * ctx.ocp.state_scale[i]
        name = "depth" if ctx.state_names[i] == "z" else ctx.state_names[i]
        if point in (0, lay.n_points - 1):
            text = (f"{'initial' if point == 0 else 'terminal'} {name} off by "
                    f"{fmt(val, ctx.state_units[i])}")
        else:
            text = (f"state {ctx.state_names[i]} outside its bounds by "
                    f"{fmt(val, ctx.state_units[i])} at {fmt_time(ctx.point_times[point])}")
        out.append(((3, float(viol[k])), text))
    elif k >= lay.link_start:  # a memory unknown (solve/memory.py)
        point = (k - lay.link_start) // lay.n_links
        out.append(((3, float(viol[k])), f"delayed-cavity unknown outside its bounds at "
                                    f"{fmt_time(ctx.point_times[point])}"))
    else:
        r = k - lay.control_start
        i, j = r % lay.nu, r // lay.nu
        val = viol[k] * ctx.ocp.control_scale[i]
        out.append(((3, float(viol[k])), f"control {ctx.control_names[i]} outside its bounds by "
                                    f"{fmt(val, ctx.control_units[i])} at "
                                    f"{fmt_time(ctx.control_times[j])}"))
    return out


def _active(ctx, lbx, ubx, lbg, ubg, g, slices, labels, violated):
    """Bounds the iterate sits on: final time, control saturation, rate limits, path limits."""
    out = []
    problem, ocp = ctx.problem, ctx.ocp
    t_lo, t_hi = lbx[0] * problem.time_scale, ubx[0] * problem.time_scale
    t = ctx.t_final
    if t_hi > t_lo and np.isfinite(t):
        if t >= t_hi * (1 - 10 * ACTIVE):
            out.append(((2.5 if violated else 1, 1.0), f"final time at its upper bound {t_hi:.3g} s (final_time.max): "
                                f"the maneuver may need longer"))
        elif t <= t_lo * (1 + 10 * ACTIVE):
            out.append(((2.5 if violated else 1, 0.5), f"final time at its lower bound {t_lo:.3g} s "
                                      f"(final_time.min)"))
    lay = problem.layout
    controls = slice(lay.control_start, lay.link_start)  # the memory unknowns follow them
    ulo = lbx[controls].reshape(lay.n_values, lay.nu)
    uhi = ubx[controls].reshape(lay.n_values, lay.nu)
    us = ctx.x[controls].reshape(lay.n_values, lay.nu)
    for i, name in enumerate(ctx.control_names):
        free = uhi[:-1, i] > ulo[:-1, i]
        if not np.any(free):
            continue
        span = np.where(free, uhi[:-1, i] - ulo[:-1, i], 1.0)
        at_hi = free & (us[:-1, i] >= uhi[:-1, i] - ACTIVE * span)
        at_lo = free & (us[:-1, i] <= ulo[:-1, i] + ACTIVE * span)
        for mask, side, bound in ((at_hi, "upper", ocp.control_upper[i]),
                                  (at_lo, "lower", ocp.control_lower[i])):
            share = float(np.mean(mask[free]))
            if share > 0:
                out.append(((1, share),
                            f"{name} at its {side} bound {fmt(bound, ctx.control_units[i])} "
                            f"on {share:.0%} of the grid"))
    nr = len(ctx.rated)
    if nr and "rate_upper" in slices:
        up = g[slices["rate_upper"]].reshape(-1, nr)
        for c, i in enumerate(ctx.rated):
            lim = ocp.control_rate[i] * ctx.rate_dt / ocp.control_scale[i]  # scaled, per column
            du = up[:, c] + lim  # (du - lim) + lim
            share = float(np.mean(np.abs(du) >= (1 - ACTIVE) * lim))
            if share > 0:
                out.append(((1, share),
                            f"{ctx.control_names[i]} rate bound active on {share:.0%} of the "
                            f"grid"))
    for name, sl in slices.items():
        if name != "no_contact" and _group_kind(name)[0] != "path" or name in violated:
            continue
        rows, hi, lo_ = g[sl], ubg[sl], lbg[sl]
        if len(rows) < 3:
            continue
        with np.errstate(invalid="ignore"):
            at = (np.isfinite(hi) & (rows >= hi - ACTIVE * np.maximum(np.abs(hi), 1e-3))) | \
                (np.isfinite(lo_) & (rows <= lo_ + ACTIVE * np.maximum(np.abs(lo_), 1e-3)))
        share = float(np.mean(at))
        if share > 0:
            label = (tuple(labels.get(name, ())) + (None,))[0] or (
                f"path constraint on {_group_kind(name)[1]}" if name != "no_contact"
                else "no-contact constraint")
            out.append(((1, share), f"{label} at its limit on {share:.0%} of the grid"))
    return out


# ============================================================================ non-finite values
def _first_nonfinite(array):
    bad = np.argwhere(~np.isfinite(np.asarray(array, float)))
    return tuple(bad[0]) if len(bad) else None


def _word(v):
    return "NaN" if np.isnan(v) else "Inf"


def nonfinite(problem, x, p=None, g=None, resimulated=None):
    """Lines naming where NaN/Inf come from: the iterate itself, the state derivatives at the
    scheme's evaluation points, the constraint groups, the Jacobian of the dynamics, the
    re-simulation; empty if everything is finite."""
    ctx = _Context(problem, x, p)
    ocp = ctx.ocp
    out = []
    if not np.isfinite(ctx.t_final):
        out.append(f"the solver returned final time = {_word(ctx.t_final)}")
    bad = _first_nonfinite(ctx.states)
    if bad is not None:
        k, i = bad
        out.append(f"the solver returned {_word(ctx.states[k, i])} for state "
                   f"{ctx.state_names[i]} at {fmt_time(ctx.node_times[k])} (node {k})")
    bad = _first_nonfinite(ctx.controls)
    if bad is not None:
        k, i = bad
        out.append(f"the solver returned {_word(ctx.controls[k, i])} for control "
                   f"{ctx.control_names[i]} on the interval at {fmt_time(ctx.node_times[k])}")
    if out:
        return out
    points = _dynamics_points(ctx)
    for ys, us, times, intervals in points:
        f = np.array(ocp.dynamics.map(len(times))(ys.T, us.T).full()).T  # (samples, ny)
        bad = _first_nonfinite(f)
        if bad is not None:
            k, i = bad
            return [f"the dynamics give {_word(f[k, i])} for the derivative of "
                    f"{ctx.state_names[i]} ({ctx.state_names[i]}') at {fmt_time(times[k])} "
                    f"(interval {intervals[k]} of {ctx.n}), from finite states and controls"]
    if g is None:
        g = constraint_values(problem, ctx.x, ctx.p)
    g = np.asarray(g, float)
    for name, sl in problem.group_slices().items():
        rows = g[sl]
        bad = _first_nonfinite(rows)
        if bad is not None:
            (r,) = bad
            where = ctx.row_time(name, r, len(rows))
            at = f" at {fmt_time(where)}" if where is not None else ""
            return [f"constraint group '{name}' is {_word(rows[r])}{at} (row {r})"]
    ys_, us_ = ca.MX.sym("y", ocp.n_states), ca.MX.sym("u", ocp.n_controls)
    fy = ocp.dynamics(ys_, us_)
    jac = ca.Function("dynamics_jacobian", [ys_, us_], [ca.jacobian(fy, ys_), ca.jacobian(fy, us_)])
    for ys, us, times, intervals in points:
        for k in range(len(times)):
            jy, ju = (np.array(m.full()) for m in jac(ys[k], us[k]))
            for mat, names in ((jy, ctx.state_names), (ju, ctx.control_names)):
                bad = _first_nonfinite(mat)
                if bad is not None:
                    i, j = bad
                    return [f"the derivative of {ctx.state_names[i]}' with respect to "
                            f"{names[j]} is {_word(mat[i, j])} at {fmt_time(times[k])} "
                            f"(interval {intervals[k]} of {ctx.n}): the Jacobian the solver "
                            f"needs"]
    if resimulated is not None:
        bad = _first_nonfinite(resimulated)
        if bad is not None:
            k, i = bad
            return [f"the re-simulation (CVODES) gave {_word(resimulated[k, i])} in "
                    f"{ctx.state_names[i]} by {fmt_time(ctx.point_times[k])} (point {k})"]
    return []


def _dynamics_points(ctx):
    """[(states, controls, times, intervals)] where the scheme evaluates the dynamics."""
    problem = ctx.problem
    scheme, layout = problem.scheme, problem.control_layout
    ys, us, times, intervals = [], [], [], []
    for k, weights, tau in scheme.dynamics_samples():
        pts = scheme.interval_points[k]
        ys.append(weights @ ctx.states[pts])
        us.append(sum(w * ctx.controls[v] for v, w in layout.sample(k, tau, problem.mesh)))
        a, b = ctx.node_times[k], ctx.node_times[k + 1]
        times.append(a + tau * (b - a))
        intervals.append(k)
    return [(np.array(ys), np.array(us), np.array(times), intervals)]


def constraint_values(problem, x, p=None):
    """g(x) evaluated afresh (IPOPT's returned g need not belong to x after a failure)."""
    fn = getattr(problem, "_diagnostics_g", None)
    if fn is None:
        nlp = problem.nlp
        fn = ca.Function("g", [nlp["x"], nlp["p"]], [nlp["g"]])
        problem._diagnostics_g = fn  # cached on the problem: built once per NLP
    p = np.asarray(problem.params() if p is None else p, float)
    return np.array(fn(np.asarray(x, float), p).full()).ravel()


# ============================================================================ entry point
def diagnose(problem, x, g, bounds, p=None, status=None, resimulated=None, labels=None,
             limit=None):
    """Plain-language reasons for a failed solve, most severe first.

    problem: the TranscribedProblem; x, g: the NLP's last iterate and its constraint values;
    bounds: (lbx, ubx, lbg, ubg) as used by the solve; p: the parameters; status: the IPOPT
    return status; resimulated: (n+1, ny) states re-integrated with the iterate's controls;
    labels: {group name: (label, unit) or (label, unit, describe)} for groups whose meaning the
    problem does not carry (e.g. {"no_contact": ("no-contact clearance", "m")}); ``describe``
    turns the worst row's value into the whole line; limit: at most that many lines.
    """
    labels = dict(labels or {})
    lbx, ubx, lbg, ubg = (np.asarray(b, float) for b in bounds)
    x = np.asarray(x, float)
    if np.all(np.isfinite(x)):
        g = constraint_values(problem, x, p)
    else:
        g = np.asarray(g, float)
    bad = nonfinite(problem, x, p, g, resimulated)
    if bad:  # the rest would be computed from NaN: name the source and stop
        lines = bad + ([STATUS_WORDS[status]] if status in STATUS_WORDS else [])
        return lines[:limit] if limit else lines
    items = []
    ctx = _Context(problem, x, p)
    slices = problem.group_slices()
    violated = set()
    if np.all(np.isfinite(g)):
        viol_all = np.maximum(np.maximum(lbg - g, g - ubg), 0)
        for name, sl in slices.items():
            if sl.stop <= sl.start:
                continue
            viol, rows = viol_all[sl], g[sl]
            if name in ctx.problem.defect_groups:
                found = _dynamics(ctx, name, viol, rows)
            elif name in ("rate_upper", "rate_lower"):
                found = _rates(ctx, name, viol, rows, lbg[sl], ubg[sl])
            else:
                found = _declared(ctx, name, viol, rows, lbg[sl], ubg[sl], labels)
            items += found
            if found:
                violated.add(name)
        if np.all(np.isfinite(x)):
            items += _variable_bounds(ctx, lbx, ubx)
            items += _active(ctx, lbx, ubx, lbg, ubg, g, slices, labels, violated)
    if resimulated is not None and np.all(np.isfinite(resimulated)) and violated:
        items += _resimulated_end(ctx, resimulated, lbx, ubx)
    if status in STATUS_WORDS:
        items.append(((0, 0.0), STATUS_WORDS[status]))
    items.sort(key=lambda item: (-item[0][0], -item[0][1]))
    lines, seen = [], set()
    for _, line in items:
        if line not in seen:
            seen.add(line)
            lines.append(line)
    return lines[:limit] if limit else lines


def _resimulated_end(ctx, resim, lbx, ubx):
    """Where the returned controls really lead: the re-simulated final state against the
    terminal bounds (the worst one, e.g. 'terminal depth off by 37 m when re-simulated')."""
    lay = ctx.problem.layout
    local = ctx.problem.local_states
    end = lay.state_start + (lay.n_points - 1) * lay.ny
    lo = np.full(ctx.ocp.n_states, -np.inf)
    hi = np.full(ctx.ocp.n_states, np.inf)
    lo[local] = lbx[end:end + lay.ny] * ctx.ocp.state_scale[local]
    hi[local] = ubx[end:end + lay.ny] * ctx.ocp.state_scale[local]
    y = resim[-1]
    off = np.maximum(np.maximum(lo - y, y - hi), 0)
    scaled = off / ctx.ocp.state_scale
    k = int(np.argmax(scaled))
    if scaled[k] <= 1e-3:
        return []
    name, unit = ctx.state_names[k], ctx.state_units[k]
    if name == "z":
        name = "depth"
    return [((2, float(scaled[k])), f"re-simulated with the returned controls, the terminal "
                                     f"{name} is off by {fmt(float(off[k]), unit)}")]
