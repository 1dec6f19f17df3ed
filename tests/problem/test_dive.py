"""Optimal dives: continuation from trim, end conditions, the paper's trends, the flight of
every plan (helpers.checks), and failure handling.

The families are solved once per module with the library API (one NLP build per family)."""

import json

import h5py
import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.model.states import STATE
from supercav_cli.model.vehicle import trajectory_outputs

from helpers.checks import check_run, fly_scipy
from helpers.cli import digest, maneuver_file, run_cli

# the ends and the middle of the shipped family (all six depths, free and fixed thrust, are
# pinned from the shipped report in test_pinned.py)
DEPTHS = [5.0, 20.0, 50.0]
T_MAX = 33000.0
BODY = slice(STATE.index("u"), STATE.index("r") + 1)  # body velocities, rates
ATT = STATE.slices("attitude")


@pytest.fixture(scope="module")
def setup(model_config, model, trim85):
    mcfg, src = api.load_maneuver("dive")
    return model_config, model, trim85, mcfg, src


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def free_dives(setup):
    cfg, model, tr, mcfg, src = setup
    return api.run_family(cfg, model, mcfg, src, DEPTHS, trim_result=tr)


@pytest.fixture(scope="module")
def fixed_dives(setup):
    cfg, model, tr, mcfg, src = setup
    fixed = mcfg.model_copy(update={"fixed_controls": {"thrust": 0.5 * T_MAX}})
    return api.run_family(cfg, model, fixed, src, DEPTHS, trim_result=tr)


