"""The paper's continuation (solve/continuation.py) on a stand-in problem: which values it
tries, in which order, from which base, and where it stops. A step that fails is halved
until it drops below min_step; each success seeds the next step and restores the full step."""

from dataclasses import dataclass, field

import pytest

from supercav_cli.solve.continuation import continuation


@dataclass
class Nlp:
    iterations: int = 7
    wall_time: float = 0.5


@dataclass
class Solution:
    value: float
    success: bool
    status: str = "Solve_Succeeded"
    t_final: float = 1.0
    nlp: Nlp = field(default_factory=Nlp)


class Family:
    """solve_at for continuation(): records (value, base value) and fails where told."""

    def __init__(self, fails=lambda value, base_value: False):
        self.calls, self.fails = [], fails

    def __call__(self, value, base, base_value):
        self.calls.append((value, None if base is None else base.value, base_value))
        ok = not self.fails(value, base_value)
        return Solution(value, ok, "Solve_Succeeded" if ok else "Infeasible_Problem_Detected")


def test_first_step_then_full_steps_to_the_target():
    fam = Family()
    sol, stages, reached = continuation(fam, 50.0, 0.0, 10.0, 20.0, 1.0)
    # the shipped dive's schedule: first step 10 m, then 20 m steps, the last one shortened
    assert [c[0] for c in fam.calls] == [10.0, 30.0, 50.0]
    assert [c[1:] for c in fam.calls] == [(None, 0.0), (10.0, 10.0), (30.0, 30.0)]
    assert reached == 50.0 and sol.value == 50.0 and sol.success
    assert [s.value for s in stages] == [10.0, 30.0, 50.0]
    assert all(s.success and s.iterations == 7 for s in stages)


def test_the_last_step_is_shortened_to_land_on_the_target():
    fam = Family()
    continuation(fam, 45.0, 0.0, 10.0, 20.0, 1.0)
    assert [c[0] for c in fam.calls] == [10.0, 30.0, 45.0]


def test_a_failed_step_is_halved_and_the_full_step_comes_back_after_a_success():
    fam = Family(fails=lambda v, b: v - b > 12.0)  # only steps of at most 12 converge
    sol, stages, reached = continuation(fam, 50.0, 0.0, 10.0, 20.0, 1.0)
    tried = [c[0] for c in fam.calls]
    # 10 ok; 30 fails, 20 ok (half of 20); 40 fails, 30 ok; 50 fails, 40 ok; 50 ok
    assert tried == [10.0, 30.0, 20.0, 40.0, 30.0, 50.0, 40.0, 50.0]
    assert [s.success for s in stages] == [True, False, True, False, True, False, True, True]
    assert reached == 50.0 and sol.success
    # a failed trial never becomes a base
    assert all(base in (None, 10.0, 20.0, 30.0, 40.0) for _, base, _ in fam.calls)


def test_it_stops_below_min_step_with_the_last_converged_value():
    fam = Family(fails=lambda v, b: v > 25.0)  # nothing beyond 25 converges
    sol, stages, reached = continuation(fam, 50.0, 0.0, 10.0, 20.0, 4.0)
    tried = [c[0] for c in fam.calls]
    # 10 ok (full step 20 next); 30 fails; 20 ok (half); 40 fails, 30 fails (step 5);
    # 25 ok (full step again); 45, 35, 30 fail (20, 10, 5); the step 2.5 is below min_step 4
    assert tried == [10.0, 30.0, 20.0, 40.0, 30.0, 25.0, 45.0, 35.0, 30.0]
    assert reached == 25.0
    assert not sol.success and sol.value == 30.0  # the last trial is returned, flagged failed
    assert stages[-1].status == "Infeasible_Problem_Detected"


def test_downwards_and_from_a_given_base():
    fam = Family()
    base = Solution(90.0, True)
    _, stages, reached = continuation(fam, 10.0, 90.0, 5.0, 30.0, 1.0, base=base)
    # with a base the first step is a full step (its solution is no kinematic guess)
    assert [c[0] for c in fam.calls] == [60.0, 30.0, 10.0]
    assert fam.calls[0][1:] == (90.0, 90.0)
    assert reached == 10.0 and [s.value for s in stages] == [60.0, 30.0, 10.0]


def test_every_stage_is_reported_as_it_ends():
    heard = []
    fam = Family(fails=lambda v, b: v - b > 12.0)
    _, stages, _ = continuation(fam, 50.0, 0.0, 10.0, 20.0, 1.0, on_stage=heard.append)
    assert heard == stages
    assert [s.value for s in heard] == [c[0] for c in fam.calls]


@pytest.mark.parametrize("target", [0.0])
def test_a_target_at_the_start_is_one_zero_step(target):
    fam = Family()
    _, stages, reached = continuation(fam, target, 0.0, 10.0, 20.0, 1.0)
    assert fam.calls == [(0.0, None, 0.0)] and reached == 0.0 and len(stages) == 1
