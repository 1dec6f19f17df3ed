"""`--set KEY=VALUE` on the maneuver commands: a maneuver-file value by its dotted key, checked
like the file itself (the loader's errors, named by the option), stored in the output as part of
the maneuver config that was solved."""

import h5py
import pytest
import yaml
from typer.testing import CliRunner

from supercav_cli.cli import app

from helpers.cli import run_cli


def cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def error_line(res):
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0].startswith("supercav: error: ") and "Traceback" not in res.output
    return lines[0]


@pytest.mark.parametrize("item, words", [
    ("mesh.max_degre=6", ["--set mesh.max_degre", "unknown key 'max_degre'",
                          "did you mean 'max_degree'"]),
    ("mesh.max_degree=abc", ["--set mesh.max_degree", "valid integer", "'abc'"]),
    ("mesh.max_degree=[1", ["--set mesh.max_degree", "not YAML"]),
    ("max_degree", ["--set max_degree", "expected KEY=VALUE"]),
    ("=6", ["expected KEY=VALUE"]),
    ("grid.intervals=30", ["--set grid.intervals", "also set by --nodes"]),
    ("mesh.max_degree=2", ["--set mesh.max_degree"]),  # below min_degree 3: the file's rule
])
def test_bad_set_is_one_line_naming_the_key(tmp_path, item, words):
    res = cli("dive", "--depth", 5, "--nodes", 20, "--set", item, "-o", tmp_path / "d.h5")
    line = error_line(res)
    for w in words:
        assert w in line, line
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.slow  # a solve in a subprocess
def test_set_values_are_solved_and_stored(tmp_path):
    out = tmp_path / "d.h5"
    res = run_cli(["dive", "--depth", 5, "--nodes", 20, "--set", "compiled_code.enabled=false",
                   "--set", "verification.position=0.06", "--set", "continuation.first_step=5",
                   "-o", out, "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    with h5py.File(out) as h5:
        stored = yaml.safe_load(h5.attrs["maneuver_config"])
        assert h5.attrs["converged"] and h5.attrs["verified"]
        assert "--set verification.position=0.06" in h5.attrs["command_line"]
    assert stored["compiled_code"]["enabled"] is False  # YAML's false, not the text
    assert stored["verification"]["position"] == 0.06
    assert stored["grid"]["intervals"] == 20
