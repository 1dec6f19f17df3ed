"""Wall time of each shipped sweep, serially and with 2 local workers (issue 4 figures).

A thin wrapper around the sweep section of benchmarks/suite.py (`suite.py --only sweeps`):
each run is `supercav sweep FILE --workers N --quiet` as a subprocess, outputs in a temporary
folder. For the per-case tables run `supercav sweep NAME` itself.

Run: python benchmarks/sweeps.py [NAME ...] [--workers 1 2] [--json FILE]
"""

import argparse
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import suite  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("names", nargs="*", default=suite.SWEEPS)
    parser.add_argument("--workers", nargs="*", type=int, default=[1, 2])
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        rows = suite.sec_sweeps(False, tmp, args.names, tuple(args.workers))
    for row in rows:
        line = ", ".join(f"{n} worker(s) {r['wall_s']:.1f} s (exit {r['rc']})"
                         for n, r in row["runs"].items())
        print(f"{row['sweep']}: {line}; speed-up {row['speedup']:.2f}x")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
