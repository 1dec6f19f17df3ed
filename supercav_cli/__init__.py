"""supercav: minimum-time maneuvers for supercavitating underwater vehicles.

Layers (each folder one of them):
- ``model``: the 6-DOF vehicle physics, pure functions of CasADi (symbolic or numeric) arrays;
- ``problem``: optimal control problems (trim, maneuvers) built from the model, grid-free;
- ``solve``: transcription onto a grid, IPOPT, continuation, re-simulation;
- ``io``: HDF5 results; ``config``: YAML loading and validation; ``cli``: the Typer commands;
- ``fly``: stored plans flown in sampled worlds, open loop and with trackers (docs/fly.md).
"""

__version__ = "0.1.0"

from supercav_cli.results.reader import open_result  # noqa: E402,F401  (a file as a DataTree)
