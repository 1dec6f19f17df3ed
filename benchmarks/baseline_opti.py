"""Baseline 1: the planar minimum-time dive family written the plain way with CasADi's Opti.

The same optimal control problem as `supercav dive -m configs/maneuvers/paper/dive.yaml` (the
paper's midpoint setting), written as a user would with `casadi.Opti()`: MX decision variables
T, Y (13 x n+1), U (5 x n); the vehicle's dynamics function called on MX in a Python loop (no
`expand`, no `map`); every bound and condition an Opti constraint; and the whole Opti problem REBUILT for every
continuation step, the previous solution as the initial guess.

What is deliberately the same as supercav, so that the two converge to the same optimum and
the comparison is of the implementation, not of the formulation:
- the unknowns are scaled like supercav's (Y = Ys * STATE.scales, U = Us * control_scales,
  T = Ts * final_time.guess) and the defect and rate rows are divided by the same scales;
- the midpoint rule on a uniform grid, the cost T^2 + alpha * sum |du / range|^2 / h with the
  trim control held before t = 0, the rate bounds |du| <= rate * h, the last interval's
  controls back at trim, the no-contact path constraint h_p <= -margin at every node (the
  last node uses the last control), u in [40, 200] m/s, terminal trim at the new depth
  (u, w, q, q2 and z fixed, q0 >= 0);
- the planar dive: rudders held at trim, lateral states v p r y q1 q3 fixed at zero by
  equality constraints, and (as supercav does) no dynamics rows for those six states: with
  them fixed the rows are identically 0 = 0 and only make the constraint Jacobian rank
  deficient (``lateral_defects=True`` keeps them, to see what a naive user would hit:
  IPOPT stops at once with Not_Enough_Degrees_Of_Freedom, 1701 equality rows for 1454
  unknowns);
- IPOPT with the options of the maneuver file (tol 1e-8, mu_strategy adaptive,
  fixed_variable_treatment relax_bounds; the latter is inert here because Opti passes no
  fixed variables, everything is a constraint row).

Run alone:  python benchmarks/baseline_opti.py [--depths 5 10 20 30 40 50] [--json FILE]
"""

import argparse
import json
import time

import casadi as ca
import numpy as np

FAMILY = [5.0, 10.0, 20.0, 30.0, 40.0, 50.0]
FROZEN = (1, 3, 5, 7, 10, 12)  # v p r y q1 q3
TERMINAL = (0, 2, 4, 11)  # u w q q2 back at trim; z at depth; q0 >= 0


def setup():
    """Model, trim and the dive's data (shared with supercav; not part of the timing)."""
    from supercav_cli import api
    from supercav_cli.model.states import STATE
    from supercav_cli.problem.quantities import quantity_function
    from supercav_cli.solve.ipopt import ipopt_options

    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    # the paper's midpoint dive (the shipped dive.yaml is Radau collocation since the staged
    # solver; its continuation steps are this problem on its own settings)
    mcfg, _ = api.load_maneuver("dive", api.package_config("maneuvers/paper/dive.yaml"))
    nu = model.n_controls
    lo, hi, rate = (np.array(a, float) for a in (model.control_lower, model.control_upper,
                                                 model.control_rate))
    for name, act in mcfg.actuators.items():
        i = model.control_index(name)
        lo[i], hi[i], r = act.si()
        rate[i] = np.inf if r is None else r
    weights = np.ones(nu)
    held = dict(mcfg.fixed_controls)
    for name in mcfg.dive.lateral_controls:
        held.setdefault(name, float(tr.controls[model.control_index(name)]))
    u_before = np.array(tr.controls, float)
    for name, value in held.items():
        i = model.control_index(name)
        lo[i] = hi[i] = value
        rate[i], weights[i], u_before[i] = np.inf, 0.0, value
    rng = hi - lo
    data = {
        "model": model, "trim": tr, "n": mcfg.grid.intervals,
        "ys": np.array(STATE.scales, float), "us": model.control_scales(),
        "t_scale": mcfg.final_time.guess, "t_bounds": (mcfg.final_time.min, mcfg.final_time.max),
        "lo": lo, "hi": hi, "rate": rate, "weights": weights, "u_before": u_before,
        "norm": np.where(rng > 0, rng, 1.0), "alpha": mcfg.cost.rate_weight,
        "w_time": mcfg.cost.time_weight,
        "u_bounds": mcfg.state_bounds.get("u", (-np.inf, np.inf)),
        "margin": mcfg.no_contact.margin,
        "h_p": quantity_function(model, "h_p"),
        "options": ipopt_options(**mcfg.solver.model_dump()),
    }
    return data


