"""Reading a result file in Python: ``open_result(path)`` gives an xarray DataTree.

The files follow the netCDF-4 / CF conventions (io/hdf5.py), so xarray reads them through
h5netcdf on their own coordinates: the states on ``time``, the controls on ``control_time``,
vectors on ``component``, a sweep's ``/summary`` on ``case`` and a fly file's figures on
``run``. The root attributes say what the file is (``kind``: trim, a family name, sweep or
fly) and hold the resolved configs as YAML text (``config``, ``maneuver_config``).
"""

from pathlib import Path

from supercav_cli.errors import ConfigError

# what /@kind may be besides a family name
OTHER_KINDS = ("trim", "sweep", "fly")


def open_result(path):
    """The supercav result file ``path`` (trim, maneuver, sweep or fly file) as an
    ``xarray.DataTree``, read into memory (the file is closed on return).

    ``tree.attrs`` are the root attributes (``kind``, ``converged``, ``verified``,
    ``config``, ...; docs/hdf5.md), ``tree["states"]`` the states of a maneuver on ``time``,
    ``tree["case_000/states"]`` those of a sweep's first case, ``tree["summary"]`` a sweep's
    table on ``case``. Raises ConfigError (one line) for a missing file or one that supercav
    did not write."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: file not found" if not path.exists() else
                          f"{path}: not a file")
    try:
        with h5py.File(path, "r") as h5:
            kind = h5.attrs.get("kind")
    except OSError:
        raise ConfigError(f"{path}: not an HDF5 file (allowed: a file written by "
                          f"supercav)") from None
    if isinstance(kind, bytes):
        kind = kind.decode()
    if not isinstance(kind, str) or not kind:
        raise ConfigError(f"{path}: not a supercav result file (no /@kind attribute)")
    try:
        import xarray as xr
    except ImportError:  # pragma: no cover - xarray is a dependency
        raise ConfigError("open_result needs xarray and h5netcdf (pip install xarray "
                          "h5netcdf)") from None
    with xr.open_datatree(path, engine="h5netcdf") as tree:
        return tree.load()
