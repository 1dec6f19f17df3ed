"""The name of a result file: it ends in .h5, and its folder exists or is the default
outputs/ (made when missing). A misspelt folder is refused before any work (exit 4) instead
of silently growing a tree of folders; a name that is not .h5 is invalid input (exit 2)."""

import pytest
from typer.testing import CliRunner

from helpers.cli import forbid_solves
from supercav_cli.cli import app

COMMANDS = {
    "trim": ["trim"],
    "dive": ["dive", "--depth", "10"],
    "sweep": ["sweep", "dives.yaml"],
}


def files_under(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.fixture
def refusing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)  # refused before any work

    def invoke(args):
        res = CliRunner().invoke(app, args)
        assert res.exception is None or isinstance(res.exception, SystemExit), \
            repr(res.exception)
        assert files_under(tmp_path) == []
        return res
    return invoke


@pytest.mark.parametrize("command", COMMANDS)
def test_a_missing_folder_is_refused_with_a_hint(command, refusing):
    res = refusing([*COMMANDS[command], "-o", "nosuch/dir/x.h5"])
    assert res.exit_code == 4, res.stderr
    assert ("nosuch/dir/x.h5: the folder nosuch/dir does not exist (only outputs/ is made "
            "when missing); create it first (mkdir -p nosuch/dir)") in res.stderr


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("name", ["x.hdf", "x", "x.h5.txt", "outputs/x.H5x"])
def test_a_name_that_is_not_h5_is_refused(command, name, refusing):
    res = refusing([*COMMANDS[command], "-o", name, "--json"])
    assert res.exit_code == 2, res.stderr
    assert f"--output: {name}: not an HDF5 file name (allowed: a name ending in .h5" \
        in res.stderr
    assert '"exit_code": 2' in res.stdout


def test_the_default_folder_and_an_existing_one_are_accepted(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine").mkdir()
    for out in ("outputs/t.h5", "mine/t.h5", "t.h5", "./outputs/u.h5"):
        res = CliRunner().invoke(app, ["trim", "-q", "-o", out])
        assert res.exit_code == 0, (out, res.stderr)
        assert (tmp_path / out).is_file()