def trim_guess(d):
    """T = final_time.guess, constant trim states flying ahead, trim controls (as supercav)."""
    tr, n = d["trim"], d["n"]
    t_final = d["t_scale"]
    times = np.linspace(0, 1, n + 1) * t_final
    y = np.tile(tr.state, (n + 1, 1))
    y[:, 6] = times * tr.speed * np.cos(tr.yaw)
    y[:, 7] = times * tr.speed * np.sin(tr.yaw)
    return t_final, y.T, np.tile(tr.controls, (n, 1)).T


def build(d, depth, lateral_defects=False):
    """A new Opti problem for one depth; returns (opti, Ts, Ys, Us)."""
    model, tr, n = d["model"], d["trim"], d["n"]
    ys, us = d["ys"], d["us"]
    ny, nu = model.n_states, model.n_controls
    opti = ca.Opti()
    t_s = opti.variable()
    y_s = opti.variable(ny, n + 1)
    u_s = opti.variable(nu, n)
    t_final = t_s * d["t_scale"]
    y = y_s * ca.repmat(ca.DM(ys), 1, n + 1)
    u = u_s * ca.repmat(ca.DM(us), 1, n)
    h = t_final / n

    opti.subject_to(opti.bounded(d["t_bounds"][0] / d["t_scale"], t_s,
                                 d["t_bounds"][1] / d["t_scale"]))
    opti.subject_to(y_s[:, 0] == tr.state / ys)  # start in trim
    active = [i for i in range(ny) if lateral_defects or i not in FROZEN]
    for k in range(n):  # midpoint rule
        f = model.dynamics(0.5 * (y[:, k] + y[:, k + 1]), u[:, k])
        defect = (y[:, k + 1] - y[:, k] - h * f) / ys
        opti.subject_to(defect[active] == 0)
    for i in FROZEN:  # planar: the lateral states stay at their zero trim values
        opti.subject_to(y_s[i, 1:] == tr.state[i] / ys[i])
    u_lo, u_hi = d["u_bounds"]
    opti.subject_to(opti.bounded(u_lo / ys[0], y_s[0, 1:], u_hi / ys[0]))
    for i in TERMINAL:
        opti.subject_to(y_s[i, -1] == tr.state[i] / ys[i])
    opti.subject_to(y_s[8, -1] == (tr.state[8] - depth) / ys[8])
    opti.subject_to(y_s[9, -1] >= 0)

    for i in range(nu):  # actuator ranges; held rudders as equalities
        if d["lo"][i] == d["hi"][i]:
            opti.subject_to(u_s[i, :] == d["lo"][i] / us[i])
        else:
            opti.subject_to(opti.bounded(d["lo"][i] / us[i], u_s[i, :], d["hi"][i] / us[i]))
    free = [i for i in range(nu) if d["lo"][i] < d["hi"][i]]  # held ones are fixed already
    opti.subject_to(u_s[free, -1] == tr.controls[free] / us[free])  # last interval at trim
    u_prev = ca.horzcat(ca.DM(d["u_before"]), u[:, :-1])
    du = u - u_prev
    for i in range(nu):  # rate bounds |du| <= rate * h
        if np.isfinite(d["rate"][i]):
            opti.subject_to((du[i, :] - d["rate"][i] * h) / us[i] <= 0)
            opti.subject_to((du[i, :] + d["rate"][i] * h) / us[i] >= 0)
    for k in range(n + 1):  # afterbody off the cavity wall at every node
        opti.subject_to(d["h_p"](y[:, k], u[:, min(k, n - 1)]) <= -d["margin"])

    du_n = du / ca.repmat(ca.DM(d["norm"]), 1, n)
    rates = ca.sum2(ca.mtimes(ca.DM(d["weights"]).T, du_n**2)) / h
    opti.minimize(d["w_time"] * t_final**2 + d["alpha"] * rates)
    opti.solver("ipopt", dict(d["options"]))
    return opti, t_s, y_s, u_s


