"""`supercav fly` in a world whose cavity gas takes time (scenario physics.gas: inventory,
model/gas.py): a small ventilated dive flown open loop in the nominal world with the gas
balance agrees with the plan's controls flown by the flight check's integrator with the same
gas balance (two integrations of one world), differs from the algebraic world, and a plan
without ventilation is refused in one line."""

import numpy as np
import pytest
from helpers.cli import invoke, maneuver_file

from supercav_cli.config.loader import load_scenario
from supercav_cli.config.scenario import Scenario
from supercav_cli.errors import ConfigError
from supercav_cli.fly.study import Study, load_plan
from supercav_cli.model.gas import GasInventory
from supercav_cli.model.states import STATE
from supercav_cli.solve.verify import Simulator, fly

POS = STATE.slices("position")


def world(gas, supply=None):
    data = load_scenario("nominal.yaml")[0].model_dump()
    data["physics"]["gas"] = gas
    data["physics"]["gas_supply"] = supply
    return Scenario.model_validate(data)


@pytest.fixture(scope="module")
def ventilated_plan(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gas")
    m = maneuver_file(folder, "m.yaml", **{"grid.intervals": 8, "continuation.intervals": 12,
                                           "compiled_code.enabled": False})
    res = invoke(["dive", "--depth", "10", "-c", "ventilated.yaml", "-m", m, "-o",
                  folder / "v.h5", "-q"], folder)
    assert res.exit_code == 0, res.output
    return load_plan(folder / "v.h5")


def test_the_gas_world_flight_is_the_plans_controls_flown_with_the_gas_balance(
        ventilated_plan):
    plan = ventilated_plan
    run = Study(plan, world("inventory"), ["open-loop"]).run(0, 0)["open-loop"]
    assert run.finite
    gas = GasInventory(plan.model)
    traj = plan.trajectory
    s0 = float(plan.model.sigma_function(traj.states[0], traj.controls_at([0.0])[0]))
    flown = fly(traj, Simulator(gas.dynamics, 1e-10, compiled=False), extra=s0)
    # the two flights end at the plan's final time; fly samples at its breakpoints
    end = int(np.argmin(np.abs(run.time - plan.t_final)))
    assert run.time[end] == pytest.approx(plan.t_final, abs=1e-9)
    np.testing.assert_allclose(run.states[end, POS], flown[-1, POS], atol=2e-5)
    # and the gas does change the flight: the algebraic world ends elsewhere
    algebraic = Study(plan, world("as_plan"), ["open-loop"]).run(0, 0)["open-loop"]
    assert np.linalg.norm(algebraic.states[end, POS] - run.states[end, POS]) > 0.1  # 0.53 m
    # carrying the gas: the vehicle gets lighter as it blows, and flies on finite
    lighter = Study(plan, world("inventory", 20.0), ["open-loop"]).run(0, 0)["open-loop"]
    assert lighter.finite
    assert np.linalg.norm(lighter.states[end, POS] - run.states[end, POS]) > 1e-3


def test_a_gas_world_needs_a_ventilated_plan(plan):
    with pytest.raises(ConfigError) as err:
        Study(plan, world("inventory"), ["open-loop"])
    assert "physics.gas: inventory needs a plan with a ventilated cavity" in str(err.value)
