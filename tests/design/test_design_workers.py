"""`supercav design --workers`: the legs' warm re-solves in worker processes are the same
solves as in one process (slow: two designs of a small two-leg mission)."""

import numpy as np
import pytest
from helpers.cli import maneuver_file

pytestmark = pytest.mark.slow


def test_two_workers_give_the_design_of_one(tmp_path):
    from supercav_cli.design.run import run_design

    maneuver_file(tmp_path, "small.yaml", **{"grid.intervals": 6, "continuation.intervals": 10,
                                             "compiled_code.enabled": False})
    path = tmp_path / "two-legs.yaml"
    path.write_text(
        "variables:\n"
        "  - {key: vehicle.fins.span, min: 0.22, max: 0.28, scale: 0.01}\n"
        "mission:\n"
        "  - {maneuver: small.yaml, name: three, set: {dive.depth: 3.0}}\n"
        "  - {maneuver: small.yaml, name: five, set: {dive.depth: 5.0}, weight: 0.5}\n"
        "optimizer: {max_iterations: 4, tolerance: 1.0e-6}\n")
    one, serial = run_design(path, workers=1)
    two, parallel = run_design(path, workers=2)
    assert serial.parallel_solves == 0 and parallel.parallel_solves >= 2 * 3
    assert two.evaluations == one.evaluations
    np.testing.assert_array_equal(two.optimum.values, one.optimum.values)
    np.testing.assert_allclose(two.optimum.durations(), one.optimum.durations(), rtol=1e-12)
    for (_, a, ja), (_, b, jb) in zip(one.history, two.history):
        np.testing.assert_array_equal(a, b)
        assert ja == pytest.approx(jb, rel=1e-12)
    np.testing.assert_allclose(two.sensitivities.gradient, one.sensitivities.gradient,
                               rtol=1e-9)
