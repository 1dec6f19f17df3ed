"""supercav speed figures (issue 28) on this machine, each against its target.

Run:  python benchmarks/speed.py [--runs 5] [--only e2e,trim,radau,grid,replan] [--json FILE]

- ``e2e``: `supercav dive --depth 50` end to end (process start to exit, a fresh temporary
  folder, warm compiled-code cache after one untimed run), median of ``--runs``;
- ``trim``: `supercav trim` end to end, the same way;
- ``radau``: the Radau solve of the 50 m dive from its midpoint continuation, in one process:
  the NLP is built (api.FamilySolver, continuation 0 -> 50 m with ``solve_at``, the Radau
  solver on the maneuver's mesh with ``solver_on``), then re-solved ``--runs`` times from the
  continuation's solution; median wall time of ``solver.solve``;
- ``grid``: IPOPT's time per iteration of that Radau solve on uniform meshes of 80, 160, 320
  and 640 intervals (from the same continuation solution); target: linear in the intervals
  or better (time per iteration per interval at 640 <= at 80);
- ``replan``: re-plans of the 50 m dive from perturbed states along the plan, every 0.1 s,
  each from the previous one (solve/replan.Replanner on 10 and 20 intervals, as the fly
  command's replan controller), median solve time against the 30 ms target.

Every command and every library measurement runs in its own fresh process (``--child``), as
in suite.py, whose helpers this uses. The header gives the CPU model and the 1-minute load
average before and after: on the shared 2-core machine figures move by 10-40 % with what
else runs (benchmarks/README.md).
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import suite  # noqa: E402  (the house helpers: run_cmd, supercav_cmd, loadavg, machine_info)

SECTIONS = ("e2e", "trim", "radau", "grid", "replan")
GRID = (80, 160, 320, 640)
DEPTH = 50.0
TARGETS = {"e2e_s": 1.5, "trim_s": 0.6, "radau_s": 0.15, "grid_ratio": 1.0}


# ============================================================================ children
def _dive_continuation():
    """(FamilySolver, maneuver config, continuation solution at DEPTH, value reached): the 50
    m dive's NLPs built and its midpoint continuation solved as the CLI does, staged for the
    final solve."""
    from supercav_cli import api
    from supercav_cli.solve.continuation import continuation

    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("dive")
    fam = api.FamilySolver(model, tr, mcfg, src)
    c = mcfg.continuation
    m50, _, reached = continuation(fam.solve_at, DEPTH, 0.0, c.first_step, c.step, c.min_step)
    fam._stage(final=True)
    return fam, mcfg, m50, reached


def m_radau(runs):
    """The 50 m dive: continuation as the CLI does it, then ``runs`` Radau solves of the built
    NLP from the continuation's solution (the first solve, which also builds nothing more,
    is timed like the others)."""
    fam, mcfg, m50, reached = _dive_continuation()
    solver = fam.solver_on(fam.next_mesh)
    walls, sols = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        sol = solver.solve(m50.trajectory)
        walls.append(time.perf_counter() - t0)
        sols.append(sol)
    sol = sols[-1]
    return {"walls_s": walls, "median_s": statistics.median(walls), "reached": reached,
            "success": all(s.success for s in sols), "iterations": int(sol.nlp.iterations),
            "ipopt_s": float(sol.nlp.wall_time), "T": float(sol.t_final),
            "intervals": int(sol.mesh.n)}


def m_grid(intervals):
    """IPOPT's time per iteration of the 50 m Radau dive on uniform meshes, each from the
    continuation's solution."""
    from supercav_cli import api

    fam, mcfg, m50, _ = _dive_continuation()
    rows = []
    for n in intervals:
        mesh = api.grid_mesh(mcfg.grid, mcfg.transcription, intervals=n)
        t0 = time.perf_counter()
        solver = fam.solver_on(mesh)
        build = time.perf_counter() - t0
        sol = solver.solve(m50.trajectory)
        it = int(sol.nlp.iterations)
        rows.append({"intervals": n, "build_s": build, "iterations": it,
                     "ipopt_s": float(sol.nlp.wall_time), "success": bool(sol.success),
                     "ms_per_iteration": 1e3 * sol.nlp.wall_time / max(it, 1),
                     "T": float(sol.t_final)})
    return {"rows": rows}




def run_child(name, **kwargs):
    """``name`` in a fresh interpreter; its dict (or an error) plus its wall time."""
    t0 = time.perf_counter()
    with tempfile.NamedTemporaryFile("r", suffix=".json") as out:
        proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", name,
                               json.dumps(kwargs), out.name],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                              check=False)
        text = Path(out.name).read_text()
    res = json.loads(text) if text.strip() else {
        "error": f"exit {proc.returncode}: {' '.join(proc.stderr.strip().splitlines()[-1:])}"}
    res["process_wall_s"] = time.perf_counter() - t0
    return res


