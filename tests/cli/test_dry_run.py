"""--dry-run: every input and the output are checked, the resolved configs and the NLPs'
sizes are printed, and nothing is solved (but a maneuver's trim) or written.

The sizes are checked against a count by hand of the shipped dive's decision vector (the
dive stays in the vertical plane, so the Radau transcription drops the 6 lateral states)."""

import json

import pytest
import yaml
from typer.testing import CliRunner

from helpers.cli import SolveStarted, forbid_solves, small_dive
from supercav_cli.cli import app

N_STATES, N_PLANE_STATES, N_CONTROLS = 13, 7, 5  # x z u w q q0 q2; thrust and four fins


def files_under(folder):
    return sorted(p.relative_to(folder) for p in folder.rglob("*"))


def invoke(args):
    res = CliRunner().invoke(app, args)
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    return res


def test_dive_dry_run_counts_the_decision_vector_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = invoke(["dive", "--depth", "12", "--nodes", "20", "--set", "continuation.intervals=30",
                  "--dry-run", "--json"])
    assert res.exit_code == 0, res.stderr
    assert files_under(tmp_path) == []
    doc = json.loads(res.stdout)
    assert doc["dry_run"] is True and doc["output"] == "outputs/dive.h5"
    assert doc["maneuver_config"]["dive"]["depth"] == 12
    assert doc["maneuver_config"]["grid"]["intervals"] == 20
    assert doc["config"]["vehicle"]["mass"] > 0
    step, target = doc["nlps"]
    assert step["role"] == "continuation step" and target["role"] == "target"
    # the paper's midpoint rule: one T, every state at 31 nodes, 30 constant control values
    assert step["intervals"] == 30
    assert step["variables"] == 1 + 31 * N_STATES + 30 * N_CONTROLS
    # Radau degree 3 on 20 intervals: T per interval, 3 points per interval plus the first,
    # the in-plane states only, linear controls at the 21 nodes
    assert target["intervals"] == 20
    assert target["variables"] == 20 + (3 * 20 + 1) * N_PLANE_STATES + 21 * N_CONTROLS
    assert 0 < target["constraints"] < target["jacobian_nonzeros"]
    assert target["hessian_nonzeros"] > 0


def test_dive_dry_run_text_names_the_sizes_and_the_resolved_configs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = invoke(["dive", "--depth", "12", "--nodes", "20", "--dry-run", "-o", "x.h5"])
    assert res.exit_code == 0, res.stderr
    assert "the output would be x.h5" in res.stdout
    assert f"{20 + 61 * N_PLANE_STATES + 21 * N_CONTROLS} variables" in res.stdout
    configs = res.stdout.split("# ---- maneuver config (resolved) ----")[1]
    assert yaml.safe_load(configs)["grid"]["intervals"] == 20
    assert files_under(tmp_path) == []


def test_dry_run_refuses_what_the_run_would_refuse(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)  # a refused input builds nothing, not even the trim
    (tmp_path / "taken.h5").write_bytes(b"a good result")
    res = invoke(["dive", "--depth", "12", "--dry-run", "-o", "taken.h5"])
    assert res.exit_code == 4 and "file exists" in res.stderr
    res = invoke(["dive", "--depth", "250", "--dry-run"])
    assert res.exit_code == 2 and "depth" in res.stderr


def test_trim_dry_run_solves_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    res = invoke(["trim", "--speed", "70", "--dry-run", "--json"])
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["config"]["trim"]["speed"] == 70
    # pitch, roll and every control; the six accelerations of level flight are zero
    assert doc["nlps"] == [{"role": "trim", "variables": 2 + N_CONTROLS, "constraints": 6}]
    assert files_under(tmp_path) == []


def test_forbid_solves_would_catch_a_trim(tmp_path, monkeypatch):
    """The guard above is real: the maneuver's dry run solves the trim, and it is caught."""
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    res = CliRunner().invoke(app, ["dive", "--depth", "12", "--dry-run"])
    assert isinstance(res.exception, SolveStarted)


