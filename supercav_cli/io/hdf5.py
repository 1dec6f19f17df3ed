"""HDF5 result files: the schema every command writes (documented in docs/hdf5.md).

Files are written to a temporary file next to the target and moved into place only when
complete, so an interrupted run never leaves a half-written file, and an existing file is
never replaced unless the caller asks for it.
"""

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np

from supercav_cli import __version__
from supercav_cli.model.vehicle import OUTPUT_UNITS, STATE_UNITS


class OutputError(Exception):
    """The output file cannot be written (exists, or the folder is not writable)."""


def control_units(name):
    return "N" if name == "thrust" else "rad"


def check_writable(path, overwrite):
    """Fail early, before any solving, if ``path`` would be refused at the end."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise OutputError(f"{path}: file exists; pass --overwrite to replace it or choose "
                          f"another -o")
    if path.is_dir():
        raise OutputError(f"{path}: is a folder, expected a file name")


@contextmanager
def atomic_h5(path, overwrite=False):
    """Open a temporary HDF5 file; on success move it to ``path`` (refusing to replace an
    existing file unless ``overwrite``); on any failure remove it."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as h5:
            yield h5
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        if overwrite:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)  # atomic and fails if path exists: no race between runs
            except FileExistsError:
                raise OutputError(f"{path}: file exists; pass --overwrite to replace it") from None
            except OSError:  # no hard links on this file system: check, then rename
                if path.exists():
                    raise OutputError(f"{path}: file exists; pass --overwrite to replace "
                                      f"it") from None
                os.replace(tmp, path)
            if os.path.exists(tmp):
                os.unlink(tmp)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _dataset(group, name, data, units):
    ds = group.create_dataset(name, data=np.asarray(data, float))
    ds.attrs["units"] = units
    return ds


def write_trajectory(h5, model, time, states, controls, derived, extra_outputs=None):
    """Fill a group (file root or a sweep case) with the common trajectory layout."""
    _dataset(h5, "time", time, "s")
    g = h5.create_group("states")
    for i, name in enumerate(model.state_names):
        _dataset(g, name, states[:, i], STATE_UNITS[i])
    g = h5.create_group("controls")
    for i, name in enumerate(model.control_names):
        _dataset(g, name, controls[:, i], control_units(name))
    for kind, units in (("forces", "N"), ("moments", "N m")):
        g = h5.create_group(kind)
        g.attrs["frame"] = "body components" + ("" if kind == "forces" else ", about the CG")
        for name, arr in derived[kind].items():
            _dataset(g, name, arr, units)
    g = h5.create_group("outputs")
    for name, arr in derived["outputs"].items():
        _dataset(g, name, arr, OUTPUT_UNITS.get(name, "1"))
    for name, (arr, units) in (extra_outputs or {}).items():
        _dataset(g, name, arr, units)


def write_trajectory_states(group, model, states):
    g = group.create_group("states")
    for i, name in enumerate(model.state_names):
        _dataset(g, name, states[:, i], STATE_UNITS[i])


def write_root_attrs(h5, kind, command_line, config_yaml, status, converged, extra=None):
    h5.attrs["supercav_version"] = __version__
    h5.attrs["kind"] = kind
    h5.attrs["command_line"] = command_line
    h5.attrs["config"] = config_yaml
    h5.attrs["solver_status"] = status
    h5.attrs["converged"] = bool(converged)
    for key, value in (extra or {}).items():
        h5.attrs[key] = value


def write_attrs(group, values):
    for key, value in values.items():
        group.attrs[key] = value
