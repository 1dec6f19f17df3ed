"""Wall time of each shipped sweep, serially and with 2 local workers (issue 4 figures).

Run: python benchmarks/sweeps.py [NAME ...] [--workers 1 2] [--json FILE]
Outputs go to a temporary folder; the summary tables of the serial runs are printed.
"""

import argparse
import json
import tempfile
import time
from pathlib import Path

from supercav_cli.config.loader import package_config
from supercav_cli.sweep import run_sweep

SHIPPED = ["dives", "dives-fixed-thrust", "dive-alpha", "turns", "tracking"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("names", nargs="*", default=SHIPPED)
    parser.add_argument("--workers", nargs="*", type=int, default=[1, 2])
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args()
    figures = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.names:
            path = package_config(f"sweeps/{name}.yaml")
            walls = {}
            for n in args.workers:
                start = time.perf_counter()
                rows, _ = run_sweep(path, Path(tmp) / f"{name}-{n}.h5", workers=n)
                walls[n] = time.perf_counter() - start
                ok = all(r["converged"] for r in rows.values())
                if n == args.workers[0]:
                    print(f"\n{name}: {len(rows)} cases, all converged: {ok}")
                    for case, r in rows.items():
                        print(f"  {case} {r['value']:8g}  T {r['duration_s']:8.4f} s  "
                              f"{r['iterations_total']:5d} it  {r['solve_time_s']:7.2f} s  "
                              f"verification {r['max_position_error_m']:.4f} m")
            line = ", ".join(f"{n} worker(s) {w:.1f} s" for n, w in walls.items())
            speedup = walls[args.workers[0]] / walls[args.workers[-1]]
            print(f"{name}: {line}; speed-up {speedup:.2f}x")
            figures.append({"sweep": name, "wall_times": walls, "speedup": speedup})
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
