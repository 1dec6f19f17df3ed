"""Target intercepts: a family by continuation, the vehicle inside the target sphere at T,
both as planned and as flown with the stored controls, and the maneuver time grows with the
relative angle (paper Fig. 17). The whole shipped family is pinned in test_pinned.py."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.families.track import target_path
from supercav_cli.model.states import STATE

from helpers.checks import check_run

ANGLES = [10.0, 30.0]  # the first chain of the shipped sweep
POS = STATE.slices("position")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def intercepts(model_config, model, trim85):
    mcfg, src = api.load_maneuver("track")
    return mcfg, model, api.run_family(model_config, model, mcfg, src, ANGLES,
                                       trim_result=trim85)


def test_intercepts_converge_inside_the_target_sphere(intercepts):
    mcfg, model, runs = intercepts
    for run in runs:
        check_run(run, model)
        sol = run.solution
        # the target's position at T, computed here from its definition: start 1000 m away on
        # the bearing -angle, running away along that line at 12 m/s
        a = np.radians(run.target)
        target_end = (1000.0 + 12.0 * sol.t_final) * np.array([np.cos(a), -np.sin(a), 0.0])
        np.testing.assert_allclose(target_path(mcfg.track, run.target, [sol.t_final])[0],
                                   target_end)
        miss = np.linalg.norm(sol.states[-1, POS] - target_end)
        flown = np.linalg.norm(run.verification.states[-1, POS] - target_end)
        print(f"angle {run.target:5.0f} deg: T {sol.t_final:.3f} s, planned miss {miss:.4f} m,"
              f" flown miss {flown:.4f} m, flown error {run.verification.max_position_error:.3f} m")
        # the plan aims 0.25 m inside the sphere (track.plan_margin); the flight ends inside
        # the sphere and within 0.5 m of the plan
        assert miss <= 1.75 + 1e-6
        assert flown <= 2.0
        assert np.linalg.norm(run.verification.states[-1, POS] - sol.states[-1, POS]) <= 0.5


def test_intercept_time_grows_with_angle(intercepts):
    _, _, runs = intercepts
    durations = [r.solution.t_final for r in runs]
    assert all(b > a for a, b in zip(durations, durations[1:])), durations


def test_intercept_thrust_saturates(intercepts):
    # paper Fig. 18: the thrust rises quickly and saturates at its maximum
    _, _, runs = intercepts
    for run in runs:
        thrust = run.solution.controls[:, 0]
        assert thrust.max() == pytest.approx(33000.0, rel=1e-6)


def test_cli_track_writes_target_path(tmp_path):
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "track", "--angle", "20",
                          "--nodes", "40", "-o", "k.h5", "--json"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["converged"] and summary["verified"]
    assert summary["miss_distance_m"] <= 1.75 + 1e-6 and summary["flown_miss_distance_m"] <= 2.0
    with h5py.File(tmp_path / "k.h5") as h5:
        t = h5["time"][()]
        x, y = h5["outputs/target_x"][()], h5["outputs/target_y"][()]
        assert h5["outputs/target_x"].attrs["units"] == "m"
        a = np.radians(20.0)
        np.testing.assert_allclose(x, (1000 + 12 * t) * np.cos(a))
        np.testing.assert_allclose(y, -(1000 + 12 * t) * np.sin(a))
        # the grid is refined near the start (geometric spacing)
        steps = np.diff(h5["controls/control_time"][()])
        assert steps[0] < steps[-1]
