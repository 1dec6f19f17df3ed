"""Mesh refinement until the plan flies, and the verified flag both ways."""

import numpy as np
import pytest

from supercav_cli import api

from helpers.checks import check_run

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def setup(model_config, model, trim85):
    return model_config, model, trim85


def test_refinement_brings_an_under_resolved_dive_below_tolerance(setup):
    cfg, model, tr = setup
    # 6 Radau intervals for a 10 m dive (the continuation on the paper's 40-interval midpoint)
    mcfg, src = api.load_maneuver("dive", None, {"grid.intervals": (6, "x"),
                                                 "continuation.intervals": (40, "x"),
                                                 "dive.depth": (10.0, "x")})
    run = api.run_maneuver(cfg, model, mcfg, src, trim_result=tr)
    steps = run.refinement
    first, last = steps[0], steps[-1]
    print([(s.mesh.n, s.check.max_position_error, s.check.max_rate_error, s.check.verified)
           for s in steps])
    assert not first.check.verified  # 6 intervals do not fly within the tolerances
    assert first.mesh.n == 6 and len(steps) >= 2
    assert last.check.verified and run.verified and last.mesh is run.solution.mesh
    assert last.mesh.n > first.mesh.n
    # every refined mesh keeps the nodes of the mesh it refines (intervals are split)
    for a, b in zip(steps, steps[1:]):
        assert np.all(np.isin(np.round(a.mesh.nodes, 12), np.round(b.mesh.nodes, 12)))
    assert last.check.max_rate_error < first.check.max_rate_error
    assert first.max_local_error > mcfg.mesh.tolerance  # why it was refined
    check_run(run, model)


def test_no_refinement_when_switched_off(setup):
    cfg, model, tr = setup
    mcfg, src = api.load_maneuver("dive", None, {"grid.intervals": (6, "x"),
                                                 "continuation.intervals": (40, "x"),
                                                 "dive.depth": (10.0, "x"),
                                                 "mesh.max_refinements": (0, "x")})
    run = api.run_maneuver(cfg, model, mcfg, src, trim_result=tr)
    assert run.converged and not run.verified and len(run.refinement) == 1
    check_run(run, model, flies=False)
    assert run.verification.failures()  # says why, in words
    assert all(" > " in f or "allowed" in f for f in run.verification.failures())


def test_paper_scheme_converges_but_its_plan_does_not_fly(setup):
    # the paper's midpoint rule on its 80-interval grid: the 50 m dive converges (its optimum
    # pinned, the first release's) but flown with its stored controls the pitch rate rings
    cfg, model, tr = setup
    path = api.package_config("maneuvers/paper/dive.yaml")
    mcfg, src = api.load_maneuver("dive", path)
    run = api.run_maneuver(cfg, model, mcfg, src, trim_result=tr)
    assert run.converged and not run.verified
    assert run.solution.t_final == pytest.approx(2.5559121, abs=2e-6)
    assert run.solution.nlp.objective == pytest.approx(6.5635078, abs=2e-6)
    failures = run.verification.failures()
    assert any(f.startswith("flown body rate error") for f in failures), failures
    assert run.verification.max_rate_error > 0.5  # ~0.67 rad/s of ringing
    check_run(run, model, flies=False)
