"""supercav benchmark suite (issue 6): one script, one table per section, optional JSON.

Run:  python benchmarks/suite.py [--quick] [--only dive,turn,track,grid,sweeps,e2e,report,
                                  opti,rockit] [--json out.json]

Every measurement runs in its own subprocess (``suite.py --child NAME ARGS``), so cold
starts are real and peak memory (the child's max RSS from ``os.wait4``) is not contaminated by
earlier measurements. Each measurement is a small function ``m_*`` below, using only the
public library API (supercav_cli.api, OcpSolver, problem.maneuvers) or the CLI. See
benchmarks/README.md for what each figure means.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SWEEPS = ["dives", "dives-fixed-thrust", "dive-alpha", "turns", "tracking"]
FAMILY = [5.0, 10.0, 20.0, 30.0, 40.0, 50.0]  # configs/sweeps/dives.yaml, one chain
EVAL_KEYS = ("t_wall_nlp_f", "t_wall_nlp_g", "t_wall_nlp_grad_f", "t_wall_nlp_jac_g",
             "t_wall_nlp_hess_l", "t_wall_nlp_grad")
CASES = {  # family: (target, neighbour for the warm start, re-plan target or None)
    "dive": (50.0, 40.0, 50.5),
    "turn": (90.0, 80.0, None),
    "track": (90.0, 80.0, None),
}
QUICK_CASES = {"dive": (50.0, 40.0, 50.5), "turn": (20.0, 10.0, None),
               "track": (20.0, 10.0, None)}
SECTIONS = ("dive", "turn", "track", "grid", "sweeps", "e2e", "report", "opti", "rockit")


def now():
    return time.perf_counter()


# ============================================================================ measurements
# Each runs inside a child process and returns a JSON-serializable dict.

def _setup(family, intervals=None):
    """Model, trim and the family's solver (api.FamilySolver, the production loop), optionally
    on a uniform grid of ``intervals``; returns (FamilySolver, setup seconds)."""
    from supercav_cli import api

    t0 = now()
    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver(family)
    if intervals is not None:
        mcfg = mcfg.model_copy(update={"grid": mcfg.grid.model_copy(
            update={"intervals": intervals, "spacing": "uniform", "nodes": None})})
    setup_s = now() - t0
    return api.FamilySolver(model, tr, mcfg, src), setup_s


def _shares(nlps):
    """Evaluation (functions + derivatives) vs the rest of IPOPT's time over some solves."""
    total = sum(r.wall_time for r in nlps)
    parts = {k: sum(r.timings.get(k, 0.0) for r in nlps) for k in EVAL_KEYS}
    ev = sum(parts.values())
    return {"solver_s": total, "eval_s": ev, "eval_share": ev / total if total else None,
            "linalg_other_share": 1 - ev / total if total else None,
            "by_function_s": parts, "iterations": sum(r.iterations for r in nlps),
            "ms_per_iteration": 1e3 * total / max(1, sum(r.iterations for r in nlps))}


def _solver_loop(fs):
    """fs.solve_at with every NLP recorded (all starts of a step) and the best solution of
    each value kept."""
    log = []
    solve = fs.solver.solve

    def logged(*args, **kwargs):
        sol = solve(*args, **kwargs)
        log.append(sol.nlp)
        return sol

    fs.solver.solve = logged

    def solve_at(value, base, base_value):
        mark = len(log)
        best = fs.solve_at(value, base, base_value)
        best.starts = len(log) - mark
        solve_at.solutions[value] = best
        return best

    solve_at.solutions = {}  # value -> best solution of the latest solve there
    return solve_at, log


def _sol(sol):
    return {"success": bool(sol.success), "status": sol.status, "T": float(sol.t_final),
            "iterations": int(sol.nlp.iterations), "solve_s": float(sol.nlp.wall_time),
            "objective": float(sol.nlp.objective)}


