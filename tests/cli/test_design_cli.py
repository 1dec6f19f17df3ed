"""`supercav design` end to end on a small mission (a 3 m dive on 6 intervals, interpreted
code): the result file's layout, the optimal config beside it, the figures of the design
file, and the refusal of an input before anything is solved."""

import json

import numpy as np
import pytest
from helpers.cli import forbid_solves, invoke, maneuver_file


def small_design(folder, iterations=3):
    maneuver_file(folder, "small.yaml", **{"grid.intervals": 6, "continuation.intervals": 10,
                                           "compiled_code.enabled": False, "dive.depth": 3.0})
    path = folder / "small-design.yaml"
    path.write_text(
        "variables:\n"
        "  - {key: vehicle.fins.span, min: 0.22, max: 0.28, scale: 0.01}\n"
        "  - {key: vehicle.actuators.thrust.max, min: 33000.0, max: 33000.0}\n"
        "mission:\n"
        "  - {maneuver: small.yaml, name: shallow}\n"
        "constraints: {min_cruise_margin: 0.2}\n"
        f"optimizer: {{max_iterations: {iterations}, tolerance: 1.0e-6}}\n"
        "monte_carlo: {scenario: dispersed.yaml, runs: 3, controller: lqr}\n")
    return path


@pytest.fixture(scope="module")
def design_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("design")
    path = small_design(folder)
    res = invoke(["design", path, "-o", folder / "d.h5", "--json"], folder)
    return folder, res


def test_the_design_command_writes_the_result_and_the_optimal_config(design_run):
    from supercav_cli.config.loader import load_model_config
    from supercav_cli.results.conventions import open_h5

    folder, res = design_run
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert [v["key"] for v in doc["variables"]] == ["vehicle.fins.span",
                                                    "vehicle.actuators.thrust.max"]
    span, thrust = doc["variables"]
    assert 0.22 <= span["optimal"] <= 0.28 and thrust["optimal"] == 33000.0
    assert thrust["gradient"] == 0.0  # a held variable has no gradient
    assert doc["legs"][0]["name"] == "shallow" and doc["legs"][0]["verified"]
    cfg = load_model_config(folder / "d.config.yaml")
    assert cfg.vehicle.fins.span == pytest.approx(span["optimal"], rel=1e-9)
    with open_h5(folder / "d.h5") as h5:
        assert h5.attrs["kind"] == "design" and h5.attrs["verified"]
        assert h5.attrs["objective_optimal"] <= h5.attrs["objective_baseline"] + 1e-9
        assert np.allclose(h5["design/variables/optimal"][()],
                           [span["optimal"], thrust["optimal"]])
        assert list(h5["design/legs/leg"].asstr()[()]) == ["shallow"]
        assert h5["design/constraints/limit"][0] == 0.2
        assert h5["design/history"].shape[1] == 4  # iteration, objective, two values
        for which in ("baseline", "optimal"):
            g = h5[f"{which}/shallow"]
            assert g.attrs["verified"] and "time" in g and "controls" in g
            assert g["verification"].attrs["failures"] == ""
        assert h5["optimal/shallow/solver"].attrs["final_time"] == pytest.approx(
            doc["legs"][0]["duration_optimal_s"])
        mc = h5["design/monte_carlo"]
        assert mc.attrs["runs"] == 3 and mc.attrs["controller"] == "lqr"
        for which in ("baseline", "optimal"):
            flown = doc["monte_carlo"][0][which]
            assert flown["runs"] == 3 and 0 <= flown["successes"] <= 3
            assert mc[f"success_rate_{which}"][0] == pytest.approx(flown["successes"] / 3)
            assert mc[f"wilson_low_{which}"][0] <= flown["success_rate"] <= \
                mc[f"wilson_high_{which}"][0]