def test_free_dives_converge_end_in_trim_at_depth_and_fly(setup, free_dives):
    _, model, tr, _, _ = setup
    assert [r.target for r in free_dives] == DEPTHS
    for run in free_dives:
        check_run(run, model)  # bounds, rows, rates, no contact, end condition, the flight
        sol = run.solution
        end = sol.states[-1]
        # body velocities and rates back to trim, attitude back to the trim attitude
        np.testing.assert_allclose(end[BODY], tr.state[BODY], atol=1e-6)
        np.testing.assert_allclose(end[ATT], tr.state[ATT], atol=1e-5)
        assert -end[STATE.index("z")] == pytest.approx(run.target, abs=1e-6)  # depth = -z
        # the start is the trim state, the controls start and end at trim (continuous
        # actuators: the first and last control values)
        np.testing.assert_allclose(sol.states[0], tr.state, rtol=1e-7, atol=2e-6)
        np.testing.assert_allclose(sol.controls[0], tr.controls, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(sol.controls[-1], tr.controls, rtol=1e-6, atol=1e-6)


def test_dive_duration_grows_with_depth(free_dives):
    durations = [r.solution.t_final for r in free_dives]
    print("free-thrust dive durations (s):", dict(zip(DEPTHS, np.round(durations, 4))))
    assert all(b > a for a, b in zip(durations, durations[1:])), durations


def test_fixed_thrust_dives_are_slower_and_fly(setup, free_dives, fixed_dives):
    # paper Fig. 8: controlling the thrust allows faster dives
    _, model, _, _, _ = setup
    for free, fixed in zip(free_dives, fixed_dives):
        check_run(fixed, model)
        np.testing.assert_allclose(fixed.solution.controls[:, 0], 0.5 * T_MAX)
        print(f"depth {free.target:4.0f} m: free {free.solution.t_final:.4f} s, "
              f"fixed {fixed.solution.t_final:.4f} s")
        assert fixed.solution.t_final > free.solution.t_final


def test_free_thrust_saturates_in_deep_dive(setup, free_dives):
    # paper Fig. 9: full thrust is needed during part of the 50 m dive, not for 5 m
    deep, shallow = free_dives[-1].solution, free_dives[0].solution
    assert deep.controls[:, 0].max() == pytest.approx(T_MAX, rel=1e-4)
    assert shallow.controls[:, 0].max() < 0.95 * T_MAX


def test_thrust_and_cavitator_ride_their_rate_bounds(setup, free_dives):
    # paper Fig. 9: near-linear ramps between the extremes; with continuous actuators the rate
    # of each interval is (u_k+1 - u_k) / h_k, and it reaches the bound (within 0.1 %)
    _, model, _, _, _ = setup
    sol = free_dives[-1].solution
    rates = np.abs(np.diff(sol.controls, axis=0) / np.diff(sol.control_time)[:, None])
    for name in ("thrust", "cavitator"):
        i = model.control_index(name)
        bound = free_dives[-1].solver.problem.ocp.control_rate[i]
        assert rates[:, i].max() == pytest.approx(bound, rel=1e-3), (name, bound)


LATERAL = list(STATE.indices("v", "p", "r", "y", "q1", "q3"))


def test_planar_dive_stays_in_the_vertical_plane(setup, free_dives):
    # the shipped dive holds the rudders (dive.planar); the full 6-DOF re-simulation shows
    # that the vehicle then really cannot leave the vertical plane
    _, model, _, _, _ = setup
    i2, i4 = model.control_index("rudder_2"), model.control_index("rudder_4")
    for run in free_dives:
        assert np.abs(run.solution.controls[:, [i2, i4]]).max() < 1e-12
        assert np.abs(run.verification.states[:, LATERAL]).max() < 1e-6


def test_free_rudders_stay_at_zero_by_symmetry(setup):
    # with the rudders free (planar: false) the optimizer, started from the symmetric trim,
    # finds the symmetric dive: rudders, sideslip, roll and yaw all stay at zero
    cfg, model, tr, mcfg, src = setup
    # this 6-DOF dive is solved only here: its one-off compile would be 27 of its 34 s
    m = mcfg.model_copy(update={"dive": mcfg.dive.model_copy(update={"planar": False}),
                                "compiled_code": mcfg.compiled_code.model_copy(
                                    update={"enabled": False})})
    run = api.run_family(cfg, model, m, src, [5.0], trim_result=tr)[0]
    check_run(run, model)
    i2, i4 = model.control_index("rudder_2"), model.control_index("rudder_4")
    print("free-rudder 5 m dive: max |rudder| =",
          np.abs(run.solution.controls[:, [i2, i4]]).max(), "rad")
    assert np.abs(run.solution.controls[:, [i2, i4]]).max() < 1e-6
    assert np.abs(run.solution.states[:, LATERAL]).max() < 1e-6


def test_dives_do_not_touch_the_cavity(setup, free_dives, fixed_dives):
    _, model, _, _, _ = setup
    for run in free_dives + fixed_dives:
        sol = run.solution
        out = trajectory_outputs(model, sol.states, sol.controls_at_points)
        assert out["outputs"]["h_p"].max() < 0  # transom clear of the wall at every point
        assert np.abs(out["outputs"]["alpha_p"]).max() < model.alpha_p_critical
        np.testing.assert_array_equal(out["forces"]["planing"], 0.0)
        # and along the flown trajectory too
        flown = trajectory_outputs(model, run.verification.states, sol.controls_at_points)
        assert flown["outputs"]["h_p"].max() < 0


def test_flown_dive_agrees_with_an_independent_integrator(setup, free_dives):
    # two ways of flying the same plan: the project's CVODES flight and scipy's Radau
    _, model, _, _, _ = setup
    run = free_dives[-1]
    other = fly_scipy(model, run.solution.trajectory)
    np.testing.assert_allclose(other, run.verification.states, rtol=1e-6, atol=1e-6)
    v = run.verification
    # Radau does not conserve |q| exactly (the midpoint rule would): its drift is of the size
    # of the collocation error
    assert v.quaternion_norm_drift < 1e-5
    print(f"50 m dive flown: {v.as_dict()}")


def test_larger_alpha_gives_longer_dive(setup, free_dives):
    # paper Fig. 11: a larger weight on the control rates, a longer 50 m dive
    cfg, model, tr, mcfg, src = setup
    base = free_dives[-1]
    durations = {0.01: base.solution.t_final}
    for alpha in (0.1, 1.0):
        m = mcfg.model_copy(update={"cost": mcfg.cost.model_copy(update={"rate_weight": alpha})})
        run = api.run_family(cfg, model, m, src, [50.0], trim_result=tr,
                             seed=(50.0, base.solution))[0]
        check_run(run, model)
        durations[alpha] = run.solution.t_final
    print("50 m dive duration vs alpha:", durations)
    values = [durations[a] for a in sorted(durations)]
    assert all(b > a for a, b in zip(values, values[1:])), durations


# ----------------------------------------------------------------------------- CLI


def test_cli_dive_writes_contract_and_json_summary(tmp_path):
    res = run_cli(["dive", "--depth", "3", "--nodes", "20", "-o", "d.h5", "--json"], tmp_path)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["converged"] and summary["verified"] and summary["depth"] == 3.0
    assert summary["final_depth_error_m"] < 1e-6
    assert summary["output"] == "d.h5"
    n = summary["mesh"]["intervals"]  # 20, or more after refinement
    with h5py.File(tmp_path / "d.h5") as h5:
        assert h5.attrs["converged"] and h5.attrs["verified"]
        assert h5.attrs["solver_status"] == "Solve_Succeeded"
        assert h5.attrs["command_line"].startswith("supercav dive --depth 3")
        # Radau degree 3: the start and 3 points per interval; linear controls at the nodes
        assert len(h5["time"]) == 3 * n + 1 and len(h5["controls/thrust"]) == n + 1
        assert h5["controls"].attrs["layout"].startswith("piecewise linear")
        np.testing.assert_allclose(h5["controls/control_time"][()],
                                   h5["solver/mesh_nodes"][()] * h5["time"][-1])
        assert h5["forces/fin_1"].shape == (3 * n + 1, 3)
        assert h5["outputs/depth"][-1] == pytest.approx(3.0, abs=1e-6)
        assert h5["solver"].attrs["iterations"] > 0
        assert "max_position_error" in h5["verification"].attrs
        for name in ("u", "z", "q0"):
            assert "units" in h5[f"verification/states/{name}"].attrs
    res = run_cli(["verify", "d.h5", "--json"], tmp_path)
    assert res.returncode == 0, res.stderr
    again = json.loads(res.stdout)
    assert again["max_position_error"] == pytest.approx(
        summary["verification"]["max_position_error"], rel=1e-6, abs=1e-9)


def test_cli_unachievable_dive_keeps_converged_file(tmp_path):
    good = run_cli(["dive", "--depth", "3", "--nodes", "20", "-o", "d.h5", "-q"], tmp_path)
    assert good.returncode == 0, good.stderr
    before = digest(tmp_path / "d.h5")
    # 50 m in at most 0.3 s is beyond what the actuators allow
    bad = maneuver_file(tmp_path, "fast.yaml", **{"final_time.max": 0.3, "final_time.guess": 0.3,
                                                   "solver.max_iter": 40,
                                                   "continuation.min_step": 5.0})
    res = run_cli(["dive", "--depth", "50", "--nodes", "20", "-m", str(bad), "-o", "d.h5",
                   "--overwrite", "-q"], tmp_path)
    assert res.returncode == 3, res.stderr
    assert "Traceback" not in res.stderr
    assert "not found" in res.stderr and "d.not-converged.h5" in res.stderr
    assert digest(tmp_path / "d.h5") == before  # the converged result is untouched
    with h5py.File(tmp_path / "d.not-converged.h5") as h5:
        assert not h5.attrs["converged"]
        assert h5.attrs["solver_status"] not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        assert "states/z" in h5


@pytest.mark.parametrize("changes, expected", [
    ({"state_bounds.u": [90.0, 100.0]}, "state_bounds.u"),
    ({"final_time.min": 5.0, "final_time.max": 1.0}, "final_time"),
    ({"actuators.thrust.min": 20000.0}, "actuators.thrust"),
])
def test_cli_contradictory_bounds_fail_cleanly(tmp_path, changes, expected):
    path = maneuver_file(tmp_path, "bad.yaml", **changes)
    res = run_cli(["dive", "--nodes", "20", "-m", str(path), "-o", "x.h5"], tmp_path)
    assert res.returncode == 2, res.stderr
    line = res.stderr.strip()
    assert len(line.splitlines()) <= 2 and "Traceback" not in line
    assert "bad.yaml" in line and expected in line
    assert not (tmp_path / "x.h5").exists()


def test_cli_bad_thrust_fraction(tmp_path):
    res = run_cli(["dive", "--thrust-fixed", "1.5", "-o", "x.h5"], tmp_path)
    assert res.returncode == 2 and "--thrust-fixed" in res.stderr
    assert not (tmp_path / "x.h5").exists()
