"""Print the dive table of the paper's family (5..50 m), free and fixed thrust.

Columns: depth, duration, IPOPT iterations (all continuation steps / final step), solve time,
worst re-simulated position error. Run: python benchmarks/dive_family.py [--json FILE]
"""

import argparse
import json
import time

from supercav_cli import api

DEPTHS = [5.0, 10.0, 20.0, 30.0, 40.0, 50.0]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--json", help="also write the rows to this JSON file")
    args = parser.parse_args()
    start = time.perf_counter()
    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("dive")
    t_max = mcfg.actuators["thrust"].si()[1]
    rows = []
    for label, m in (("free", mcfg), ("fixed 0.5 Tmax", mcfg.model_copy(
            update={"fixed_controls": {"thrust": 0.5 * t_max}}))):
        t0 = time.perf_counter()
        runs = api.run_family(cfg, model, m, src, DEPTHS, trim_result=tr)
        print(f"\n{label} thrust (family wall time {time.perf_counter() - t0:.1f} s, NLP build "
              f"{runs[0].build_time:.1f} s)")
        print(f"{'depth m':>8} {'T s':>8} {'iter':>6} {'final':>6} {'solve s':>8} "
              f"{'pos err m':>10} {'vel err':>8} {'att deg':>8}")
        for r in runs:
            it = sum(s.iterations for s in r.stages)
            solve = sum(s.wall_time for s in r.stages)
            v = r.verification
            print(f"{r.target:8.0f} {r.solution.t_final:8.4f} {it:6d} {r.solution.nlp.iterations:6d} "
                  f"{solve:8.2f} {v.max_position_error:10.4f} {v.max_velocity_error:8.4f} "
                  f"{v.max_attitude_error_deg:8.4f}")
            rows.append({"thrust": label, "depth": r.target, "duration": r.solution.t_final,
                         "iterations": it, "solve_time": solve, **v.as_dict()})
    print(f"\ntotal {time.perf_counter() - start:.1f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()
