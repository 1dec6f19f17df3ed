"""`supercav design` without solving a maneuver: the design file's checks (one line, file and
line, what is allowed), the configs of a design, a bound without a trim refused in words, and
the outer loop and its sensitivities on stand-in missions whose optimum is known by hand."""

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from helpers.cli import invoke

from supercav_cli.config.design import Design, DesignConstraints, Optimizer
from supercav_cli.design import variables as dv
from supercav_cli.design.mission import ConstraintSpec, Evaluation, LegResult
from supercav_cli.design.optimize import optimize, sensitivities
from supercav_cli.errors import ConfigError


def write(tmp_path, text, name="design.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


DIVE_LEG = "mission:\n  - {maneuver: dive.yaml, set: {dive.depth: 20.0}}\n"


def load(path):
    from supercav_cli.design.run import load_mission

    return load_mission(path)[0]


# ----------------------------------------------------------------------------- the file
@pytest.mark.parametrize("text, needles", [
    ("variables:\n  - {key: vehicle.fins.spann, min: 0.2, max: 0.3}\n" + DIVE_LEG,
     [":2: variables.0.key", "'vehicle.fins.spann' is not a number", "vehicle.fins.span"]),
    ("variables:\n  - {key: vehicle.fins.layout, min: 0.2, max: 0.3}\n" + DIVE_LEG,
     [":2: variables.0.key", "is not a number of the model config"]),
    ("variables:\n  - {key: vehicle.fins.span, min: 0.3, max: 0.2}\n" + DIVE_LEG,
     [":2:", "min 0.3 is above max 0.2"]),
    ("variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
     "  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n" + DIVE_LEG,
     [":3:", "'vehicle.fins.span' is named twice"]),
    ("variables: []\n" + DIVE_LEG, [":1:", "variables"]),
    ("variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
     "mission:\n  - {maneuver: dive.yaml, set: {dive.depht: 20.0}}\n",
     ["dive.depht"]),
    ("variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
     "mission:\n  - {maneuver: dive.yaml, weight: -1.0}\n", [":4:", "weight"]),
    ("variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
     "mission:\n  - {maneuver: nosuch.yaml}\n", ["nosuch.yaml", "file not found"]),
])
def test_bad_design_files_are_refused_in_one_line(tmp_path, text, needles):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as err:
        load(path)
    message = str(err.value)
    assert "\n" not in message
    assert str(path) in message or "nosuch" in message
    for needle in needles:
        assert needle in message, message


def test_a_bound_without_a_trim_is_refused_in_plain_words(tmp_path):
    from supercav_cli.design.run import check_bounds

    # fins of 2 mm span cannot balance the vehicle: no trim at that min
    path = write(tmp_path, "variables:\n  - {key: vehicle.fins.span, min: 0.002, max: 0.3}\n"
                 + DIVE_LEG)
    with pytest.raises(ConfigError) as err:
        check_bounds(load(path))
    message = str(err.value)
    assert f"{path}:2: variables.0.min" in message
    assert "vehicle.fins.span = 0.002" in message and "no level trim" in message
    assert "IPOPT" not in message and "\n" not in message


def test_the_design_configs_replace_the_numbers_and_the_legs_thrust_limit(tmp_path):
    path = write(tmp_path, "variables:\n"
                 "  - {key: vehicle.actuators.thrust.max, min: 30000.0, max: 36000.0}\n"
                 "  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n" + DIVE_LEG)
    mission = load(path)
    cfg, (mcfg,) = mission.configs([35000.0, 0.27])
    assert cfg.vehicle.fins.span == 0.27
    assert cfg.vehicle.actuators["thrust"].max == 35000.0
    # the shipped dive sets its own copy of the thrust limit (33 kN): replaced too
    assert mission.legs[0].maneuver_config.actuators["thrust"].max == 33000.0
    assert mcfg.actuators["thrust"].max == 35000.0
    assert mcfg.actuators["thrust"].rate == mission.legs[0].maneuver_config.actuators[
        "thrust"].rate
    # the baseline stays untouched
    assert mission.base_cfg.vehicle.fins.span == 0.25


def test_a_design_that_is_no_vehicle_is_reported_not_raised_as_a_traceback(model_config):
    var = SimpleNamespace(key="vehicle.cavitator.diameter")
    with pytest.raises(dv.DesignInvalid) as err:
        dv.model_config(model_config, [var], [-0.01])
    assert "vehicle.cavitator.diameter = -0.01" in str(err.value)


def test_leg_names_follow_the_maneuver_files_numbered_when_repeated():
    design = Design.model_validate({
        "variables": [{"key": "vehicle.fins.span", "min": 0.2, "max": 0.3}],
        "mission": [{"maneuver": "dive.yaml"}, {"maneuver": "dive.yaml"},
                    {"maneuver": "paper/turn.yaml"}, {"maneuver": "dive.yaml", "name": "deep"}]})
    assert design.leg_names() == ["dive", "dive_2", "turn", "deep"]


def test_the_optimal_config_text_loads_back_as_the_same_config(tmp_path, model_config):
    from supercav_cli.config.loader import load_model_config

    var = SimpleNamespace(key="vehicle.fins.span")
    cfg = dv.model_config(model_config, [var], [0.2345])
    result = SimpleNamespace(optimum=SimpleNamespace(cfg=cfg, values=np.array([0.2345])))
    path = tmp_path / "best.config.yaml"
    path.write_text(dv.optimal_config_text(result, [var], "d.yaml"))
    assert load_model_config(path) == cfg


# ----------------------------------------------------------------------------- the outer loop
class StandIn:
    """A mission whose 'duration' is an analytic function of the design: the optimizer and
    the sensitivities must find what is worked out by hand."""

    def __init__(self, variables, objective, constraints=(), figures=None, **optimizer):
        self.variables = [SimpleNamespace(key=k, min=lo, max=hi, fixed=lo == hi,
                                          typical_step=lambda lo=lo, hi=hi: hi - lo or 1.0)
                          for k, lo, hi in variables]
        self.objective, self.figures = objective, figures or (lambda d: {})
        self.constraints = list(constraints)
        self.design = SimpleNamespace(optimizer=Optimizer(**optimizer),
                                      constraints=DesignConstraints())
        self.evaluations = 0

    def evaluate(self, values, start=None, seeded=False, near=False):
        self.evaluations += 1
        d = np.array(values, float)
        j = float(self.objective(d))
        return Evaluation(d, legs=[LegResult("leg", j, None, True)],
                          trim_figures=self.figures(d), objective=j)

    def constraint_values(self, ev):
        return {c.name: c.slack(ev.trim_figures[c.name]) for c in self.constraints}


def test_the_outer_loop_finds_an_interior_optimum_known_by_hand():
    # J = 3 + (a - 1.3)^2 + 2 (b + 0.4)^2: minimum at (1.3, -0.4), inside the box
    m = StandIn([("a", 0.0, 2.0), ("b", -1.0, 1.0)],
                lambda d: 3 + (d[0] - 1.3) ** 2 + 2 * (d[1] + 0.4) ** 2,
                max_iterations=50, tolerance=1e-10, step=1e-6)
    res = optimize(m, m.evaluate([0.5, 0.5]))
    assert res.success
    assert res.optimum.values == pytest.approx([1.3, -0.4], abs=1e-4)
    assert res.sensitivities.gradient == pytest.approx([0, 0], abs=1e-3)
    assert not res.sensitivities.active
    assert res.history[0][2] == pytest.approx(3 + 0.64 + 2 * 0.81)


def test_a_bound_that_holds_the_optimum_has_the_multiplier_worked_out_by_hand():
    # J = (a - 3)^2 on [0, 2]: optimum at the max 2, dJ*/d(max) = 2 (2 - 3) = -2
    m = StandIn([("a", 0.0, 2.0), ("held", 5.0, 5.0)], lambda d: 1 + (d[0] - 3) ** 2,
                max_iterations=50, tolerance=1e-12, step=1e-6)
    res = optimize(m, m.evaluate([0.5, 5.0]))
    s = res.sensitivities
    assert res.optimum.values == pytest.approx([2.0, 5.0], abs=1e-9)
    assert s.upper[0] == pytest.approx(-2.0, rel=1e-3)
    assert s.lower[0] == 0.0 and s.gradient[1] == 0.0  # a held variable has none
    assert s.active == ["a at its max 2"]


def test_a_design_constraint_that_holds_the_optimum_has_its_multiplier():
    # J = a + b with the constraint a * b >= 1 (figure "p" >= 1) on [0.1, 10]^2: the
    # optimum a = b = 1, J* = 2 sqrt(limit), so dJ*/d(limit) = 1 / sqrt(limit) = 1
    con = ConstraintSpec("p", 1.0, 1, "1", "product")
    m = StandIn([("a", 0.1, 10.0), ("b", 0.1, 10.0)], lambda d: d[0] + d[1], [con],
                lambda d: {"p": d[0] * d[1]}, max_iterations=100, tolerance=1e-12,
                step=1e-7)
    res = optimize(m, m.evaluate([3.0, 2.0]))
    assert res.optimum.values == pytest.approx([1.0, 1.0], abs=1e-4)
    assert res.sensitivities.constraints["p"] == pytest.approx(1.0, rel=1e-3)
    assert res.sensitivities.active == ["product at its limit 1 1"]


def test_sensitivities_agree_with_the_optimum_re_solved_with_a_moved_bound():
    # the stand-in with a coupling: J = (a - 3)^2 + (a b - 1)^2 on a in [0, 2], b free
    def j(d):
        return 1 + (d[0] - 3) ** 2 + (d[0] * d[1] - 1) ** 2

    def optimum(upper):
        m = StandIn([("a", 0.0, upper), ("b", -5.0, 5.0)], j, max_iterations=100,
                    tolerance=1e-14, step=1e-7)
        return m, optimize(m, m.evaluate([0.5, 0.5]))

    m, res = optimum(2.0)
    delta = 1e-3
    moved = (optimum(2.0 + delta)[1].optimum.objective
             - optimum(2.0 - delta)[1].optimum.objective) / (2 * delta)
    assert res.sensitivities.upper[0] == pytest.approx(moved, rel=1e-3)
    again = sensitivities(m, m.evaluate, res.optimum, 1e-6)
    assert again.upper[0] == pytest.approx(res.sensitivities.upper[0], rel=1e-3)


def test_a_failed_evaluation_is_not_an_optimum():
    # the objective has no plan (a failed leg) left of a = 1: the optimizer stays right of it
    def evaluate_like(d):
        return math.nan if d[0] < 1.0 else (d[0] - 0.5) ** 2 + 1

    m = StandIn([("a", 0.0, 3.0)], evaluate_like, max_iterations=50, tolerance=1e-10,
                step=1e-6)
    original = m.evaluate

    def evaluate(values, start=None, seeded=False, near=False):
        ev = original(values, start)
        if math.isnan(ev.objective):
            ev.failure = "leg: did not converge"
        return ev

    m.evaluate = evaluate
    res = optimize(m, m.evaluate([2.0]))
    assert res.optimum.ok and res.optimum.values[0] >= 1.0


def test_the_trim_figures_of_a_design_against_hand_numbers(model_config, model, trim85):
    from supercav_cli.design.mission import trim_figures

    fig = trim_figures(model_config, model, trim85)
    # the cavity at the transom, 4 m behind the 70 mm disk at sigma 0.02, C_D0 0.82
    # (Munzer-Reichardt with Garabedian's size, written out here)
    sigma, cd = 0.02, 0.82 * 1.02
    d_max = 0.07 * math.sqrt(cd / sigma)
    length = 0.07 * math.sqrt(cd * math.log(1 / sigma)) / sigma
    d_transom = d_max * (1 - (4.0 / (length / 2) - 1) ** 2) ** (1 / 2.4)
    assert fig["cavity_clearance"] == pytest.approx((d_transom - 0.2) / 2, rel=1e-9)
    parts = model.evaluate(trim85.state, trim85.controls)
    assert fig["cruise_margin"] == pytest.approx(
        1 - float(parts["alpha_p"]) / model.alpha_p_critical, rel=1e-12)
    assert 0 < fig["cruise_margin"] < 1  # the trim rides clear of the wall, alpha_p > 0
    assert fig["fin_immersion"] == pytest.approx(min(parts["immersion"]), rel=1e-12)
    assert fig["trim_thrust"] == trim85.controls[0]
    assert fig["trim_pitch_deg"] == pytest.approx(math.degrees(trim85.pitch))


# ----------------------------------------------------------------------------- the command line
def test_the_dry_run_checks_everything_and_solves_no_maneuver(tmp_path):
    import json

    path = write(tmp_path, "variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
                 + DIVE_LEG)
    res = invoke(["design", path, "--dry-run", "--json"], tmp_path)
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert doc["command"] == "design" and doc["dry_run"] and doc["input"] == str(path)
    assert doc["output"] == str(Path("outputs") / "design-design.h5")
    assert doc["variables"] == [{"key": "vehicle.fins.span", "baseline": 0.25, "min": 0.2,
                                 "max": 0.3}]
    assert doc["legs"] == ["dive"]
    assert not (tmp_path / "outputs").exists()  # nothing written
    plain = invoke(["design", path, "--dry-run"], tmp_path)
    assert plain.exit_code == 0, plain.output
    assert "key: vehicle.fins.span" in plain.output and "baseline: 0.25" in plain.output
    assert "would write outputs/design-design.h5 and outputs/design-design.config.yaml" in \
        plain.output


def test_the_command_refuses_a_bad_design_file_with_exit_2_and_no_traceback(tmp_path):
    path = write(tmp_path, "variables:\n  - {key: vehicle.fins.spam, min: 0.2, max: 0.3}\n"
                 + DIVE_LEG)
    res = invoke(["design", path], tmp_path)
    assert res.exit_code == 2
    assert "Traceback" not in res.output
    assert f"supercav: error: {path}:2: variables.0.key" in res.output


def test_the_command_refuses_an_output_that_exists_before_solving(tmp_path):
    path = write(tmp_path, "variables:\n  - {key: vehicle.fins.span, min: 0.2, max: 0.3}\n"
                 + DIVE_LEG)
    (tmp_path / "d.config.yaml").write_text("keep me\n")
    res = invoke(["design", path, "-o", tmp_path / "d.h5"], tmp_path)
    assert res.exit_code == 4 and "exists" in res.output
    assert (tmp_path / "d.config.yaml").read_text() == "keep me\n"


def test_the_design_monte_carlo_offers_every_fly_controller():
    from typing import get_args

    from supercav_cli.config.design import MonteCarlo
    from supercav_cli.config.scenario import CONTROLLERS

    assert get_args(MonteCarlo.model_fields["controller"].annotation) == CONTROLLERS