def m_case(family, target, neighbour, replan=None):
    """Build, solve from the first guess at the target, along the shipped continuation, and warm
    from the neighbouring solution (and a small re-plan step); timing shares."""
    from supercav_cli.solve.continuation import continuation

    fs, setup_s = _setup(family)
    mcfg, solver = fs.mcfg, fs.solver
    solve_at, log = _solver_loop(fs)
    out = {"family": family, "target": target, "neighbour": neighbour,
           "intervals": len(fs.nodes) - 1, "setup_s": setup_s, "build_s": fs.build_time}

    fs.maneuver.set_parameter(target)  # 1. straight from the first guess
    mark = len(log)
    sol = solver.solve(*fs.first_guess(target))
    out["direct"] = _sol(sol)
    out["direct"]["shares"] = _shares(log[mark:])

    c = mcfg.continuation  # 2. the shipped continuation, trim -> target
    mark = len(log)
    t0 = now()
    sol_t, stages, reached = continuation(solve_at, target, 0.0, c.first_step, c.step,
                                          c.min_step)
    cont = _sol(sol_t)
    cont.update(wall_s=now() - t0, steps=[s.value for s in stages],
                iterations=sum(s.iterations for s in stages),
                solve_s=sum(s.wall_time for s in stages), reached=reached,
                success=bool(sol_t.success and abs(reached - target) < 1e-9),
                shares=_shares(log[mark:]))
    out["continuation"] = cont

    # 3. warm start from the neighbour: reuse it if the continuation passed through it
    # (turn, track: 80 deg), else continue from the trim to it (dive: 40 m)
    sol_n = solve_at.solutions.get(neighbour)
    if sol_n is not None and sol_n.success:
        reached_n, out["neighbour_from"] = neighbour, "the target's continuation"
    else:
        sol_n, _, reached_n = continuation(solve_at, neighbour, 0.0, c.first_step, c.step,
                                           c.min_step)
        out["neighbour_from"] = "its own continuation from the trim"
    out["neighbour_T"] = float(sol_n.t_final)
    out["neighbour_converged"] = bool(sol_n.success and abs(reached_n - neighbour) < 1e-9)
    mark = len(log)
    sol_w = solve_at(target, sol_n, neighbour)
    out["warm"] = _sol(sol_w)
    out["warm"].update(starts=sol_w.starts, shares=_shares(log[mark:]),
                       T_difference_vs_continuation=float(sol_w.t_final - sol_t.t_final))
    if replan is not None:  # 4. guidance re-planning: a small step from the solved target
        mark = len(log)
        sol_r = solve_at(replan, sol_t, target)
        out["replan"] = _sol(sol_r)
        out["replan"].update(value=replan, starts=sol_r.starts, shares=_shares(log[mark:]))
    return out


def m_grid_seed(path):
    """The 5 m dive on the shipped 80-interval grid, saved as the seed of the grid runs."""
    import numpy as np


    fs, _ = _setup("dive")
    solve_at, _ = _solver_loop(fs)
    sol = solve_at(5.0, None, 0.0)
    np.savez(path, time=sol.time, states=sol.states, controls=sol.controls,
             t_final=sol.t_final)
    return {"success": bool(sol.success), "T": float(sol.t_final)}


def m_grid(intervals, seed):
    """The 10 m dive on a uniform grid of ``intervals``: build time, then one continuation
    step 5 m -> 10 m from the 5 m solution resampled onto the grid (comparable iterations)."""
    import numpy as np

    from supercav_cli import api

    fs, _ = _setup("dive", intervals)
    nodes, build_s = fs.nodes, fs.build_time
    solve_at, log = _solver_loop(fs)
    z = np.load(seed)
    seed_sol = type("Seed", (), {"time": z["time"], "states": z["states"],
                                 "controls": z["controls"], "t_final": float(z["t_final"])})()
    t_s, y_s, u_s = api.resample(seed_sol, nodes)
    base = type("Base", (), {"time": nodes * t_s, "states": y_s, "controls": u_s})()
    sol = solve_at(10.0, base, 5.0)
    out = _sol(sol)
    out.update(intervals=intervals, build_s=build_s, shares=_shares(log),
               ms_per_iteration=1e3 * sol.nlp.wall_time / max(1, sol.nlp.iterations))
    return out