def solve_depth(d, depth, guess, lateral_defects=False):
    """Build and solve one continuation step; returns (figures, (T, Y, U) solution)."""
    t0 = time.perf_counter()
    opti, t_s, y_s, u_s = build(d, depth, lateral_defects)
    t_final, y, u = guess
    opti.set_initial(t_s, t_final / d["t_scale"])
    opti.set_initial(y_s, y / d["ys"][:, None])
    opti.set_initial(u_s, u / d["us"][:, None])
    t1 = time.perf_counter()
    try:  # solve_limited: no exception at the iteration or time limit: report it instead
        sol = opti.solve_limited()
        value = sol.value
    except RuntimeError:  # IPOPT refused or failed hard (e.g. Not_Enough_Degrees_Of_Freedom)
        value = opti.debug.value
    t2 = time.perf_counter()
    stats = opti.stats()
    ipopt_time = sum(v for k, v in stats.items() if k.startswith("t_wall_"))  # callbacks only
    t_sol = float(value(t_s)) * d["t_scale"]
    y_sol = np.array(value(y_s)) * d["ys"][:, None]
    u_sol = np.array(value(u_s)) * d["us"][:, None]
    fig = {"depth": depth, "status": stats.get("return_status"),
           "success": bool(stats.get("success")), "iterations": int(stats.get("iter_count", -1)),
           "T": t_sol, "objective": float(value(opti.f)),
           "build_s": t1 - t0, "solve_s": t2 - t1, "eval_s": ipopt_time}
    return fig, (t_sol, y_sol, u_sol)


def adapt(d, solution, old, new):
    """The previous dive with its depth profile stretched to the new depth (as supercav)."""
    t_final, y, u = solution
    y = y.copy()
    z0 = d["trim"].state[8]
    if old > 0:
        y[8, :] = z0 + (y[8, :] - z0) * (new / old)
    return t_final, y, u


def run_family(depths=FAMILY, lateral_defects=False, data=None):
    """The continuation family, rebuilt for every depth; returns a dict of figures."""
    d = data or setup()
    start = time.perf_counter()
    rows, base, base_depth = [], None, 0.0
    for depth in depths:
        guess = trim_guess(d) if base is None else adapt(d, base, base_depth, depth)
        fig, sol = solve_depth(d, depth, guess, lateral_defects)
        rows.append(fig)
        if not fig["success"]:
            break  # the plain way has no step halving: report the failure
        base, base_depth = sol, depth
    total = time.perf_counter() - start
    return {"method": "casadi.Opti, MX, no expand, rebuilt per step",
            "intervals": d["n"], "lateral_defects": lateral_defects, "depths": list(depths),
            "steps": rows, "family_s": total,
            "build_s": sum(r["build_s"] for r in rows), "solve_s": sum(r["solve_s"] for r in rows),
            "iterations": sum(r["iterations"] for r in rows),
            "all_converged": all(r["success"] for r in rows) and len(rows) == len(depths)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depths", nargs="*", type=float, default=FAMILY)
    parser.add_argument("--lateral-defects", action="store_true",
                        help="keep the dynamics rows of the frozen lateral states")
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args()
    res = run_family(args.depths, args.lateral_defects)
    print(f"{'depth m':>8} {'status':>22} {'iter':>5} {'T s':>10} {'build s':>8} {'solve s':>8}")
    for r in res["steps"]:
        print(f"{r['depth']:8g} {r['status']:>22} {r['iterations']:5d} {r['T']:10.6f} "
              f"{r['build_s']:8.2f} {r['solve_s']:8.2f}")
    print(f"family: {res['family_s']:.1f} s ({res['iterations']} iterations)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)


if __name__ == "__main__":
    main()
