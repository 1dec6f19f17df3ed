"""`sweep --resume` keeps what is stored and continues each chain from its last stored case,
seeded by that case's stored plan (issue 12): nothing saved is solved again."""

import h5py
import numpy as np
import pytest

from supercav_cli.sweep import run_sweep

SWEEP = """\
family: dive
parameter: depth
settings: {{grid.intervals: 6, continuation.intervals: 10, compiled_code.enabled: false}}
chains: [{chain}]
"""


def stored(path):
    with h5py.File(path, "r") as h5:
        return {n: (h5[n]["states/z"][()].copy(), float(h5[n]["solver"].attrs["wall_time"]))
                for n in h5 if n.startswith("case_")}


@pytest.mark.slow  # solves through the CLI, several times
def test_resume_keeps_stored_cases_and_continues_from_the_last(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(SWEEP.format(chain="[2.0, 3.0]"))
    out = tmp_path / "s.h5"
    rows, _ = run_sweep(sweep, out)
    assert sorted(rows) == ["case_000", "case_001"]
    before = stored(out)
    # the chain grows by one value: a resume solves only that one
    sweep.write_text(SWEEP.format(chain="[2.0, 3.0, 4.0]"))
    said = []
    rows, _ = run_sweep(sweep, out, resume=True, on_resume=said.append)
    assert said == ["resume: 2 of 3 cases stored and kept (case_000, case_001); 1 chain "
                    "continues from its last stored case"]
    after = stored(out)
    assert sorted(after) == ["case_000", "case_001", "case_002"]
    for name in ("case_000", "case_001"):  # untouched: the same plan, the same solve time
        np.testing.assert_array_equal(after[name][0], before[name][0])
        assert after[name][1] == before[name][1]
    with h5py.File(out, "r") as h5:
        steps = h5["case_002/solver/continuation"][()]
        # from the stored 3 m plan: one step to 4 m (from the trim: 10 m first step, 4 m)
        assert steps.shape[0] == 1 and steps[0, 0] == 4.0, steps
        assert h5.attrs["converged"] and h5.attrs["cases_done"] == 3
        z = h5["case_002/states/z"][()]
        assert abs(z[0] - z[-1] - 4.0) < 1e-5
    # everything stored: a resume does nothing
    rows, _ = run_sweep(sweep, out, resume=True, on_resume=said.append)
    assert said[-1].startswith("resume: 3 of 3 cases stored and kept")
    assert stored(out)["case_002"][1] == after["case_002"][1]


FAILING = """\
family: dive
parameter: final_time.max
settings: {{dive.depth: 3.0, grid.intervals: 6, continuation.intervals: 10,
            compiled_code.enabled: false, solver.max_iter: 60, final_time.guess: 0.21}}
{after}chains: [[3.0, 0.22, 2.5]]
"""


@pytest.mark.slow  # three sweeps of three small dives
def test_a_failed_case_does_not_end_its_chain_and_a_resume_solves_only_it(tmp_path):
    # the 3 m dive takes 1.28 s: a final-time bound of 0.22 s cannot be met
    sweep = tmp_path / "s.yaml"
    sweep.write_text(FAILING.format(after=""))
    out = tmp_path / "s.h5"
    rows, _ = run_sweep(sweep, out)
    assert [rows[n]["converged"] for n in sorted(rows)] == [True, False, True]
    assert rows["case_002"]["verified"]
    # the same optimum: the maneuver's final time T of both 3 m dives
    t_final = {name: row["duration_s"] for name, row in rows.items()}
    assert t_final["case_002"] == pytest.approx(t_final["case_000"], abs=1e-6)
    with h5py.File(out, "r") as h5:
        assert not h5.attrs["converged"] and h5.attrs["cases_done"] == 3
        # the case after the failure went on from the 3 s case's step (one step to 2.5 s),
        # not from the failed case's iterate
        steps = h5["case_002/solver/continuation"][()]
        assert steps.shape[0] == 1 and steps[0, 0] == 2.5, steps
    before = stored(out)
    said = []
    rows, _ = run_sweep(sweep, out, resume=True, on_resume=said.append)
    assert said == ["resume: 2 of 3 cases stored and kept (case_000, case_002); 1 chain "
                    "continues from its last stored case"]
    after = stored(out)
    for name in ("case_000", "case_002"):  # kept: the same solve time
        assert after[name][1] == before[name][1]
    assert after["case_001"][1] != before["case_001"][1]  # solved again (and fails again)
    assert not rows["case_001"]["converged"]
    # after_failure: stop is the old behaviour: the failure ends its chain
    sweep.write_text(FAILING.format(after="after_failure: stop\n"))
    rows, _ = run_sweep(sweep, out, overwrite=True)
    assert sorted(rows) == ["case_000", "case_001"] and not rows["case_001"]["converged"]