def m_family_supercav(depths):
    """The dive family through api.run_family (one build, continuation, verification)."""
    from supercav_cli import api

    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("dive")
    t0 = now()
    runs = api.run_family(cfg, model, mcfg, src, depths, trim_result=tr)
    wall = now() - t0
    steps = [{"depth": r.target, "T": float(r.solution.t_final),
              "objective": float(r.solution.nlp.objective),
              "iterations": int(sum(s.iterations for s in r.stages)),
              "solve_s": float(sum(s.wall_time for s in r.stages)),
              "success": bool(r.converged)} for r in runs]
    build = float(runs[0].build_time)
    solve = sum(s["solve_s"] for s in steps)
    return {"method": "supercav api.run_family", "depths": depths, "steps": steps,
            "build_s": build, "solve_s": solve, "family_s": build + solve,
            "run_family_wall_s": wall, "iterations": sum(s["iterations"] for s in steps),
            "all_converged": all(s["success"] for s in steps) and len(steps) == len(depths)}


def m_family_opti(depths):
    sys.path.insert(0, str(HERE))
    import baseline_opti

    return baseline_opti.run_family(depths)


def m_family_rockit(depths):
    import importlib.util

    if importlib.util.find_spec("rockit") is None:
        return {"available": False,
                "reason": "rockit is not installed (pip install -e '.[bench]')"}
    sys.path.insert(0, str(HERE))
    import baseline_rockit

    try:
        return baseline_rockit.run_family(depths)
    except Exception as exc:  # an incompatible rockit: say so instead of failing the suite
        return {"available": False, "reason": f"rockit failed: {type(exc).__name__}: {exc}"}


CHILDREN = {f.__name__: f for f in (m_case, m_grid_seed, m_grid, m_family_supercav,
                                    m_family_opti, m_family_rockit)}


# ============================================================================ process runners
def _wait(proc):
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return usage.ru_maxrss / 1024.0  # kB -> MB (Linux)


def run_child(name, **kwargs):
    """Run measurement ``name`` in a fresh interpreter; its dict plus wall time and peak RSS."""
    t0 = now()
    with tempfile.NamedTemporaryFile("r", suffix=".json") as out:
        proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--child", name,
                                 json.dumps(kwargs), out.name],
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        err = proc.stderr.read()
        rss = _wait(proc)
        text = Path(out.name).read_text()
    res = json.loads(text) if text.strip() else {
        "error": f"exit {proc.returncode}: {err.strip().splitlines()[-1:] or ''}"}
    res.update(process_wall_s=now() - t0, peak_rss_mb=rss)
    return res


def supercav_cmd():
    exe = Path(sys.executable).parent / "supercav"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "supercav_cli"]


def run_cmd(argv):
    """Wall time from process start to exit, exit code, peak RSS (max over its processes)."""
    t0 = now()
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    rss = _wait(proc)
    return {"wall_s": now() - t0, "rc": proc.returncode, "peak_rss_mb": rss,
            "stderr_tail": err.strip().splitlines()[-2:]}


# ============================================================================ sections
def sec_case(family, quick):
    target, neighbour, replan = (QUICK_CASES if quick else CASES)[family]
    return run_child("m_case", family=family, target=target, neighbour=neighbour,
                     replan=replan)


def sec_grid(quick, tmp):
    grids = [80, 160] if quick else [80, 160, 320, 640]
    seed = str(Path(tmp) / "seed.npz")
    out = {"seed": run_child("m_grid_seed", path=seed), "grids": []}
    for n in grids:
        out["grids"].append(run_child("m_grid", intervals=n, seed=seed))
    return out


def m_sweep(name, workers, out_dir):
    """`supercav sweep` of a shipped sweep file as a subprocess: wall time, exit code, RSS."""
    return run_cmd(supercav_cmd() + ["sweep", str(ROOT / "configs/sweeps" / f"{name}.yaml"),
                                     "-o", str(Path(out_dir) / f"{name}-{workers}.h5"),
                                     "--workers", str(workers), "--quiet", "--overwrite"])


def sec_sweeps(quick, tmp, names=None, workers=(1, 2)):
    names = names or (["dives"] if quick else SWEEPS)
    out = []
    for name in names:
        runs = {str(n): m_sweep(name, n, tmp) for n in workers}  # keyed like in the JSON
        row = {"sweep": name, "runs": runs, "workers": list(workers),
               "speedup": runs[str(workers[0])]["wall_s"] / runs[str(workers[-1])]["wall_s"]}
        out.append(row)
    return out


