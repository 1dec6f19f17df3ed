"""How a solve starts (solve/ocp_solver.py): from an optimum with its multipliers (WARM_START,
the exact stage after the L-BFGS one of a delayed solve) IPOPT stays there in a few
iterations, where a cold start from the same point restarts the barrier; every start from an
optimum ends at that optimum. A 20-interval 10 m dive: ~2 s."""

import pytest

from supercav_cli import api


@pytest.fixture(scope="module")
def dive(model_config, model, trim85):
    # interpreted derivatives: a 20-interval dive solves faster than its blocks compile
    mcfg, src = api.load_maneuver("dive", overrides={"grid.intervals": (20, "test"),
                                                     "compiled_code.enabled": (False, "test")},
                                  cfg=model_config)
    (run,) = api.run_family(model_config, model, mcfg, src, [10.0], trim_result=trim85)
    assert run.converged
    return run.solver, run.solution


def test_a_warm_start_from_an_optimum_stays_there(dive):
    solver, opt = dive
    cold = solver.solve_from(opt.nlp.x)
    warm = solver.solve_from(opt.nlp.x, multipliers=(opt.nlp.lam_x, opt.nlp.lam_g))
    assert cold.success and warm.success
    # measured: 3 iterations warm, 17 cold (the cold start pushes the point off its bounds
    # and starts the barrier at mu = 0.1)
    assert warm.nlp.iterations <= 5 < cold.nlp.iterations, (warm.nlp.iterations,
                                                            cold.nlp.iterations)
    assert warm.nlp.objective == pytest.approx(opt.nlp.objective, rel=1e-7)


@pytest.mark.parametrize("kwargs", [{"near": True}, {"quasi_newton": True},
                                    {"quasi_newton": True, "near": True}],
                         ids=["near", "l-bfgs", "l-bfgs near"])
def test_every_start_from_an_optimum_ends_at_it(dive, kwargs):
    solver, opt = dive
    sol = solver.solve_from(opt.nlp.x, **kwargs)
    assert sol.success, sol.status
    assert sol.nlp.objective == pytest.approx(opt.nlp.objective, rel=1e-7)
    assert sol.t_final == pytest.approx(opt.t_final, rel=1e-7)
