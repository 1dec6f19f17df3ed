"""supercav: minimum-time maneuvers for supercavitating underwater vehicles.

The layers, from the bottom; each imports only those below it (``[tool.importlinter]`` in
pyproject.toml, docs/architecture.md). ``config`` is split around the families.
- ``errors``, ``interrupt``, ``registry``: the input/output errors, signal handling, plugin
  discovery (families, transcription schemes);
- ``model``: the 6-DOF vehicle physics, CasADi expressions (symbolic or numeric) of plain
  parameters;
- ``problem``: optimal control problems (trim, maneuvers) built from the model, grid-free;
- ``solve``, ``io``: transcription onto a grid, IPOPT, continuation, refinement, the flight of
  a plan; atomic output files and their locks;
- ``config.schema``, ``config.physics``, ``config.errors``, then ``config.scenario``: the
  pydantic schemas, the model parameters of a validated config, the fly scenario;
- ``families``: one module per maneuver family (config class, problem, end condition);
- ``config.loader``: YAML files read into validated configs (a maneuver file into its family's
  class), errors naming file, line and field;
- ``run``: the staged solve of a family (trim, continuation, target solve, refinement, flight
  check) and its fallbacks;
- ``api``, ``results``: the facade behind each command; the result files (layout, writing,
  reading);
- ``progress``: the words for what the library reports (it never prints);
- ``sweep``: sweep files, their chains on processes or a Dask cluster;
- ``fly``: stored plans flown in sampled worlds, open loop and with trackers (docs/fly.md);
- ``plot``, ``config.catalog``, ``config.json_schemas``: figures and the report; the shipped
  configs and their JSON Schemas;
- ``cli``: the Typer commands; ``__main__``: the console script.
"""

__version__ = "0.1.0"

from supercav_cli.results.reader import open_result  # noqa: E402,F401  (a file as a DataTree)