def sec_e2e(quick, tmp):
    reps = 1 if quick else 3
    runs = [run_cmd(supercav_cmd() + ["dive", "--depth", "50", "-o", str(Path(tmp) / "d.h5"),
                                      "--quiet", "--overwrite"]) for _ in range(reps)]
    return {"runs": runs, "median_wall_s": statistics.median(r["wall_s"] for r in runs),
            "peak_rss_mb": max(r["peak_rss_mb"] for r in runs)}


def sec_report(quick, tmp):
    probe = subprocess.run(supercav_cmd() + ["report", "--help"], capture_output=True, text=True)
    if probe.returncode != 0:
        return {"available": False, "note": "`supercav report` does not exist in this checkout"}
    res = run_cmd(supercav_cmd() + ["report", "-o", str(Path(tmp) / "report"), "--workers", "2"])
    res["available"] = True
    return res


def sec_baseline(kind, quick, family_cache):
    depths = FAMILY[:2] if quick else FAMILY
    if "supercav" not in family_cache:
        family_cache["supercav"] = run_child("m_family_supercav", depths=depths)
    base = run_child(f"m_family_{kind}", depths=depths)
    sc = family_cache["supercav"]
    out = {"supercav": sc, kind: base}
    if base.get("family_s") and sc.get("family_s"):
        out["speedup"] = base["family_s"] / sc["family_s"]  # baseline time / supercav time
        out["ratio_supercav_to_baseline"] = sc["family_s"] / base["family_s"]
        pairs = zip(sc.get("steps", []), base.get("steps", []))
        out["T_agreement"] = [{"depth": a["depth"], "T_supercav": a["T"], "T_baseline": b["T"],
                               "difference": b["T"] - a["T"],
                               "objective_difference": b.get("objective", float("nan"))
                               - a.get("objective", float("nan")),
                               "baseline_converged": b["success"]} for a, b in pairs]
    return out


# ============================================================================ report
def verdict(value, target, better="lower"):
    if value is None:
        return "n/a"
    ok = {"lower": value < target, "at_most": value <= target, "higher": value >= target}
    return "PASS" if ok[better] else "MISS"


class Table:
    def __init__(self, title):
        self.title, self.rows = title, []

    def add(self, label, value, fmt="{:.3f}", target=None, better="lower", checks=None):
        shown = "-" if value is None else (fmt.format(value) if not isinstance(value, str)
                                           else value)
        if target is None:
            self.rows.append((label, shown, "", ""))
            return
        v = verdict(value, target, better)
        sign = {"lower": "<", "at_most": "<=", "higher": ">="}[better]
        self.rows.append((label, shown, f"{sign} {target:g}", v))
        if checks is not None:
            checks.append({"figure": f"{self.title}: {label}", "value": value,
                           "target": f"{sign} {target:g}", "result": v})

    def print(self):
        print(f"\n== {self.title}")
        w = max([len(r[0]) for r in self.rows] + [10])
        for label, value, target, v in self.rows:
            print(f"  {label:<{w}}  {value:>12}  {target:>8}  {v}")


