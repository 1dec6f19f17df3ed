"""Reading a result file in Python: ``open_result(path)`` gives an xarray DataTree.

The files follow the netCDF-4 / CF conventions (conventions.py), so xarray reads them through
h5netcdf on their own coordinates: the states on ``time``, the controls on ``control_time``,
vectors on ``component``, a sweep's ``/summary`` on ``case`` and a fly file's figures on
``run``. The root attributes say what the file is (``kind``: trim, a family name, sweep or
fly) and hold the resolved configs as YAML text (``config``, ``maneuver_config``).
"""

from supercav_cli.errors import ConfigError


def open_result(path):
    """The supercav result file ``path`` (trim, maneuver, sweep or fly file) as an
    ``xarray.DataTree``, read into memory (the file is closed on return).

    ``tree.attrs`` are the root attributes (``kind``, ``converged``, ``verified``,
    ``config``, ...; docs/hdf5.md), ``tree["states"]`` the states of a maneuver on ``time``,
    ``tree["case_000/states"]`` those of a sweep's first case, ``tree["summary"]`` a sweep's
    table on ``case``. Raises ConfigError (one line) for a missing file or one that supercav
    did not write."""
    from supercav_cli.results.conventions import open_h5

    with open_h5(path) as h5:  # a missing, unreadable or non-HDF5 file: one line
        kind = h5.attrs.get("kind")
    if isinstance(kind, bytes):
        kind = kind.decode()
    if not isinstance(kind, str) or not kind:
        raise ConfigError(f"{path}: not a supercav result file (no /@kind attribute)")
    import xarray as xr

    with xr.open_datatree(path, engine="h5netcdf") as tree:
        return tree.load()
