"""The netCDF-4 / CF conventions every result file is written with (layout: docs/hdf5.md).

The files follow the netCDF-4 / CF conventions in plain h5py, so that other tools read them:
every group with per-point data holds its own ``time`` dimension scale (the state points;
``/controls/control_time`` is the controls' own axis, ``continuation_time`` that of the
continuation's solution), vectors have a ``component`` scale (the body axes b1, b2, b3), and
every dataset has ``units`` and ``long_name``. With xarray,
``xr.open_dataset(f, engine="h5netcdf", group="states")`` gives the states on their ``time``
coordinate and ``xr.open_datatree(f, engine="h5netcdf")`` the whole file.

Files are written through io/files.py (atomic, umask, never replacing a good file) and read
through ``open_h5`` (a missing or foreign file is one line, exit code 2).
"""

import datetime
import getpass
import os
import platform
import socket
from contextlib import contextmanager
from pathlib import Path

import h5py
import numpy as np

from supercav_cli import __version__
from supercav_cli.errors import ConfigError
from supercav_cli.io.files import atomic_output
from supercav_cli.model.states import OUTPUTS, STATE, control_unit

COMPONENTS = ("b1", "b2", "b3")


@contextmanager
def atomic_h5(path, overwrite=False):
    """An HDF5 file for ``path``, published only when complete (io/files.atomic_output)."""
    with atomic_output(path, overwrite) as fobj:
        with h5py.File(fobj, "w") as h5:
            yield h5


def write_dataset(group, name, data, units, long_name=None, dims=("time",), scales=None):
    """A float dataset with its ``units`` and ``long_name``, attached to the scales ``dims``
    of ``group`` that exist (one per axis, in order). ``scales``: those scale datasets
    already at hand (``_scales``), so that a group of many datasets looks them up once
    (an h5py lookup by name costs about as much as writing a small dataset's attribute)."""
    ds = group.create_dataset(name, data=np.asarray(data, float))
    ds.attrs["units"] = units
    if long_name:
        ds.attrs["long_name"] = long_name
    if scales is None:
        scales = _scales(group, dims)
    for k, scale in enumerate(scales[:ds.ndim]):
        if scale is not None:
            ds.dims[k].attach_scale(scale)
    return ds


def _scales(group, dims):
    """The datasets of ``group`` named ``dims`` (None where there is none)."""
    return [group[dim] if dim in group else None for dim in dims]


def time_scale(group, time, name="time", long_name="time since the start of the maneuver"):
    """A dimension scale ``name`` in ``group`` (the axis its datasets are attached to)."""
    ds = group.create_dataset(name, data=np.asarray(time, float))
    ds.attrs["units"] = "s"
    ds.attrs["long_name"] = long_name
    ds.attrs["axis"] = "T"
    ds.make_scale(name)
    return ds


def _components(group):
    """The ``component`` scale of a group of body-axis vectors (returned)."""
    ds = group.create_dataset("component", data=np.array(COMPONENTS, dtype=object),
                              dtype=h5py.string_dtype())
    ds.attrs["long_name"] = "body axis: b1 towards the nose, b2, b3 up in level flight"
    ds.attrs["units"] = "1"
    ds.make_scale("component")
    return ds


def write_states(group, model, states, time, dim="time"):
    """/states of a group on its own copy of the time axis ``dim``. A nested group names its
    axis differently from its ancestors' when it has other points (netCDF groups see their
    parents' dimensions: /continuation_solution uses ``continuation_time``)."""
    g = group.create_group("states")
    scales = [time_scale(g, time, name=dim)]
    for i, name in enumerate(model.state_names):
        state = STATE.quantities[i]
        write_dataset(g, name, states[:, i], state.unit, state.description, scales=scales)
    return g


CONTROL_MEANING = {"thrust": "thrust along b1",
                   "ventilation": "ventilation gas flow at cavity pressure"}