# ============================================================================ sections
def _median_cmd(args, runs, tmp, name):
    """Median wall time of ``supercav ARGS -o TMP/NAME_i.h5 --overwrite``, after one untimed
    run (which fills the compiled-code cache if it is empty)."""
    def one(i):
        folder = Path(tmp) / f"{name}_{i}"
        folder.mkdir()
        return suite.run_cmd(suite.supercav_cmd() + args + ["-o", str(folder / f"{name}.h5"),
                                                            "--overwrite", "-q"], cwd=folder)

    one("warmup")
    res = [one(i) for i in range(runs)]
    walls = [r["wall_s"] for r in res]
    return {"walls_s": walls, "median_s": statistics.median(walls),
            "rc": sorted({r["rc"] for r in res}), "peak_rss_mb": max(r["peak_rss_mb"] for r in res),
            "stderr_tail": res[-1]["stderr_tail"]}


REPLAN_INTERVALS = (10, 20)
REPLAN_TARGET_S = 0.030  # the dive; the intercept's: 0.150


def m_replan(runs, intervals):
    """Re-plans of the shipped 50 m dive (solve/replan.Replanner, the NLP built once on
    ``intervals`` intervals): every 0.1 s along the plan from its state with w raised by
    0.05 m/s and q by 0.01 rad/s, each from the previous re-plan (as the replan controller
    does), ``runs`` passes; the solve times and iterations."""
    import numpy as np

    from supercav_cli import api
    from supercav_cli.config.scenario import Scenario
    from supercav_cli.fly.study import Plan, build_replanner

    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("dive", cfg=cfg)
    run = api.run_maneuver(cfg, model, mcfg, src, trim_result=tr)
    plan = Plan(run.solution.trajectory, cfg, mcfg, model)
    sc = Scenario.model_validate({"replan": {"intervals": intervals}})
    replanner = build_replanner(plan, sc)
    walls, iterations, ok = [], [], []
    for _ in range(runs):
        replanner.reset()
        for t in np.arange(0.1, plan.t_final - 0.3, 0.1):
            y, u = plan.reference(t)
            y = y.copy()
            y[2] += 0.05
            y[4] += 0.01
            r = replanner.solve(y, t, u)
            walls.append(r.wall_time)
            iterations.append(r.iterations)
            ok.append(r.success)
    return {"intervals": intervals, "walls_s": walls, "median_s": statistics.median(walls),
            "iterations_median": statistics.median(iterations),
            "converged": sum(ok), "solves": len(ok)}


def replan_figures(runs=1):
    """(label, measured, target, ok) rows of the dive's re-plans on each mesh size."""
    rows = []
    for n in REPLAN_INTERVALS:
        r = run_child("m_replan", runs=runs, intervals=n)
        if "error" in r:
            rows.append((f"re-plan of the 50 m dive, {n} intervals", r["error"], "", "-"))
            continue
        rows.append((f"re-plan of the 50 m dive, {n} intervals (median of {r['solves']})",
                     f"{1e3 * r['median_s']:.0f} ms ({r['iterations_median']:.0f} it median, "
                     f"{r['converged']} of {r['solves']} converged)",
                     f"<= {1e3 * REPLAN_TARGET_S:.0f} ms",
                     "PASS" if r["median_s"] <= REPLAN_TARGET_S else "MISS"))
    return rows


CHILDREN = {"m_radau": m_radau, "m_grid": m_grid, "m_replan": m_replan}


def sec_e2e(runs, tmp):
    return _median_cmd(["dive", "--depth", f"{DEPTH:g}"], runs, tmp, "dive")


def sec_trim(runs, tmp):
    return _median_cmd(["trim"], runs, tmp, "trim")


def sec_radau(runs, tmp):
    return run_child("m_radau", runs=runs)


def sec_grid(runs, tmp):
    return run_child("m_grid", intervals=list(GRID))


