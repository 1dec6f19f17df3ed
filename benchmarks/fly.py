"""supercav fly figures (issue 27): dispersion studies of stored plans, each controller's
success rate with its 95 % Wilson interval, mean / worst miss, worst clearance, wall time per
run, and for ``replan`` the achieved re-planning rate and the share of late solves.

Run:  python benchmarks/fly.py PLAN.h5 [PLAN.h5 ...] [--scenario dispersed.yaml]
                               [--runs 200] [--workers 2] [--controller lqr ...]
                               [--replan-runs 10] [--json FILE]

Make the plans first (e.g. `supercav track --angle 90 -o track90.h5`; a plan with actuator
margin: `supercav dive --depth 50 --set actuators.thrust.max=30000 ...`, docs/fly.md). The
header gives the CPU model and the 1-minute load average before and after.

Targets (issue 27, the 2-core machine): LQR puts >= 99 % of the intercepts inside the target
sphere under dispersed.yaml; replan runs at >= 10 Hz with real solve times; 200 intercept
runs with lqr take <= 180 s on 2 workers.
"""

import argparse
import json
import os
import sys
import time
from pathlib import Path

import yaml

from supercav_cli.config.loader import load_scenario
from supercav_cli.fly.study import load_plan, run_study, summary

sys.path.insert(0, str(Path(__file__).resolve().parent))
import suite  # noqa: E402  (the house helpers: machine_info)

TARGETS = {"lqr_intercept_success": 0.99, "replan_rate_hz": 10.0, "lqr_intercept_200_s": 180.0}


def study(plan_path, scenario_yaml, controllers, runs, workers):
    start = time.perf_counter()
    results = run_study(plan_path, scenario_yaml, controllers, runs, seed=0, workers=workers)
    wall = time.perf_counter() - start
    return {c: {**summary(rs), "wall_s": wall, "wall_per_run_s": wall / runs,
                "controllers_in_study": len(controllers)} for c, rs in results.items()}


def row(plan, name, s):
    text = (f"{plan:<22s} {name:<10s} {s['successes']:4d}/{s['runs']:<4d} "
            f"{100 * s['success_rate']:6.1f} % [{100 * s['wilson_low']:5.1f}, "
            f"{100 * s['wilson_high']:5.1f}]  miss mean {s['mean_miss']:8.3g} worst "
            f"{s['worst_miss']:8.3g} {s['end_unit']:<3s}  clearance {1000 * s['worst_clearance']:7.1f} mm"
            f"  {s['wall_per_run_s']:6.2f} s/run ({s['controllers_in_study']} ctrl)")
    if "replan_rate_hz" in s:
        text += (f"\n{'':<33s}re-planning {s['replan_rate_hz']:.2f} Hz, solves median "
                 f"{1000 * s['solve_time_median']:.0f} ms, late {100 * s['late_share']:.0f} %,"
                 f" failed {100 * s['failed_share']:.0f} %")
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plans", nargs="+")
    ap.add_argument("--scenario", default="dispersed.yaml")
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--controller", action="append", default=None)
    ap.add_argument("--replan-runs", type=int, default=0, help="runs of the replan controller")
    ap.add_argument("--json")
    args = ap.parse_args()
    sc, path = load_scenario(args.scenario)
    scenario_yaml = yaml.safe_dump(sc.model_dump(mode="json"), sort_keys=False)
    controllers = args.controller or ["open-loop", "lqr"]
    meta = {"cpu": suite.machine_info(False, ("fly",)).get("cpu_model", "unknown"),
            "cpus": os.cpu_count(), "load_start": os.getloadavg()[0],
            "scenario": str(path), "runs": args.runs, "workers": args.workers}
    print(f"# {meta['cpu']} ({meta['cpus']} cores), load {meta['load_start']:.2f}; "
          f"{path.name}, {args.runs} runs, {args.workers} workers")
    out = {}
    for plan_path in args.plans:
        plan = load_plan(plan_path)
        name = Path(plan_path).stem
        out[name] = study(plan_path, scenario_yaml, controllers, args.runs, args.workers)
        if args.replan_runs:
            out[name].update(study(plan_path, scenario_yaml, ["replan"], args.replan_runs,
                                   args.workers))
        for c, s in out[name].items():
            print(row(f"{name} ({plan.mcfg.family})", c, s), flush=True)
    meta["load_end"] = os.getloadavg()[0]
    print(f"# load at the end {meta['load_end']:.2f}; targets: {TARGETS}")
    if args.json:
        Path(args.json).write_text(json.dumps({"meta": meta, "studies": out}, indent=2))


if __name__ == "__main__":
    main()
