"""Sweeps: a maneuver family solved as chains of cases, the way the paper's figures were made.

A sweep file (config.py) names a family, the number that varies and its values grouped in
chains. Inside a chain each solution seeds the next (continuation); chains are independent
and run in parallel on local processes or on a Dask cluster (runner.py); every finished case
is stored at once and the output file is always readable (store.py).
"""

from supercav_cli.sweep.config import SweepFile, check_sweep, load_sweep  # noqa: F401
from supercav_cli.sweep.runner import (new_pool, run_chain, run_sweep,  # noqa: F401
                                       saved_state, terminate_pool)
from supercav_cli.results.sweep import read_cases, stored_sweep  # noqa: F401