def write_plan(h5, model, time, states, controls, control_time=None, layout=None,
               dim="time"):
    """/time, /states and /controls of a group; the controls act from ``control_time`` as
    ``layout`` says (/controls@layout, its own axis /controls/control_time)."""
    time_scale(h5, time, name=dim)
    write_states(h5, model, states, time, dim)
    g = h5.create_group("controls")
    if layout is not None:
        g.attrs["layout"] = layout
    scales = [time_scale(g, time if control_time is None else control_time,
                         name="control_time", long_name="time from which each control "
                         "value acts")]
    for i, name in enumerate(model.control_names):
        write_dataset(g, name, controls[:, i], control_unit(name), CONTROL_MEANING.get(
            name, f"{name} angle"), scales=scales)


def write_trajectory(h5, model, time, states, controls, derived, extra_outputs=None,
                     control_time=None, layout=None):
    """Fill a group (file root or a sweep case) with the common trajectory layout."""
    write_plan(h5, model, time, states, controls, control_time, layout)
    for kind, units in (("forces", "N"), ("moments", "N m")):
        g = h5.create_group(kind)
        scales = [time_scale(g, time), _components(g)]
        g.attrs["frame"] = "body components" + ("" if kind == "forces" else ", about the CG")
        for name, arr in derived[kind].items():
            what = "force" if kind == "forces" else "moment about the CG"
            write_dataset(g, name, arr, units, f"{name} {what}, body components",
                          scales=scales)
    g = h5.create_group("outputs")
    scales = [time_scale(g, time)]
    for name, arr in derived["outputs"].items():
        unit, long_name = OUTPUTS.get(name, ("1", name.replace("_", " ")))
        write_dataset(g, name, arr, unit, long_name, scales=scales)
    for name, (arr, units) in (extra_outputs or {}).items():
        write_dataset(g, name, arr, units, name.replace("_", " "), scales=scales)


def write_mesh(group, mesh):
    """The mesh a maneuver was solved on: normalized interval boundaries and degrees."""
    ds = group.create_dataset("mesh_nodes", data=np.asarray(mesh.nodes, float))
    ds.attrs.update(units="1", long_name="mesh interval boundaries, normalized time t / T")
    ds.make_scale("mesh_nodes")
    index_scale(group, "interval", mesh.n, "mesh interval number")
    ds = group.create_dataset("mesh_degrees", data=np.asarray(mesh.degrees, np.int64))
    ds.attrs.update(units="1", long_name="collocation points per interval (1 for the "
                                         "one-step schemes)")
    ds.dims[0].attach_scale(group["interval"])


def index_scale(group, name, n, long_name):
    """A dimension scale 0 .. n-1 (rows of a table, intervals of a mesh)."""
    ds = group.create_dataset(name, data=np.arange(n, dtype=np.int64))
    ds.attrs.update(units="1", long_name=long_name)
    ds.make_scale(name)
    return ds


def write_table(group, name, rows, columns, units, long_name):
    """A small table (one row per step) as a 2-D dataset on a row dimension ``name``_row and a
    labelled column dimension ``name``_column (the column names as a string coordinate)."""
    rows = np.asarray(rows, float).reshape(-1, len(columns))
    row = index_scale(group, f"{name}_row", rows.shape[0], f"{long_name}: row")
    col = group.create_dataset(f"{name}_column", data=np.array(columns, dtype=object),
                               dtype=h5py.string_dtype())
    col.attrs.update(units="1", long_name=f"{long_name}: column")
    col.attrs["column_units"] = ", ".join(units)
    col.make_scale(f"{name}_column")
    ds = group.create_dataset(name, data=rows)
    ds.attrs.update(long_name=long_name, columns=", ".join(columns), units=", ".join(units))
    ds.dims[0].attach_scale(row)
    ds.dims[1].attach_scale(col)
    return ds


def ipopt_version():
    """IPOPT's version, from the library CasADi ships (libipopt.so.X.Y.Z)."""
    import casadi

    folder = Path(casadi.__file__).parent
    for path in sorted(folder.glob("libipopt*")):
        parts = path.name.replace(".dylib", "").split(".")
        digits = [p for p in parts if p.isdigit()]
        if len(digits) == 3:
            return ".".join(digits)
    return "unknown"


