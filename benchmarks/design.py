"""Issue 32's figures: `supercav design` on a design file (default: the shipped example).

Prints every variable's baseline and optimal value (and which sit on a bound), each leg's
duration before and after, the trim thrust before and after, iterations, evaluations and the
wall time against its target; then the cost of one evaluation of the optimum warm (the
optimizer's route: every leg re-solved from the last design's plans) against cold (every leg
from scratch, as a single maneuver is), which is what the warm route saves over the naive
outer loop that solves every maneuver from scratch at every design step.

    python benchmarks/design.py                      # the shipped example.yaml
    python benchmarks/design.py my-design.yaml --json out.json
    python benchmarks/design.py --workers 2          # the legs side by side
"""

import argparse
import json
import os
import platform
import sys
import time

import numpy as np

TARGET_EXAMPLE_S = 300.0  # the issue: "a shipped example design file that runs ... a few minutes at most"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("design", nargs="?", default="example.yaml")
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--workers", type=int, default=1, help="processes for the legs")
    args = ap.parse_args(argv)

    from supercav_cli.design import run as design_run
    from supercav_cli.design.summary import lines, summary

    began = time.perf_counter()
    mission, path = design_run.load_mission(args.design, args.workers)
    design_run.check_bounds(mission)
    result = design_run.solve(mission, path)
    total = time.perf_counter() - began
    print("\n".join(lines(result, mission)))

    best = result.optimum
    start = time.perf_counter()
    warm = mission.evaluate(best.values, start=best)
    warm_s = time.perf_counter() - start
    start = time.perf_counter()
    cold = mission.evaluate(best.values)
    cold_s = time.perf_counter() - start
    print(f"\none evaluation of the optimum: warm {warm_s:.1f} s (J = {warm.objective:.6f} s), "
          f"cold {cold_s:.1f} s (J = {cold.objective:.6f} s): the naive outer loop would "
          f"cost {cold_s / warm_s:.1f}x per evaluation")
    verdict = "PASS" if total <= TARGET_EXAMPLE_S else "MISS"
    print(f"design end to end: {total:.0f} s (target <= {TARGET_EXAMPLE_S:.0f} s) {verdict}; "
          f"machine {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.2f}, {args.workers} worker(s)")
    if args.json:
        doc = {"design": str(path), "total_s": total, "target_s": TARGET_EXAMPLE_S,
               "warm_evaluation_s": warm_s, "cold_evaluation_s": cold_s,
               "warm_objective": warm.objective, "cold_objective": cold.objective,
               "summary": summary(result, mission)}
        with open(args.json, "w") as f:
            json.dump(doc, f, indent=2, default=lambda v: v.tolist()
                      if isinstance(v, np.ndarray) else float(v))
    return 0


if __name__ == "__main__":
    sys.exit(main())
