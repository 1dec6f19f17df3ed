"""supercav_cli.open_result: a result file as an xarray DataTree on the file's own
coordinates, the same numbers h5py reads; anything else refused in one line."""

import re

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import supercav_cli
from supercav_cli.cli import app
from supercav_cli.errors import ConfigError


@pytest.fixture(scope="module")
def trim_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("reader") / "trim.h5"
    res = CliRunner().invoke(app, ["trim", "-q", "-o", str(path)])
    assert res.exit_code == 0, res.output
    return path


def test_a_trim_file_reads_on_its_coordinates(trim_file):
    tree = supercav_cli.open_result(trim_file)
    assert tree.attrs["kind"] == "trim"
    controls = tree["controls"].to_dataset(inherit=False)
    assert set(controls.dims) == {"control_time"}
    assert controls["thrust"].attrs["units"] == "N"
    with h5py.File(trim_file) as h5:
        np.testing.assert_array_equal(controls["thrust"].values, h5["controls/thrust"][()])
        np.testing.assert_array_equal(tree["states"]["u"].values, h5["states/u"][()])


def test_the_file_is_closed_on_return(trim_file, tmp_path):
    tree = supercav_cli.open_result(trim_file)
    moved = tmp_path / "moved.h5"
    trim_file.rename(moved)  # read into memory: the tree does not need the file any more
    try:
        assert float(tree["controls"]["thrust"].values[0]) > 0
        with h5py.File(moved, "r+"):  # no open handle holds it
            pass
    finally:
        moved.rename(trim_file)


@pytest.mark.parametrize("make,needle", [
    (lambda p: None, "file not found"),
    (lambda p: p.mkdir(), "is a folder"),
    (lambda p: p.write_text("plain text"), "not a readable HDF5 file"),
    (lambda p: h5py.File(p, "w").close(), "not a supercav result file (no /@kind attribute)"),
])
def test_anything_else_is_refused_in_one_line(tmp_path, make, needle):
    path = tmp_path / "x.h5"
    make(path)
    with pytest.raises(ConfigError, match=re.escape(needle)) as info:
        supercav_cli.open_result(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)
