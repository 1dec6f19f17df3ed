"""The refinement loop (solve/refine.refine_until_verified) on stand-in solutions whose
flights and per-interval errors are set by hand: when it stops, what it refines, the
tolerance lowered when nothing is above it, the failed re-solve that keeps the last good
plan. (Mesh.refine itself: tests/unit/test_mesh.py; real plans: tests/problem.)"""

from dataclasses import dataclass, field

import numpy as np
import pytest

from supercav_cli.solve import refine
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.refine import RefinementSettings, refine_until_verified


@dataclass
class Check:
    verified: bool
    finite: bool = True
    max_position_error: float = 0.0
    max_attitude_error_deg: float = 0.0
    max_velocity_error: float = 0.0
    max_rate_error: float = 0.0


@dataclass
class Nlp:
    iterations: int = 11


@dataclass
class Plan:
    """A solution on ``mesh``: its flight check and its intervals' own flown errors."""

    mesh: Mesh
    check: Check
    errors: np.ndarray
    success: bool = True
    nlp: Nlp = field(default_factory=Nlp)

    @property
    def time(self):
        return np.zeros(int(self.mesh.degrees.sum()) + 1)

    @property
    def trajectory(self):
        return self


@pytest.fixture(autouse=True)
def stand_in_flights(monkeypatch):
    monkeypatch.setattr(refine, "flight_check", lambda trajectory, *a, **k: trajectory.check)
    monkeypatch.setattr(refine, "local_errors", lambda trajectory, *a, **k: trajectory.errors)


def settings(**kw):
    return RefinementSettings(**{"max_refinements": 5, "tolerance": 0.1, "min_degree": 3,
                                 "max_degree": 3, "max_intervals": 400, **kw})


class Solver:
    """solve_on for the loop: a plan on the new mesh that flies once it has ``flies_at``
    intervals (or never), each interval's error ``error``; records the meshes asked for."""

    def __init__(self, flies_at=None, error=0.05, fail=False):
        self.meshes, self.flies_at, self.error, self.fail = [], flies_at, error, fail

    def __call__(self, mesh, guess):
        self.meshes.append(mesh)
        ok = self.flies_at is not None and mesh.n >= self.flies_at
        return Plan(mesh, Check(ok), np.full(mesh.n, self.error), success=not self.fail)


def start(errors, verified=False, finite=True):
    mesh = Mesh.uniform(len(errors), 3)
    return Plan(mesh, Check(verified, finite), np.asarray(errors, float))


def test_a_plan_that_flies_is_not_refined():
    solver = Solver()
    first = start([9.0, 9.0], verified=True)
    sol, check, steps = refine_until_verified(first, solver, None, settings(), None)
    assert sol is first and check.verified and solver.meshes == []
    assert len(steps) == 1 and np.isnan(steps[0].max_local_error)


def test_only_the_intervals_above_the_tolerance_are_split():
    solver = Solver(flies_at=5)
    first = start([0.05, 0.5, 0.05, 0.05])
    sol, check, steps = refine_until_verified(first, solver, None, settings(), None)
    # interval 1: error 5x the tolerance needs ceil(log 5 / log 3) = 2 more points; degree 5
    # is above max_degree 3, so it is split into max(ceil(5 / 3), 2) = 2 intervals
    (mesh,) = solver.meshes
    np.testing.assert_allclose(mesh.nodes, [0, 0.25, 0.375, 0.5, 0.75, 1.0])
    assert check.verified and sol.mesh is mesh
    assert len(steps) == 2 and steps[0].max_local_error == 0.5
    assert steps[1].iterations == 11 and steps[1].points == 16


def test_a_higher_degree_where_max_degree_allows():
    solver = Solver(flies_at=1)
    first = start([0.05, 0.25])
    refine_until_verified(first, solver, None, settings(max_degree=6), None)
    # 2.5x the tolerance: ceil(log 2.5 / log 3) = 1 more point, degree 4 <= 6: not split
    (mesh,) = solver.meshes
    assert mesh.n == 2 and list(mesh.degrees) == [3, 4]


def test_the_tolerance_is_lowered_tenfold_when_nothing_is_above_it():
    solver = Solver(flies_at=4)
    first = start([0.05, 0.02])  # under 0.1, yet the whole flight misses
    refine_until_verified(first, solver, None, settings(), None)
    # at 0.01 both are above: 5x and 2x the tolerance, each split in two
    (mesh,) = solver.meshes
    assert mesh.n == 4


def test_it_stops_after_max_refinements():
    solver = Solver(flies_at=None, error=1.0)
    first = start([1.0, 1.0])
    sol, check, steps = refine_until_verified(first, solver, None,
                                              settings(max_refinements=2), None)
    assert len(solver.meshes) == 2 and not check.verified and len(steps) == 3
    assert solver.meshes[1].n > solver.meshes[0].n > 2  # each mesh refines the last one


def test_a_failed_re_solve_keeps_the_last_converged_plan():
    solver = Solver(fail=True)
    first = start([1.0, 0.05])
    sol, check, steps = refine_until_verified(first, solver, None, settings(), None)
    assert sol is first and check is first.check and not check.verified
    assert len(solver.meshes) == 1 and steps[-1].success is False


def test_a_non_finite_flight_is_not_refined():
    solver = Solver()
    first = start([np.nan, 1.0], finite=False)
    _, check, steps = refine_until_verified(first, solver, None, settings(), None)
    assert solver.meshes == [] and len(steps) == 1 and not check.finite


def test_max_intervals_caps_the_mesh():
    solver = Solver(flies_at=None, error=1.0)
    first = start([1.0, 1.0, 1.0])
    refine_until_verified(first, solver, None, settings(max_intervals=4, max_refinements=3),
                          None)
    assert all(m.n <= 4 for m in solver.meshes)
    assert len(solver.meshes) == 1  # the capped mesh cannot grow again: the loop ends