def tabulate(results, checks):
    tables = []
    for family in ("dive", "turn", "track"):
        r = results.get(family)
        if not r:
            continue
        t = Table(f"{family} {r.get('target', '?'):g} / {r.get('intervals', '?')} intervals")
        if "error" in r:
            t.add("error", r["error"])
            tables.append(t)
            continue
        t.add("model load + trim, s", r["setup_s"])
        t.add("NLP build (OcpSolver), s", r["build_s"])
        for key, label in (("direct", "from first guess"), ("continuation", "continuation"),
                           ("warm", f"warm from {r['neighbour']:g}")):
            s = r[key]
            extra = f" {s['steps']}" if key == "continuation" else ""
            t.add(f"{label}{extra}: converged", str(s["success"]))
            t.add(f"{label}: T, s", s["T"], "{:.6f}")
            t.add(f"{label}: iterations", s["iterations"], "{:d}")
            t.add(f"{label}: solve time, s", s["solve_s"],
                  target=0.2 if (key == "warm" and family == "dive") else None, checks=checks)
            sh = s["shares"]
            t.add(f"{label}: solver time in evaluation / IPOPT itself",
                  f"{sh['eval_share']:.0%} / {sh['linalg_other_share']:.0%}"
                  if sh["eval_share"] is not None else None)
        t.add(f"neighbour {r['neighbour']:g} converged", str(r.get("neighbour_converged")))
        t.add("warm T - continuation T, s", r["warm"]["T_difference_vs_continuation"], "{:.2e}")
        if "replan" in r:
            s = r["replan"]
            t.add(f"re-plan {r['target']:g} -> {s['value']:g}: converged", str(s["success"]))
            t.add("re-plan: iterations", s["iterations"], "{:d}")
            t.add("re-plan: solve time, s", s["solve_s"], target=0.2, checks=checks)
        t.add("peak RSS of the case process, MB", r["peak_rss_mb"], "{:.0f}", target=500,
              checks=checks)
        tables.append(t)

    g = results.get("grid")
    if g:
        t = Table("grid scaling: 10 m dive, one step 5 -> 10 m from a resampled solution")
        base = next((x for x in g["grids"] if x.get("intervals") == 80 and "error" not in x),
                    None)
        for x in g["grids"]:
            if "error" in x:
                t.add("error", x["error"])
                continue
            n = x["intervals"]
            t.add(f"{n}: build, s", x["build_s"])
            t.add(f"{n}: iterations (converged {x['success']})", x["iterations"], "{:d}")
            t.add(f"{n}: ms / iteration", x["ms_per_iteration"], "{:.1f}")
            if base:
                ratio = x["ms_per_iteration"] / base["ms_per_iteration"]
                x["ratio_to_80"] = ratio
                t.add(f"{n}: time/iteration ratio to 80", ratio, "{:.2f}",
                      target=10.0 if n == 640 else None, better="at_most", checks=checks)
                its = x["iterations"] / max(1, base["iterations"])
                t.add(f"{n}: iterations ratio to 80 (comparable if ~1)", its, "{:.1f}")
            t.add(f"{n}: peak RSS, MB", x["peak_rss_mb"], "{:.0f}")
        tables.append(t)

    sw = results.get("sweeps")
    if sw:
        t = Table("shipped sweeps via the CLI (wall time, s)")
        for row in sw:
            for n, r in row["runs"].items():
                t.add(f"{row['sweep']}: {n} worker(s) (exit {r['rc']})", r["wall_s"], "{:.1f}")
            t.add(f"{row['sweep']}: speed-up", row["speedup"], "{:.2f}", target=1.7,
                  better="higher", checks=checks)
        tables.append(t)

    e = results.get("e2e")
    if e:
        t = Table("end to end: supercav dive --depth 50")
        t.add(f"wall time, median of {len(e['runs'])}, s", e["median_wall_s"], "{:.2f}",
              target=5.0, checks=checks)
        t.add("exit codes", ",".join(str(r["rc"]) for r in e["runs"]))
        t.add("peak RSS, MB", e["peak_rss_mb"], "{:.0f}", target=500, checks=checks)
        tables.append(t)

    rp = results.get("report")
    if rp:
        t = Table("end to end: supercav report --workers 2")
        if not rp.get("available"):
            t.add("skipped", rp["note"])
        else:
            t.add(f"wall time (exit {rp['rc']}), s", rp["wall_s"], "{:.1f}", target=60.0,
                  checks=checks)
        tables.append(t)

    for kind, label in (("opti", "baseline 1: plain casadi.Opti"),
                        ("rockit", "baseline 2: rockit")):
        b = results.get(kind)
        if not b:
            continue
        t = Table(f"{label}, dive family {b['supercav'].get('depths')}")
        sc, bl = b["supercav"], b[kind]
        if bl.get("available") is False or "error" in bl:
            t.add("not run", bl.get("reason") or bl.get("error"))
            tables.append(t)
            continue
        t.add(f"supercav: build + solves, s ({sc['iterations']} it)", sc["family_s"], "{:.2f}")
        t.add("supercav: run_family wall incl. verification, s", sc["run_family_wall_s"],
              "{:.2f}")
        t.add(f"{kind}: builds + solves, s ({bl['iterations']} it)", bl["family_s"], "{:.2f}")
        t.add(f"{kind}: all converged", str(bl["all_converged"]))
        t.add(f"supercav / {kind} time ratio", b.get("ratio_supercav_to_baseline"), "{:.3f}")
        t.add(f"speed-up over {kind}", b.get("speedup"), "{:.2f}",
              target=5.0 if kind == "opti" else None, better="higher", checks=checks)
        for a in b.get("T_agreement", []):
            t.add(f"T at {a['depth']:g} m: supercav / {kind}",
                  f"{a['T_supercav']:.6f} / {a['T_baseline']:.6f}")
            t.add(f"|T difference| at {a['depth']:g} m, s", abs(a["difference"]), "{:.1e}",
                  target=1e-4, checks=checks)
            t.add(f"objective difference at {a['depth']:g} m", a.get("objective_difference"),
                  "{:.1e}")
        tables.append(t)
    return tables


