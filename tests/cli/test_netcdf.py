"""The result files follow the netCDF-4 / CF conventions (results/conventions.py): xarray
reads every group of a maneuver and of a sweep file on labelled dimensions (no phony
dimensions, no broken dimension links after a sweep copies its cases), with units."""

import warnings

import h5py
import numpy as np
import pytest
import xarray as xr

from helpers.cli import maneuver_file, run_cli

pytestmark = pytest.mark.slow  # solves a maneuver and a sweep through the CLI


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("netcdf")
    m = maneuver_file(d, "m.yaml", **{"grid.intervals": 10, "continuation.intervals": 20,
                                      "compiled_code.enabled": False})
    assert run_cli(["dive", "--depth", 4, "-m", m, "-o", "d.h5", "-q"], d).returncode == 0
    assert run_cli(["trim", "-o", "t.h5", "-q"], d).returncode == 0
    (d / "s.yaml").write_text("family: dive\nparameter: depth\nmaneuver: m.yaml\n"
                              "chains: [[2.0, 4.0], [3.0]]\n")
    res = run_cli(["sweep", "s.yaml", "-o", "s.h5", "-q", "--workers", 2], d)
    assert res.returncode == 0, res.stderr
    return d


def open_tree(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a phony dimension would warn
        return xr.open_datatree(path, engine="h5netcdf")


def own(tree, path):
    """A group's own variables and coordinates (a datatree node also sees its parents')."""
    return tree[path].to_dataset(inherit=False)


def test_maneuver_groups_are_on_their_time_axes(files):
    tree = open_tree(files / "d.h5")
    states = own(tree, "states")
    assert set(states.dims) == {"time"} and states["u"].attrs["units"] == "m/s"
    with h5py.File(files / "d.h5") as h5:
        alone = xr.open_dataset(files / "d.h5", engine="h5netcdf", group="states")
        np.testing.assert_array_equal(alone["time"].values, h5["time"][()])
        np.testing.assert_array_equal(alone["z"].values, h5["states/z"][()])
        assert h5["states/z"].attrs["long_name"].startswith("inertial position")
    controls = own(tree, "controls")
    assert set(controls.dims) == {"control_time"} and controls["thrust"].attrs["units"] == "N"
    assert controls.sizes["control_time"] == 11  # linear controls: one value per node
    forces = own(tree, "forces")
    assert list(forces["component"].values) == ["b1", "b2", "b3"]
    assert forces["gravity"].dims == ("time", "component")
    cont = own(tree, "continuation_solution/states")
    assert set(cont.dims) == {"continuation_time"} and cont.sizes["continuation_time"] == 21
    solver = own(tree, "solver")
    assert solver["continuation"].dims == ("continuation_row", "continuation_column")
    assert solver["continuation_column"].values[0] == "depth"
    assert solver["mesh_degrees"].dims == ("interval",)


def test_trim_and_sweep_files_read_whole(files):
    assert set(own(open_tree(files / "t.h5"), "controls").dims) == {"control_time"}
    tree = open_tree(files / "s.h5")
    summary = own(tree, "summary")
    assert list(summary["case"].values) == ["case_000", "case_001", "case_002"]
    assert summary["converged"].dtype == bool and bool(summary["verified"].all())
    assert summary["iterations_total"].dtype == np.int64
    np.testing.assert_array_equal(summary["value"].values, [2.0, 4.0, 3.0])
    assert summary["value"].attrs["units"] == "m"
    # each case's groups are linked to the case's own axes, not to the part files
    for name in ("case_000", "case_001", "case_002"):
        assert set(own(tree, f"{name}/states").dims) == {"time"}
    with h5py.File(files / "s.h5") as h5:
        for name in ("case_000", "case_002"):
            scale = h5[f"{name}/states/z"].dims[0][0]
            assert scale.file.filename == h5.filename and scale.name == f"/{name}/states/time"
