"""Minimum-time turns: a family by continuation, trimmed again on the new heading, three-
dimensional (roll and pitch during the turn, paper Fig. 13), every plan flying
(helpers.checks). The whole shipped family 10..180 deg is pinned in test_pinned.py."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.model.states import STATE
from supercav_cli.model.vehicle import trajectory_outputs

from helpers.checks import check_run, fly_scipy

HEADINGS = [10.0, 20.0, 30.0]  # each solution seeds the next, as in the shipped sweep
VEL, RATE, ATT = STATE.slices("velocity", "rate", "attitude")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def turns(model_config, model, trim85):
    mcfg, src = api.load_maneuver("turn")
    runs = api.run_family(model_config, model, mcfg, src, HEADINGS, trim_result=trim85)
    return model, trim85, runs


def outputs(model, run):
    sol = run.solution
    return trajectory_outputs(model, sol.states, sol.controls_at_points)


def test_turn_family_converges_and_ends_trimmed_on_new_heading(turns):
    model, tr, runs = turns
    assert [r.target for r in runs] == HEADINGS
    trim_out = trajectory_outputs(model, tr.state[None, :], tr.controls[None, :])["outputs"]
    for run in runs:
        check_run(run, model)  # bounds, rows, rates, no contact, depth band, end, the flight
        end = run.solution.states[-1]
        np.testing.assert_allclose(end[VEL], tr.state[VEL], atol=2e-6)  # same body velocity
        np.testing.assert_allclose(end[RATE], 0.0, atol=1e-6)  # no rotation
        out = outputs(model, run)["outputs"]
        turned = math.degrees(out["psi"][-1] - out["psi"][0])
        assert (turned - run.target + 180) % 360 - 180 == pytest.approx(0.0, abs=1e-4)
        assert out["theta"][-1] == pytest.approx(trim_out["theta"][0], abs=1e-5)  # trim pitch
        assert out["phi"][-1] == pytest.approx(0.0, abs=1e-5)  # wings level again
        np.testing.assert_allclose(run.solution.controls[-1], tr.controls, rtol=1e-6, atol=1e-6)
        # speed in the horizontal plane on the new heading: inertial velocity (V cos, V sin, 0)
        q0, q1, q2, q3 = end[ATT]
        rot = np.array([[q0**2 + q1**2 - q2**2 - q3**2, 2 * (q1 * q2 - q0 * q3),
                         2 * (q1 * q3 + q0 * q2)],
                        [2 * (q1 * q2 + q0 * q3), q0**2 - q1**2 + q2**2 - q3**2,
                         2 * (q2 * q3 - q0 * q1)],
                        [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1),
                         q0**2 - q1**2 - q2**2 + q3**2]])
        h = math.radians(run.target)
        # Radau does not conserve |q| exactly, and R(q) scales with |q|^2: relative 1e-5
        np.testing.assert_allclose(rot @ end[VEL], [85 * math.cos(h), 85 * math.sin(h), 0.0],
                                   rtol=1e-5, atol=1e-4)


def test_turn_duration_grows_with_heading(turns):
    _, _, runs = turns
    durations = [r.solution.t_final for r in runs]
    print("turn durations (s):", dict(zip(HEADINGS, np.round(durations, 4))))
    assert all(b > a for a, b in zip(durations, durations[1:]))


def test_turns_are_three_dimensional(turns):
    # paper Fig. 13: significant roll and pitch during the turns
    model, tr, runs = turns
    theta_trim = trajectory_outputs(model, tr.state[None, :],
                                    tr.controls[None, :])["outputs"]["theta"][0]
    for run in runs:
        out = outputs(model, run)["outputs"]
        roll = math.degrees(np.abs(out["phi"]).max())
        pitch = math.degrees(np.abs(out["theta"] - theta_trim).max())
        depth = np.abs(out["depth"]).max()
        print(f"turn {run.target:5.0f} deg: T {run.solution.t_final:.3f} s, peak roll {roll:.1f}"
              f" deg, peak pitch change {pitch:.2f} deg, peak depth change {depth:.2f} m")
        assert roll > 5.0
        assert pitch > 0.1
        # the depth band declared in turn.yaml (a YAML path constraint) holds at every node
        assert np.abs(out["depth"]).max() <= 10.0 + 1e-6


def test_turns_do_not_touch_the_cavity_and_fly(turns):
    model, _, runs = turns
    for run in runs:
        out = outputs(model, run)
        assert out["outputs"]["h_p"].max() < 0
        np.testing.assert_array_equal(out["forces"]["planing"], 0.0)
        v = run.verification
        print(f"turn {run.target:5.0f} deg: mesh {run.solution.mesh.describe()}, flown "
              f"{v.max_position_error:.3g} m, {v.max_attitude_error_deg:.3g} deg, "
              f"{v.max_rate_error:.3g} rad/s")
        # the shipped turn tolerances (configs/maneuvers/turn.yaml), checked here by value
        assert v.max_position_error <= 0.1 and v.max_attitude_error_deg <= 0.5
        assert v.max_rate_error <= 0.05 and v.max_velocity_error <= 0.1
        assert v.quaternion_norm_drift < 1e-4  # Radau: of the size of the collocation error


def test_flown_turn_agrees_with_an_independent_integrator(turns):
    model, _, runs = turns
    run = runs[-1]
    other = fly_scipy(model, run.solution.trajectory)
    np.testing.assert_allclose(other, run.verification.states, rtol=1e-6, atol=1e-6)


def test_cli_turn(tmp_path):
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "turn", "--heading", "20",
                          "--nodes", "40", "-o", "t.h5", "--json"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["converged"] and summary["verified"] and summary["heading"] == 20.0
    assert summary["final_heading_error_deg"] < 1e-4
    assert summary["peak_roll_deg"] > 5.0
    assert (tmp_path / "t.h5").exists()
