"""The climb: the family added after the paper's three (one module in supercav_cli/families,
its maneuver file and these tests). It must work everywhere a family is used: the library,
its generated command, verify, sweep, plot and report."""

import json

import h5py
import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.model.states import STATE

from helpers.checks import check_run
from helpers.cli import run_cli

pytestmark = pytest.mark.slow

ATT = STATE.slices("attitude")
Z = STATE.index("z")


@pytest.fixture(scope="module")
def setup(model_config, model, trim85):
    return model_config, model, trim85


def test_climbs_end_trimmed_at_height_and_fly(setup):
    cfg, model, tr = setup
    mcfg, src = api.load_maneuver("climb")
    runs = api.run_family(cfg, model, mcfg, src, [10.0, 20.0], trim_result=tr)
    for run in runs:
        check_run(run, model)  # bounds, rows, rates, no contact, the climbed height, flight
        sol = run.solution
        assert sol.states[-1, Z] - sol.states[0, Z] == pytest.approx(run.target, abs=1e-5)
        np.testing.assert_allclose(sol.states[-1, ATT], tr.state[ATT], atol=1e-5)
    # gravity works against a climb and for a dive: the same height change takes longer up
    # (measured 1.918 s against 1.903 s at 20 m; the solver tolerance is ~1e-6 s)
    dive, dsrc = api.load_maneuver("dive")
    down = api.run_family(cfg, model, dive, dsrc, [20.0], trim_result=tr)[0]
    up = runs[1]
    assert up.solution.t_final > down.solution.t_final + 5e-3, \
        (up.solution.t_final, down.solution.t_final)
    # a climb pitches the nose up first: the vertical speed (z up) is positive throughout
    # the middle of the maneuver, and the path never goes below the start
    z = up.solution.states[:, Z]
    assert z.min() > z[0] - 0.05 and z.max() <= z[-1] + 0.05, (z.min(), z.max())


def test_climb_command_verify_sweep_plot_and_report(tmp_path):
    res = run_cli(["climb", "--height", "10", "-o", "c.h5", "--json", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    assert summary["family"] == "climb" and summary["verified"] and summary["height"] == 10.0
    assert summary["final_height_error_m"] < 1e-4
    with h5py.File(tmp_path / "c.h5") as h5:
        assert h5.attrs["kind"] == "climb" and h5.attrs["verified"]
        z = h5["states/z"][()]
        assert z[-1] - z[0] == pytest.approx(10.0, abs=1e-5)
    res = run_cli(["verify", "c.h5"], tmp_path)
    assert res.returncode == 0 and "final height error" in res.stdout, res.stdout + res.stderr
    res = run_cli(["plot", "c.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "c-trajectory.png").stat().st_size > 10_000

    sweeps = tmp_path / "sweeps"
    sweeps.mkdir()
    (sweeps / "climbs.yaml").write_text("family: climb\nparameter: height\n"
                                        "chains:\n  - [5.0, 10.0]\n")
    res = run_cli(["report", "--sweeps", sweeps, "-o", "rep", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "rep" / "climbs.h5") as h5:
        assert h5.attrs["family"] == "climb" and h5.attrs["verified"]
        assert list(h5["summary/value"][()]) == [5.0, 10.0]
        assert h5["summary/verified"].dtype == bool and all(h5["summary/verified"][()])
        assert h5["summary/value"].attrs["units"] == "m"
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "Climbs (not in the paper): the plans fly" in text
    assert "figures/climbs-trajectory.png" in text and "figures/climbs-flown.png" in text
