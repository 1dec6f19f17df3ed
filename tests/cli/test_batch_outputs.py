"""What a batch script relies on (issue 29): --json prints one JSON object on every outcome,
refused input too; a result held by a bound of its final time says so in the summary, the
JSON, the file and its exit code (6); the exit codes are listed in `supercav --help`."""

import json

import h5py
import pytest
from typer.testing import CliRunner

from supercav_cli.cli import EXIT_CODES, app

from helpers.cli import maneuver_file

SMALL = {"grid.intervals": 6, "continuation.intervals": 10, "compiled_code.enabled": False}


@pytest.mark.parametrize("args", [
    ["dive", "--depth", "250", "--json", "-q"],
    ["trim", "--speed", "10", "--json"],
    ["fly", "nosuch.h5", "--json"],
    ["verify", "nosuch.h5", "--json"],
    ["sweep", "nosuch.yaml", "--json"],
])
def test_json_on_refused_input_is_one_object_with_the_exit_code(tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    out = json.loads(res.stdout)  # the whole stdout is one JSON object
    assert out["exit_code"] == 2 and out["error"], out
    assert out["command"] == args[0] and out["output"] is None
    assert res.stderr.strip().splitlines()[-1].endswith(out["error"])


def test_a_final_time_held_at_its_bound_is_flagged_with_exit_code_6(tmp_path):
    m = maneuver_file(tmp_path, "m.yaml", **SMALL)
    res = CliRunner().invoke(app, ["dive", "--depth", "0.01", "-m", str(m), "-o",
                                   str(tmp_path / "d.h5"), "--json"])
    assert res.exit_code == 6, res.output
    summary = json.loads(res.stdout)
    assert summary["final_time_at_bound"] == "min" and summary["verified"]
    assert summary["duration_s"] == pytest.approx(0.2)  # the shipped final_time.min
    assert "not a minimum-time result" in res.stderr
    with h5py.File(tmp_path / "d.h5") as h5:  # written as usual, flagged
        assert h5.attrs["final_time_at_bound"] == "min" and h5.attrs["verified"]


def test_a_minimum_time_result_and_a_fixed_final_time_are_not_flagged(tmp_path):
    m = maneuver_file(tmp_path, "m.yaml", **SMALL)
    res = CliRunner().invoke(app, ["dive", "--depth", "3", "-m", str(m), "-o",
                                   str(tmp_path / "a.h5"), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["final_time_at_bound"] is None
    fixed = maneuver_file(tmp_path, "f.yaml", **SMALL,
                          **{"final_time": {"min": 1.5, "max": 1.5, "guess": 1.5}})
    res = CliRunner().invoke(app, ["dive", "--depth", "3", "-m", str(fixed), "-o",
                                   str(tmp_path / "f.h5"), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["duration_s"] == pytest.approx(1.5) and summary["final_time_at_bound"] is None


def test_the_exit_codes_are_listed_in_the_help():
    res = CliRunner().invoke(app, ["--help"], terminal_width=200)
    assert res.exit_code == 0
    text = " ".join(res.stdout.split())
    for code, _ in EXIT_CODES:
        assert f" {code} " in text, code
    assert "not a minimum-time result" in text


@pytest.mark.slow  # a small dive, its verify, rerun and fly, a two-case sweep, a trim
def test_one_key_scheme_across_commands(tmp_path, monkeypatch):
    """Every --json object starts with command, exit_code, (input,) output; the flight check
    is the same object in a maneuver's summary and in verify; a sweep names its parameter."""
    monkeypatch.chdir(tmp_path)
    m = maneuver_file(tmp_path, "m.yaml", **SMALL)
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\nmaneuver: m.yaml\n"
                                     "chains: [[2.0, 3.0]]\n")

    def run(*args, code=0):
        res = CliRunner().invoke(app, [*map(str, args), "--json"])
        assert res.exit_code == code, res.output
        doc = json.loads(res.stdout)
        assert list(doc)[:2] == ["command", "exit_code"] and doc["command"] == args[0]
        assert doc["exit_code"] == code and "output" in doc
        return doc

    trim = run("trim", "-o", "t.h5")
    assert trim["output"] == "t.h5" and "input" not in trim
    dive = run("dive", "--depth", "3", "-m", m, "-o", "d.h5")
    assert dive["output"] == "d.h5" and "input" not in dive
    check = run("verify", "d.h5")
    assert check["input"] == "d.h5" and check["output"] is None
    flight = {k: v for k, v in check.items() if k not in ("command", "exit_code", "input",
                                                          "output")}
    assert set(flight) == set(dive["verification"]) and flight["failures"] == []
    assert dive["verification"]["failures"] == []
    again = run("rerun", "d.h5", "-o", "r.h5")
    assert again["input"] == "d.h5" and again["output"] == "r.h5"
    sweep = run("sweep", "s.yaml", "-o", "s.h5")
    assert sweep["input"] == "s.yaml" and sweep["output"] == "s.h5"
    assert sweep["family"] == "dive"
    assert sweep["parameter"] == {"name": "depth", "key": "dive.depth", "unit": "m"}
    assert all("failures" not in row for row in sweep["cases"].values())
    fly = run("fly", "d.h5", "--runs", "1", "-o", "f.h5")
    assert fly["input"] == "d.h5" and fly["output"] == "f.h5"