def report(results, meta):
    """Print every table and the summary of the targets; returns the checks."""
    checks = []
    for t in tabulate(results, checks):
        t.print()
    print(f"\n== targets ({'QUICK settings: not the figures of record' if meta['quick'] else 'full'})")
    for c in checks:
        print(f"  {c['result']:4}  {c['figure']}: {c['value']:.3g} (target {c['target']})")
    print(f"\ntotal {meta['total_s']:.0f} s; load average {meta['load_average_start'][0]:.1f} "
          f"-> {meta['load_average_end'][0]:.1f} on {meta['cpus']} CPUs")
    return checks


# ============================================================================ main
def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        name, kwargs, out = sys.argv[2], json.loads(sys.argv[3]), sys.argv[4]
        res = CHILDREN[name](**kwargs)
        Path(out).write_text(json.dumps(res, default=float))
        return
    parser = argparse.ArgumentParser(description="supercav benchmark suite")
    parser.add_argument("--quick", action="store_true",
                        help="reduced settings for a smoke test (a few minutes)")
    parser.add_argument("--only", help=f"comma-separated sections: {','.join(SECTIONS)}")
    parser.add_argument("--json", help="write every figure to this JSON file")
    parser.add_argument("--tables", metavar="JSON",
                        help="only print the tables of an earlier run's --json file")
    args = parser.parse_args()
    if args.tables:
        saved = json.loads(Path(args.tables).read_text())
        report(saved["results"], saved["meta"])
        return
    only = SECTIONS if not args.only else tuple(s.strip() for s in args.only.split(","))
    unknown = set(only) - set(SECTIONS)
    if unknown:
        parser.error(f"unknown section(s) {', '.join(sorted(unknown))}")
    meta = {"date_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "host": platform.node(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "load_average_start": os.getloadavg(), "quick": args.quick, "sections": list(only)}
    try:
        import casadi

        meta["casadi"] = casadi.__version__
    except ImportError:
        pass
    results, family_cache, start = {}, {}, now()
    with tempfile.TemporaryDirectory(prefix="supercav-bench-") as tmp:
        for sec in only:
            t0 = now()
            print(f"[{time.strftime('%H:%M:%S')}] {sec} ...", file=sys.stderr, flush=True)
            if sec in CASES:
                results[sec] = sec_case(sec, args.quick)
            elif sec == "grid":
                results[sec] = sec_grid(args.quick, tmp)
            elif sec == "sweeps":
                results[sec] = sec_sweeps(args.quick, tmp)
            elif sec == "e2e":
                results[sec] = sec_e2e(args.quick, tmp)
            elif sec == "report":
                results[sec] = sec_report(args.quick, tmp)
            elif sec in ("opti", "rockit"):
                results[sec] = sec_baseline(sec, args.quick, family_cache)
            print(f"[{time.strftime('%H:%M:%S')}] {sec} done in {now() - t0:.0f} s",
                  file=sys.stderr, flush=True)
    meta.update(total_s=now() - start, load_average_end=os.getloadavg())
    checks = report(results, meta)
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "results": results,
                                               "checks": checks}, indent=2, default=float))


if __name__ == "__main__":
    main()