def test_the_design_figures(design_run):
    from matplotlib.figure import Figure

    from supercav_cli.plot.design_figures import design_figures, vehicle_outline
    from supercav_cli.results.plot_data import read_result

    folder, res = design_run
    data = read_result(folder / "d.h5")
    figs = design_figures(data)
    assert {"durations", "sensitivities", "side_view", "shallow-trajectory",
            "shallow-controls"} <= set(figs)
    assert all(isinstance(f, Figure) for f in figs.values())
    bars = {p.get_gid(): p for p in figs["durations"].axes[0].patches}
    assert bars["duration:optimal"].get_height() == pytest.approx(
        data["leg_table"]["duration_optimal"][0])
    # the side view draws each vehicle's fin at its span above the hull
    for which in ("baseline", "optimal"):
        text = data["baseline_config" if which == "baseline" else "config"]
        _, _, _, _, fin, _ = vehicle_outline(text)
        lines = [ln for ln in figs["side_view"].axes[0].lines if ln.get_gid() == f"{which}:fin"]
        assert lines and np.ptp(lines[0].get_ydata()) == pytest.approx(fin[1][1] - fin[1][0])
    res = invoke(["plot", folder / "d.h5", "-o", folder / "figs"], folder)
    assert res.exit_code == 0, res.output
    assert (folder / "figs" / "d-side_view.png").exists()
    assert (folder / "figs" / "d-shallow-trajectory.png").exists()


def test_a_bad_design_is_refused_before_anything_is_solved(tmp_path, monkeypatch):
    path = small_design(tmp_path)
    path.write_text(path.read_text().replace("vehicle.fins.span", "vehicle.fins.width"))
    forbid_solves(monkeypatch)
    res = invoke(["design", path, "-o", tmp_path / "d.h5"], tmp_path)
    assert res.exit_code == 2 and "vehicle.fins.width" in res.output
    assert not (tmp_path / "d.h5").exists()


@pytest.mark.parametrize("command", [["verify"], ["fly", "--runs", "1"], ["rerun"]])
def test_a_design_file_where_a_maneuver_file_belongs_is_refused_in_words(design_run, command):
    folder, _ = design_run
    res = invoke([command[0], folder / "d.h5", *command[1:]], folder)
    assert res.exit_code == 2
    assert "a design file (supercav design), not a single maneuver file" in res.output
    assert "/optimal/LEG" in res.output and "Traceback" not in res.output


def test_an_optimizer_stopped_by_its_iteration_limit_is_written_flagged_with_exit_3(tmp_path):
    from supercav_cli.results.conventions import open_h5

    path = small_design(tmp_path, iterations=1)
    path.write_text(path.read_text().replace("monte_carlo:", "# monte_carlo:"))
    res = invoke(["design", path, "-o", tmp_path / "d.h5", "-q"], tmp_path)
    assert res.exit_code == 3, res.output
    assert "supercav: error: the optimizer did not converge (Iteration limit" in res.output
    with open_h5(tmp_path / "d.h5") as h5:
        assert not h5.attrs["converged"]
        assert "Iteration limit" in h5.attrs["solver_status"]
        assert h5.attrs["verified"]  # its legs still fly: the best iterate, flagged


