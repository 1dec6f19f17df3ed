"""Target intercepts (issue 4, second part): the family 10..180 deg converges by
continuation, the vehicle is inside the target sphere at T, and the maneuver time grows with
the relative angle (paper Fig. 17)."""

import json
import subprocess
import sys

import h5py
import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.problem.maneuvers import target_path

ANGLES = [10.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0]  # continuation fills the 10 deg steps


@pytest.fixture(scope="module")
def intercepts():
    cfg, model = api.load_model()
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("track")
    return mcfg, api.run_family(cfg, model, mcfg, src, ANGLES, trim_result=tr)


def test_intercepts_converge_inside_the_target_sphere(intercepts):
    mcfg, runs = intercepts
    for run in runs:
        assert run.converged, (run.target, run.solution.status)
        sol = run.solution
        # the target's position at T, computed here from its definition: start 1000 m away on
        # the bearing -angle, running away along that line at 12 m/s
        a = np.radians(run.target)
        target_end = (1000.0 + 12.0 * sol.t_final) * np.array([np.cos(a), -np.sin(a), 0.0])
        np.testing.assert_allclose(target_path(mcfg.track, run.target, [sol.t_final])[0],
                                   target_end)
        miss = np.linalg.norm(sol.states[-1, 6:9] - target_end)
        print(f"angle {run.target:5.0f} deg: T {sol.t_final:.3f} s, miss {miss:.4f} m, "
              f"verification {run.verification.max_position_error:.3f} m")
        assert miss <= 2.0 + 1e-6


def test_intercept_time_grows_with_angle(intercepts):
    _, runs = intercepts
    durations = [r.solution.t_final for r in runs]
    assert all(b > a for a, b in zip(durations, durations[1:])), durations


def test_intercept_thrust_saturates(intercepts):
    # paper Fig. 18: the thrust rises quickly and saturates at its maximum
    _, runs = intercepts
    for run in runs:
        thrust = run.solution.controls[:, 0]
        assert thrust.max() == pytest.approx(33000.0, rel=1e-6)


def test_cli_track_writes_target_path(tmp_path):
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "track", "--angle", "20",
                          "--nodes", "40", "-o", "k.h5", "--json"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["converged"] and summary["miss_distance_m"] <= 2.0 + 1e-6
    with h5py.File(tmp_path / "k.h5") as h5:
        t = h5["time"][()]
        x, y = h5["outputs/target_x"][()], h5["outputs/target_y"][()]
        assert h5["outputs/target_x"].attrs["units"] == "m"
        a = np.radians(20.0)
        np.testing.assert_allclose(x, (1000 + 12 * t) * np.cos(a))
        np.testing.assert_allclose(y, -(1000 + 12 * t) * np.sin(a))
        # the grid is refined near the start (geometric spacing)
        steps = np.diff(t)
        assert steps[0] < steps[-1]
