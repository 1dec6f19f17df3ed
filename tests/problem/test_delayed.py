"""The delayed (Logvinovich) cavity in the transcription (issue 14, configs/delayed.yaml): the
shipped dive solves with the cavity's memory, flies by the delay-differential flight, and
keeps the transom off the delayed cavity -- checked by the independent closest-point
evaluation of model/memory.py, not by the NLP's own rows; `supercav verify` re-flies it."""

import h5py
import pytest

from supercav_cli import api, results
from supercav_cli.config.loader import package_config
from supercav_cli.model.memory import delayed_cavity, trajectory_history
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
