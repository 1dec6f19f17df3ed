"""Issue 14's figures: the shipped dive 50 m, turn 90 deg and intercept 90 deg with (a) the
paper's cavity (sigma fixed, quasi-steady), (b) the delayed cavity (configs/delayed.yaml),
(c) the delayed cavity with sigma from depth and speed and a ventilated cavity
(configs/ventilated-delayed.yaml), and the ventilated cavity alone; the turn with (c) without
its +-10 m depth band; the dive and turn that let the afterbody plane
(configs/maneuvers/planing/).
For every case: converged and verified, duration, the minimum transom clearance with the
cavity the plan was solved with ("own": quasi-steady, or the delayed one of (b) and (c)) and
with the delayed cavity by the exact closest-point evaluation (model/memory.py), peak planing
force, flown position error, peak ventilation, cost per iteration and total solve time.

    python benchmarks/cavity_physics.py [--json FILE]

Takes ~10-20 min on one core (the planing turn alone ~3 min). The delayed clearance is the
closest-point evaluation of model/memory.py on every plan, independent of the NLP's rows.
"""

import argparse
import json
import sys
import time


from supercav_cli import api
from supercav_cli.config.loader import package_config
from supercav_cli import results

CASES = [("dive", 50.0, {}), ("turn", 90.0, {}), ("track", 90.0, {})]
# the (c) intercept flies only with the p part of the ph refinement (degrees up to 6): with
# the shipped split-only refinement its plans flew 1.1 m off (the roll-in's stiff roll between
# the collocation points) and the third split mesh did not converge; as in
# configs/sweeps/ventilated-delayed-tracking.yaml
P_REFINED = {("track", "(c) delayed + ventilated"): {"mesh.max_degree": (6, "p refinement")}}


def measure(config, family, value, overrides, label, maneuver=None):
    cfg, model = api.load_model(config)
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver(family, maneuver, overrides=overrides or None, cfg=cfg)
    t0 = time.perf_counter()
    try:
        (run,) = api.run_family(cfg, model, mcfg, src, [value], trim_result=tr)
    except api.ManeuverNotConverged as exc:  # reported as such, with its best iterate
        run = exc.run
    wall = time.perf_counter() - t0
    sol = run.solution
    summary, _ = results.maneuver_summary(model, run)  # the outputs with the model's cavity
    v = summary["verification"]
    row = {
        "case": f"{family} {value:g}", "model": label, "converged": bool(run.converged),
        "verified": bool(run.verified), "duration_s": float(sol.t_final),
        "min_clearance_own_mm": 1e3 * summary["min_transom_clearance_m"],
        "min_clearance_delayed_mm": 1e3 * summary["min_transom_clearance_delayed_m"],
        "peak_planing_force_N": summary["peak_planing_force_N"],
        "flown_position_error_m": v["max_position_error"],
        "iterations_total": int(run.iterations_total),
        "solve_time_s": float(run.solve_time), "wall_time_s": wall,
        "ms_per_iteration": 1e3 * float(run.solve_time) / max(int(run.iterations_total), 1),
    }
    if "peak_ventilation_m3_s" in summary:
        row["peak_ventilation_m3_s"] = summary["peak_ventilation_m3_s"]
        row["sigma_min"], row["sigma_max"] = summary["sigma_range"]
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="also write the rows to this file")
    ap.add_argument("--only", nargs="*", help="run only the models whose label has one of "
                    "these strings, e.g. --only '(a)' '(b)'")
    ap.add_argument("--families", nargs="*", help="run only these families (dive turn track)")
    args = ap.parse_args(argv)
    models = [(None, "(a) paper"), (str(package_config("delayed.yaml")), "(b) delayed"),
              (str(package_config("ventilated-delayed.yaml")), "(c) delayed + ventilated"),
              (str(package_config("ventilated.yaml")), "ventilated, quasi-steady")]
    rows = []
    runs = [(config, family, value, {**ov, **P_REFINED.get((family, label), {})}, label, None)
            for family, value, ov in CASES for config, label in models]
    # without the band the quasi-steady continuation needs 15 deg steps: the shipped 30 deg
    # step from 10 to 40 deg started that NLP far from feasibility and IPOPT regularized its
    # Hessian by 1e6-1e12 for most of 208 iterations (1.5 s each, the 300 s limit); with 15
    # deg steps the chain reaches 90 deg in 23 s and the delayed turn converges and flies
    runs.append((models[2][0], "turn", 90.0, {"path": ([], "no depth band"),
                                              "continuation.step": (15.0, "15 deg steps")},
                 "(c), no depth band", None))
    for family, value in (("dive", 50.0), ("turn", 90.0)):  # the afterbody may plane
        runs.append((None, family, value, {}, "paper, planing allowed",
                     package_config(f"maneuvers/planing/{family}.yaml")))
    for config, family, value, ov, label, maneuver in runs:
        if args.only and not any(o in label for o in args.only):
            continue
        if args.families and family not in args.families:
            continue
        rows.append(measure(config, family, value, ov, label, maneuver))
        print(rows[-1], file=sys.stderr, flush=True)
    cols = ["case", "model", "converged", "verified", "duration_s",
            "min_clearance_own_mm", "min_clearance_delayed_mm", "peak_planing_force_N",
            "flown_position_error_m",
            "peak_ventilation_m3_s", "iterations_total",
            "ms_per_iteration", "solve_time_s"]
    print("| " + " | ".join(cols) + " |")
    print("|" + "---|" * len(cols))
    for r in rows:
        cells = [r.get(c, "") for c in cols]
        print("| " + " | ".join(f"{c:.4g}" if isinstance(c, float) else str(c)
                                for c in cells) + " |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
