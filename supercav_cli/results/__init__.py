"""Result files: the one owner of their layout (docs/hdf5.md), writing and reading them.
No other package imports h5py (an import-linter contract in pyproject.toml).

- ``conventions``: the netCDF-4 / CF conventions every file is written with (dimension
  scales, units and long_name, provenance), the atomic HDF5 file and ``open_h5``.
- ``maneuver``: trim and maneuver files: summaries, writing, reading a stored plan back,
  flying it again (verify), the stored configs (rerun).
- ``sweep``: sweep files: the part file of each finished case, merged into one output with
  its ``/summary`` table.
- ``fly``: fly files, the runs of a `supercav fly` study.
- ``plot_data``: any result file as plain numpy dicts for the figures and the report.
- ``reader``: ``open_result``, a result file as an xarray DataTree (``supercav_cli.open_result``).

The trim and maneuver functions are also reached as ``results.NAME`` (``results.write_trim``,
``results.verify_file``), loaded on first use so that ``import supercav_cli`` (for
``open_result``) imports neither CasADi nor pydantic.
"""


SUBMODULES = ("conventions", "maneuver", "sweep", "fly", "plot_data", "reader")


def __getattr__(name):
    """``results.NAME``: a name of maneuver.py (or ``open_result``), imported on first use."""
    if name == "open_result":
        from supercav_cli.results.reader import open_result

        return open_result
    import importlib

    if not name.startswith("__") and name not in SUBMODULES:  # not the import machinery's
        try:  # probes for a dunder or a submodule not imported yet: no CasADi for them
            return getattr(importlib.import_module(f"{__name__}.maneuver"), name)
        except AttributeError:
            pass
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