@pytest.mark.parametrize("command", ["dive", "turn", "track", "climb", "trim", "sweep",
                                     "rerun", "fly", "report"])
def test_every_solving_command_has_dry_run(command):
    res = invoke([command, "--help"])
    assert "--dry-run" in res.stdout


def test_sweep_dry_run_lists_the_chains_and_sizes_the_first_case(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\n"
                                     "settings:\n  grid.intervals: 12\n"
                                     "chains: [[4.0, 8.0], [6.0]]\n")
    res = invoke(["sweep", "s.yaml", "--dry-run", "--json"])
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["input"] == "s.yaml" and doc["output"] == "outputs/s.h5"
    assert doc["chains"] == [[4.0, 8.0], [6.0]] and doc["cases"] == 3
    assert doc["parameter"] == {"name": "depth", "key": "dive.depth", "unit": "m"}
    assert doc["maneuver_config"]["dive"]["depth"] == 4.0  # the first case
    target = doc["nlps"][-1]
    assert target["variables"] == 12 + (3 * 12 + 1) * N_PLANE_STATES + 13 * N_CONTROLS
    assert [str(p) for p in files_under(tmp_path)] == ["s.yaml"]
    res = invoke(["sweep", "s.yaml", "--dry-run"])
    assert "# chain 0: 4, 8 m" in res.stdout and "# chain 1: 6 m" in res.stdout


def test_sweep_dry_run_refuses_a_bad_value_and_a_taken_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\nchains: [[4.0, 900.0]]\n")
    res = invoke(["sweep", "s.yaml", "--dry-run"])
    assert res.exit_code == 2 and "s.yaml:3" in res.stderr and "200" in res.stderr
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\nchains: [[4.0]]\n")
    (tmp_path / "taken.h5").write_bytes(b"a good result")
    res = invoke(["sweep", "s.yaml", "--dry-run", "-o", "taken.h5"])
    assert res.exit_code == 4 and "--resume" in res.stderr


@pytest.fixture(scope="module")
def small_plan(tmp_path_factory):
    return small_dive(tmp_path_factory.mktemp("dry"), "d.h5")


def test_rerun_dry_run_prints_the_stored_configs(small_plan, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = invoke(["rerun", str(small_plan), "-o", "r.h5", "--dry-run", "--json"])
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["input"] == str(small_plan) and doc["output"] == "r.h5"
    assert doc["maneuver_config"]["grid"]["intervals"] == 6
    assert doc["nlps"][-1]["variables"] == 6 + 19 * N_PLANE_STATES + 7 * N_CONTROLS
    assert files_under(tmp_path) == []


def test_fly_dry_run_flies_nothing(small_plan, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)  # no flight (an integrator), no NLP
    res = invoke(["fly", str(small_plan), "-s", "dispersed.yaml", "--runs", "7",
                  "--controller", "lqr", "--dry-run", "--json"])
    assert res.exit_code == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["runs"] == 7 and doc["controllers"] == ["lqr"]
    assert doc["plan"]["family"] == "dive" and doc["plan"]["depth"] == 3
    assert doc["scenario"]["parameters"]["fin_force_scale"]["normal"] == 1.0
    assert files_under(tmp_path) == []


def test_report_dry_run_lists_the_sweeps(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    res = invoke(["report", "-o", "rep", "--dry-run", "--no-physics"])
    assert res.exit_code == 0, res.stderr
    assert "dives: dive over depth, 6 cases in 2 chains" in res.stdout
    assert "# 5 sweeps" in res.stdout
    assert "the dive, turn and intercept flown 20 times in dispersed.yaml" in res.stdout
    assert files_under(tmp_path) == []
    # the fly section's scenario is checked before anything is solved, dry or not
    for extra in (["--dry-run"], []):
        res = invoke(["report", "-o", "rep", "--no-physics", "--fly-scenario", "nope.yaml",
                      *extra])
        assert res.exit_code == 2 and "nope.yaml: file not found" in res.stderr, res.stderr
        assert "Traceback" not in res.stderr
    assert files_under(tmp_path) == []