@pytest.mark.slow  # two more design runs (~15 s)
def test_an_interrupted_design_resumes_from_its_journal(design_run, tmp_path, monkeypatch):
    """Interrupted after the baseline and three of the optimizer's designs, the run leaves
    no result and a journal of those three; resumed, it replays them without a solve and
    ends at the uninterrupted run's optimum (its warm starts differ: to the solvers'
    tolerances), and removes the journal. A journal of other inputs is refused."""
    from supercav_cli.design.mission import Mission

    _, res = design_run
    reference = json.loads(res.output)
    path = small_design(tmp_path)
    real, calls = Mission.evaluate, []

    def interrupted(self, *args, **kw):
        calls.append(args[0])
        if len(calls) > 4:  # the baseline, then three designs of the optimizer
            raise KeyboardInterrupt
        return real(self, *args, **kw)

    monkeypatch.setattr(Mission, "evaluate", interrupted)
    out = tmp_path / "d.h5"
    res = invoke(["design", path, "-o", out, "-q"], tmp_path)
    assert res.exit_code == 130, res.output
    assert not out.exists() and not (tmp_path / "d.config.yaml").exists()
    journal = tmp_path / "d.journal.jsonl"
    rows = [json.loads(line) for line in journal.read_text().splitlines()[1:]]
    assert [r["values"] for r in rows] == [list(map(float, c)) for c in calls[1:4]]
    monkeypatch.setattr(Mission, "evaluate", real)
    res = invoke(["design", path, "-o", out, "--json", "--resume"], tmp_path)
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["replayed_evaluations"] == 3
    assert doc["evaluations"] <= reference["evaluations"] - 3 + 1
    for got, want in zip(doc["variables"], reference["variables"]):
        assert got["optimal"] == pytest.approx(want["optimal"], rel=1e-6, abs=1e-9)
    assert not journal.exists() and out.exists()
    # a journal of other inputs: refused in one line before anything is solved
    foreign = tmp_path / "f.journal.jsonl"
    foreign.write_text('{"journal": "supercav design", "version": 1, "inputs": "other"}\n')
    monkeypatch.setattr(Mission, "evaluate", lambda *a, **k: pytest.fail("solved"))
    res = invoke(["design", path, "-o", tmp_path / "f.h5", "--resume"], tmp_path)
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "f.journal.jsonl: the journal of a run of another design" \
        in lines[0], res.stderr
    assert not (tmp_path / "f.h5").exists()


@pytest.mark.slow  # a report of a one-case sweep
def test_the_report_shows_a_design_beside_the_paper(design_run, tmp_path):
    """`supercav report --design FILE`: a section with every variable baseline against
    optimal (the numbers of the design's own summary), each leg's durations, both vehicles'
    Monte Carlo odds and the design figures; a file of another kind is refused in one line
    before anything is solved."""
    folder, res = design_run
    doc = json.loads(res.output)
    sweeps = tmp_path / "sweeps"
    sweeps.mkdir()
    (sweeps / "dives.yaml").write_text(
        "family: dive\nparameter: depth\nsettings:\n  grid.intervals: 6\n"
        "  continuation.intervals: 10\n  compiled_code.enabled: false\nchains:\n  - [3.0]\n")
    out = tmp_path / "report"
    res = invoke(["report", "-o", out, "--sweeps", sweeps, "--design", folder / "d.h5",
                  "--fly-runs", 0, "--no-physics", "-q"], tmp_path)
    assert res.exit_code == 0, res.output
    text = (out / "report.md").read_text()
    section = text.split("## Beyond the paper: the vehicle designed with its maneuvers "
                         "(`d.h5`)")[1].split("\n## ")[0]
    for var in doc["variables"]:
        row = [ln for ln in section.splitlines() if ln.startswith(f"| `{var['key']}` |")]
        assert len(row) == 1 and f"| {var['baseline']:.6g} | {var['optimal']:.6g} |" in row[0]
    (leg,) = doc["legs"]
    row = [ln for ln in section.splitlines() if ln.startswith(f"| {leg['name']} | ")]
    assert f"| {leg['duration_optimal_s']:.4f} |" in row[0]
    assert "Flown 3 times in `dispersed.yaml` with `lqr`" in section
    for name in ("durations", "sensitivities", "side_view"):
        assert f"](figures/design-d-{name}.png)" in section
        assert (out / "figures" / f"design-d-{name}.png").stat().st_size > 1000
    res = invoke(["report", "-o", tmp_path / "other", "--sweeps", sweeps, "--design",
                  out / "dives.h5", "--fly-runs", 0, "--no-physics"], tmp_path)
    assert res.exit_code == 2 and "--design:" in res.stderr and "a sweep file" in res.stderr
    assert not (tmp_path / "other" / "dives.h5").exists()
