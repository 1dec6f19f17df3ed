"""The delayed (Logvinovich) cavity in the transcription (issue 14, configs/delayed.yaml): the
shipped dive solves with the cavity's memory, flies by the delay-differential flight, and
keeps the transom off the delayed cavity -- checked by the independent closest-point
evaluation of model/memory.py, not by the NLP's own rows; `supercav verify` re-flies it."""

import h5py
import pytest

from supercav_cli import api, results
from supercav_cli.config.loader import package_config
from supercav_cli.model.memory import delayed_cavity, trajectory_history
from supercav_cli.run import strategies
from supercav_cli.solve.verify import Simulator, flight_check

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def dive():
    cfg, model = api.load_model(package_config("delayed.yaml"))
    tr = api.trim(cfg, model)
    # interpreted derivatives: compiling the larger memory blocks costs more than it saves
    # in one solve (the test's own compile cache starts empty)
    mcfg, src = api.load_maneuver("dive", overrides={"compiled_code.enabled": (False, "test")},
                                  cfg=cfg)
    (run,) = api.run_family(cfg, model, mcfg, src, [50.0], trim_result=tr)
    return cfg, model, tr, mcfg, run


def test_the_delayed_dive_flies_and_keeps_off_the_delayed_cavity(dive):
    _, model, tr, mcfg, run = dive
    assert run.converged and run.verified, run.verification.failures()
    assert run.solver.problem.memory_map is not None  # solved with the memory links
    assert type(run.solver.problem.scheme).__name__ == "Radau"
    sol = run.solution
    cav = delayed_cavity(model, sol.time, trajectory_history(sol.trajectory, tr.state,
                                                             tr.controls))
    margin = mcfg.no_contact.margin
    # the NLP's section (formed L/V ago) and the exact closest-point one differ by O(L^2 k^2)
    assert cav.min_clearance >= margin - 1e-3, cav.min_clearance
    assert cav.min_clearance <= margin + 1e-3  # the constraint is active: it is the limit
    # with the quasi-steady cavity the same plan would be in contact: memory matters here
    assert cav.quasi_steady_min_clearance < 0


def test_the_delayed_dive_duration_is_pinned(dive):
    """Measured when the model was added: 2.5570 s (quasi-steady: 2.5589 s); 0.2 %."""
    assert dive[4].solution.t_final == pytest.approx(2.5570, rel=2e-3)


def test_the_stored_delayed_plan_is_re_flown_with_its_memory(dive, tmp_path):
    """`supercav verify`'s code path on the written file: the model is rebuilt from the stored
    config (memory: delayed), so the flight is the delay-differential one and agrees with the
    solve's own flight check; the quasi-steady flight of the same controls would not fly."""
    cfg, model, _, _, run = dive
    path = tmp_path / "d.h5"
    results.write_maneuver(path, cfg, model, run, "test")
    with h5py.File(path) as h5:  # the file says how its flight was made
        assert "delay-differential" in h5["verification"].attrs["method"]
    check = results.verify_file(path)
    assert check.verified, check.failures()
    assert check.max_position_error == pytest.approx(run.verification.max_position_error,
                                                     rel=1e-3, abs=1e-7)
    quasi = flight_check(run.solution.trajectory, Simulator(model.dynamics, 1e-9),
                         run.verification.tolerances)
    assert not quasi.verified  # the memory is what makes this plan fly


def test_a_failed_delayed_solve_is_retried_with_the_margin_relaxed_first(dive, monkeypatch):
    """run.strategies.margin_in_steps (the delayed 60 deg intercept's route): when the
    delayed solve from the quasi-steady optimum fails (forced here: one iteration), the
    problem is solved with the no-contact margin at 0 and then with the file's margin from
    that optimum. It must end at the file's margin, on the optimum the direct solve found
    (the margin is active in this dive, so the relaxed optimum is another one), with the
    file's config back in place and the iterations of every solve counted."""
    cfg, model, tr, mcfg, run = dive
    fam = api.FamilySolver(model, tr, mcfg, "test")
    fam.maneuver.set_parameter(50.0)
    real_delayed, real_qs = strategies.delayed_solve, strategies.quasi_steady_first
    calls, iterations = [], []

    def delayed_solve(self, solver, guess, near=False):
        first = not calls
        calls.append((self.mcfg.no_contact.margin, near))
        sol = solver.solve(guess, max_iter=1) if first else \
            real_delayed(self, solver, guess, near=near)
        iterations.append(sol.nlp.iterations)
        calls[-1] += (sol.success, sol.t_final)
        return sol

    def quasi_steady_first(self, mesh, guess):
        out = real_qs(self, mesh, guess)
        iterations.append(out[1][0])
        return out

    monkeypatch.setattr(strategies, "delayed_solve", delayed_solve)
    monkeypatch.setattr(strategies, "quasi_steady_first", quasi_steady_first)
    fam._stage(final=True)
    _, sol = fam.solve_final(fam.next_mesh, run.step_solution.trajectory)
    margin = mcfg.no_contact.margin
    assert margin > 0
    assert [c[:3] for c in calls] == [(margin, False, False), (0.0, False, True),
                                      (margin, True, True)]
    assert sol.success
    assert fam.mcfg.no_contact.margin == margin  # the file's config is back
    assert sol.t_final == pytest.approx(run.solution.t_final, rel=1e-5)
    # the relaxed optimum is faster (the margin is active): a result taken from it would fail
    assert calls[1][3] < run.solution.t_final * (1 - 1e-4)
    cav = delayed_cavity(model, sol.time, trajectory_history(sol.trajectory, tr.state,
                                                             tr.controls))
    assert cav.min_clearance >= margin - 1e-3, cav.min_clearance
    # two quasi-steady and three delayed solves, all counted
    assert len(iterations) == 5 and sol.nlp.iterations == sum(iterations)