def sec_replan(runs, tmp):
    return {"rows": replan_figures(max(1, runs // 5))}


RUNNERS = {"e2e": sec_e2e, "trim": sec_trim, "radau": sec_radau, "grid": sec_grid,
           "replan": sec_replan}


# ============================================================================ report
def rows_of(results):
    """(figure, measured, target, PASS/MISS/-) rows of whatever was measured."""
    out = []

    def add(label, value, target=None, ok=None):
        verdict = "-" if ok is None else ("PASS" if ok else "MISS")
        out.append((label, value, "" if target is None else target, verdict))

    for key, label, target in (("e2e", f"supercav dive --depth {DEPTH:g}, end to end",
                                "e2e_s"), ("trim", "supercav trim, end to end", "trim_s")):
        r = results.get(key)
        if r is None:
            continue
        if "error" in r:
            add(label, r["error"])
            continue
        walls = ", ".join(f"{w:.2f}" for w in r["walls_s"])
        add(f"{label} (median of {len(r['walls_s'])})",
            f"{r['median_s']:.2f} s ({walls}; exit {r['rc']}, {r['peak_rss_mb']:.0f} MB)",
            f"<= {TARGETS[target]} s", r["median_s"] <= TARGETS[target] and r["rc"] == [0])
    r = results.get("radau")
    if r is not None:
        if "error" in r:
            add("Radau re-solve of the 50 m dive", r["error"])
        else:
            add(f"Radau re-solve of the 50 m dive from its continuation (median of "
                f"{len(r['walls_s'])}, {r['intervals']} intervals)",
                f"{r['median_s']:.3f} s (min {min(r['walls_s']):.3f}; {r['iterations']} it, "
                f"T = {r['T']:.4f} s)", f"<= {TARGETS['radau_s']} s",
                r["median_s"] <= TARGETS["radau_s"] and r["success"])
    r = results.get("grid")
    if r is not None:
        if "error" in r:
            add("time per IPOPT iteration against intervals", r["error"])
        else:
            rows = r["rows"]
            for row in rows:
                add(f"  {row['intervals']} intervals",
                    f"{row['ms_per_iteration']:.1f} ms/it ({row['iterations']} it, "
                    f"{'converged' if row['success'] else 'NOT converged'}, build "
                    f"{row['build_s']:.2f} s)")
            first, last = rows[0], rows[-1]
            ratio = (last["ms_per_iteration"] / last["intervals"]) / (
                first["ms_per_iteration"] / first["intervals"])
            add(f"ms/it per interval, {last['intervals']} vs {first['intervals']} intervals",
                f"{ratio:.2f}", f"<= {TARGETS['grid_ratio']} (linear or better)",
                ratio <= TARGETS["grid_ratio"])
    r = results.get("replan")
    if r is not None:
        for label, value, target, verdict in r["rows"]:
            out.append((label, value, target, verdict))
    return out


def print_report(results, meta):
    print(f"machine: {meta.get('cpu_model', '?')}, {meta.get('cpus')} CPUs, "
          f"{meta.get('platform')}; Python {meta.get('python')}, CasADi {meta.get('casadi')}")
    print(f"code: {meta.get('supercav_cli')} ({meta.get('git', '?')})")
    print(f"load average (1 min): {meta['load_average_start'][0]:.2f} before, "
          f"{meta['load_average_end'][0]:.2f} after")
    rows = rows_of(results)
    width = max(len(r[0]) for r in rows) if rows else 10
    print(f"{'figure':<{width}}  {'measured':<60}  {'target':<26}  verdict")
    for label, value, target, verdict in rows:
        print(f"{label:<{width}}  {value:<60}  {target:<26}  {verdict}")


def main():
    if sys.argv[1:2] == ["--child"]:  # speed.py --child NAME KWARGS_JSON OUT_FILE
        name, kwargs, out = sys.argv[2:5]
        Path(out).write_text(json.dumps(CHILDREN[name](**json.loads(kwargs))))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="runs per median (default 5)")
    ap.add_argument("--only", default=",".join(SECTIONS),
                    help=f"sections, comma separated (default: all of {','.join(SECTIONS)})")
    ap.add_argument("--json", help="write every figure and the machine to this file")
    args = ap.parse_args()
    sections = [s for s in SECTIONS if s in args.only.split(",")]
    meta = suite.machine_info(False, sections)
    # which code runs: asked from a neutral folder (the probe of machine_info runs in the
    # current one, whose own supercav_cli would shadow a PYTHONPATH snapshot)
    with tempfile.TemporaryDirectory() as neutral:
        probe = subprocess.run([sys.executable, "-c", "import supercav_cli; "
                                "print(supercav_cli.__file__)"], capture_output=True,
                               text=True, check=False, cwd=neutral)
    meta["supercav_cli"] = probe.stdout.strip() or "import failed"
    results = {}
    with tempfile.TemporaryDirectory(prefix="supercav-speed-") as tmp:
        for sec in sections:
            results[sec] = RUNNERS[sec](args.runs, tmp)
    meta["load_average_end"] = suite.loadavg()
    print_report(results, meta)
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "results": results}, indent=1))


if __name__ == "__main__":
    main()