def provenance():
    """Where, when and with what a file was written."""
    import casadi

    try:
        user = getpass.getuser()
    except Exception:  # no user name in some containers
        user = ""
    return {"created_utc": datetime.datetime.now(datetime.timezone.utc)
            .isoformat(timespec="seconds"),
            "host": socket.gethostname(), "user": user, "working_folder": os.getcwd(),
            "platform": platform.platform(), "python_version": platform.python_version(),
            "supercav_version": __version__, "casadi_version": casadi.__version__,
            "ipopt_version": ipopt_version(), "numpy_version": np.__version__,
            "h5py_version": h5py.__version__}


def write_root_attrs(h5, kind, command_line, config_yaml, status, converged, extra=None):
    """The root attributes every file has: provenance, ``kind``, the command line, the model
    config (YAML), the solver status and ``converged``; ``extra`` after them."""
    h5.attrs.update(provenance())
    h5.attrs["kind"] = kind
    h5.attrs["command_line"] = command_line
    h5.attrs["config"] = config_yaml
    h5.attrs["solver_status"] = status
    h5.attrs["converged"] = bool(converged)
    h5.attrs["Conventions"] = "CF-1.8"
    for key, value in (extra or {}).items():
        h5.attrs[key] = value


def write_attrs(group, values):
    """Every item of ``values`` as an attribute of ``group``, in order."""
    for key, value in values.items():
        group.attrs[key] = value


def write_columns(group, names, columns, dim="case"):
    """A table as one dataset per column on the dimension ``dim`` (a scale of the row
    names): {column: (values, units, long_name)}; booleans stay booleans."""
    ds = group.create_dataset(dim, data=np.array(names, dtype=object),
                              dtype=h5py.string_dtype())
    ds.attrs["long_name"] = f"{dim} group name"
    ds.attrs["units"] = "1"
    ds.make_scale(dim)
    for name, (values, units, long_name) in columns.items():
        values = np.asarray(values)
        col = group.create_dataset(name, data=values if values.dtype.kind in "biu" else
                                   values.astype(float))
        col.attrs.update(units=units, long_name=long_name)
        col.dims[0].attach_scale(ds)


def copy_group(src, dst, name):
    """Copy the group ``src`` into ``dst`` as ``name``, with its dimension scales attached to
    the copies (h5py's copy keeps a dataset's links to its axes pointing into the source
    file, on which netCDF readers fail; a sweep copies every case this way)."""
    src.file.copy(src, dst, name=name)
    out = dst[name]
    _attach_scales(src, out)
    return out


def copy_members(src, dst):
    """Copy every member of the group ``src`` into the group ``dst`` (e.g. a sweep's case
    into the root of a file of its own), the dimension scales attached as copy_group does."""
    for key in src:
        src.file.copy(src[key], dst, name=key)
    _attach_scales(src, dst)


def _attach_scales(source, target):
    """Attach the copies in ``target`` to the copied scales beside them, as their sources
    in ``source`` are attached."""
    for key, item in source.items():
        if isinstance(item, h5py.Group):
            _attach_scales(item, target[key])
        elif item.is_scale and "REFERENCE_LIST" in target[key].attrs:
            del target[key].attrs["REFERENCE_LIST"]
    for key, item in source.items():
        if isinstance(item, h5py.Dataset) and not item.is_scale:
            axes = [list(item.dims[k].keys()) for k in range(item.ndim)]
            copy = target[key]
            if "DIMENSION_LIST" in copy.attrs:
                del copy.attrs["DIMENSION_LIST"]
            for k, names in enumerate(axes):
                if names and names[0] in target:
                    copy.dims[k].attach_scale(target[names[0]])


def open_h5(path):
    """A result file opened for reading with h5py; ConfigError (exit 2) when it is missing, a
    folder, not a regular file or not HDF5."""
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{path}: is a folder, expected a supercav HDF5 file")
    if path.exists() and not path.is_file():
        raise ConfigError(f"{path}: is not a regular file (allowed: a supercav HDF5 file)")
    try:
        return h5py.File(path, "r")
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except OSError:
        raise ConfigError(f"{path}: not a readable HDF5 file") from None
