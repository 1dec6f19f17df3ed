"""`supercav design` with real maneuvers (slow): the baseline design is the single maneuver,
a warm re-solve agrees with a solve from scratch, the thrust limit of a thrust-saturated dive
moves the right way and its sensitivity agrees with re-solved designs, the written config
reproduces the optimal durations, and the command line writes what docs/design.md says."""

import json

import numpy as np
import pytest
from helpers.cli import maneuver_file, run_cli

pytestmark = pytest.mark.slow

# The 50 m dive rides the thrust limit (33 kN) for part of the way: a higher limit shortens it.
# On 24 intervals (40 for the continuation) it still does, flies unrefined, and solves in a
# third of the shipped dive's time.
THRUST_DESIGN = """\
description: the thrust limit of the 50 m dive
variables:
  - {{key: vehicle.actuators.thrust.max, min: 30000.0, max: {upper}, scale: 1000.0}}
mission:
  - {{maneuver: dive24.yaml, set: {{dive.depth: 50.0}}}}
optimizer: {{max_iterations: 20, tolerance: 1.0e-9, step: 1.0e-3}}
"""


def design_file(folder, upper=34000.0, name="thrust.yaml"):
    if not (folder / "dive24.yaml").exists():
        maneuver_file(folder, "dive24.yaml", **{"grid.intervals": 24,
                                                "continuation.intervals": 40})
    path = folder / name
    path.write_text(THRUST_DESIGN.format(upper=upper))
    return path


@pytest.fixture(scope="module")
def thrust_result(tmp_path_factory):
    from supercav_cli.design.run import run_design

    folder = tmp_path_factory.mktemp("design")
    result, mission = run_design(design_file(folder))
    return result, mission, folder


def test_the_baseline_is_the_single_maneuver_and_a_warm_re_solve_agrees(thrust_result,
                                                                       model_config):
    from supercav_cli import api

    result, mission, _ = thrust_result
    base = result.baseline
    mcfg, source = api.load_maneuver("dive", mission.legs[0].source,
                                     overrides={"dive.depth": (50.0, "--depth")},
                                     cfg=model_config)
    model = api.build_model(model_config)
    alone = api.run_maneuver(model_config, model, mcfg, source)
    assert alone.verified and base.legs[0].verified
    assert base.legs[0].duration == pytest.approx(alone.solution.t_final, abs=1e-9)
    # the same design re-solved warm from its own plan (the optimizer's route) lands on the
    # same optimum within the solver's tolerance
    again = mission.evaluate(base.values, start=base)
    assert again.ok
    assert again.legs[0].duration == pytest.approx(base.legs[0].duration, abs=1e-6)


def test_a_higher_thrust_limit_shortens_the_thrust_saturated_dive(thrust_result):
    result, mission, _ = thrust_result
    base, best = result.baseline, result.optimum
    assert result.success and all(leg.verified for leg in best.legs)
    assert base.legs[0].solution.controls[:, 0].max() == pytest.approx(33000.0, rel=1e-6)
    assert best.values[0] == pytest.approx(34000.0)  # held by its max
    assert best.objective < base.objective - 1e-3
    assert result.sensitivities.upper[0] < 0  # raising the max would shorten it more
    assert result.sensitivities.active == ["vehicle.actuators.thrust.max at its max 34000"]


def test_the_bound_sensitivity_agrees_with_designs_re_solved_with_a_moved_bound(
        thrust_result):
    from supercav_cli.design.run import run_design

    result, mission, folder = thrust_result
    delta = 20.0
    moved = {}
    for upper in (34000.0 - delta, 34000.0 + delta):
        other, _ = run_design(design_file(folder, upper, f"thrust-{upper:.0f}.yaml"))
        assert other.optimum.values[0] == pytest.approx(upper)
        moved[upper] = other.optimum.objective
    by_re_solves = (moved[34000.0 + delta] - moved[34000.0 - delta]) / (2 * delta)
    # the sensitivity is a one-sided difference of warm solves at the bound (step 1 N); the
    # re-solved designs are whole designs, their legs solved from scratch, 40 N apart (their
    # durations repeat to ~1e-9 s, the difference is 1.7e-4 s). The duration's slope changes
    # within a few hundred N (where the thrust-limited arcs of the plan change), so the
    # moved bounds stay close: 2 % covers what is left of the curvature
    assert result.sensitivities.upper[0] == pytest.approx(by_re_solves, rel=0.02)


def test_the_written_config_reproduces_the_optimal_durations(thrust_result, tmp_path):
    from supercav_cli import api
    from supercav_cli.config.loader import load_model_config
    from supercav_cli.design.variables import optimal_config_text

    result, mission, _ = thrust_result
    path = tmp_path / "best.config.yaml"
    path.write_text(optimal_config_text(result, mission.variables, "thrust.yaml"))
    cfg = load_model_config(path)
    assert cfg.vehicle.actuators["thrust"].max == pytest.approx(result.optimum.values[0])
    model = api.build_model(cfg)
    for leg, spec in zip(result.optimum.legs, mission.legs):
        mcfg = mission.configs(result.optimum.values)[1][0]
        run = api.run_maneuver(cfg, model, mcfg, spec.source)
        assert run.verified
        assert run.solution.t_final == pytest.approx(leg.duration, abs=1e-9)


def test_the_command_line_writes_the_design_file_and_the_optimal_config(tmp_path):
    from supercav_cli.config.loader import load_model_config
    from supercav_cli.results.conventions import open_h5

    design = design_file(tmp_path)
    out = tmp_path / "best.h5"
    res = run_cli(["design", design, "-o", out, "--json"], tmp_path)
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["command"] == "design" and doc["exit_code"] == 0
    assert doc["input"] == str(design) and doc["output"] == str(out)
    assert doc["verified"] and doc["converged"]
    (var,) = doc["variables"]
    assert var["key"] == "vehicle.actuators.thrust.max" and var["optimal"] == 34000.0
    assert doc["legs"][0]["duration_optimal_s"] < doc["legs"][0]["duration_baseline_s"]
    config = tmp_path / "best.config.yaml"
    assert doc["config"] == str(config)
    assert load_model_config(config).vehicle.actuators["thrust"].max == 34000.0
    with open_h5(out) as h5:
        assert h5.attrs["kind"] == "design"
        assert list(h5["design/variables/variable"].asstr()[...]) == [var["key"]]
        assert np.isclose(h5["design/variables/optimal"][0], 34000.0)
        for group in ("baseline/dive24", "optimal/dive24"):
            assert h5[group].attrs["verified"]
            assert "states" in h5[group] or "time" in h5[group]
        assert h5["optimal/dive24/solver"].attrs["final_time"] == pytest.approx(
            doc["legs"][0]["duration_optimal_s"])
    # a second run on the same output is refused before any solve (exit 4), nothing replaced
    before = out.read_bytes()
    again = run_cli(["design", design, "-o", out], tmp_path)
    assert again.returncode == 4 and "exists" in again.stderr
    assert out.read_bytes() == before
