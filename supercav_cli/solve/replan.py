"""Re-planning: the built NLP of a maneuver solved again from a new initial state.

A receding (shrinking) horizon: ``elapsed`` seconds into the plan, the vehicle is at a
measured state with its actuators at some positions; the rest of the maneuver is solved as a
maneuver of its own, with the same end condition, from there. Nothing is built again: only
the numbers the NLP reads at every solve change (the initial state's bounds, the control held
before the start, the terminal functions' parameters for a moving target), and IPOPT starts
from the last plan shifted by the elapsed time (a point near an optimum: a small first
barrier, solve/ocp_solver.NEAR_OPTIMUM).
"""

from dataclasses import dataclass

import numpy as np

from supercav_cli.problem.trajectory import Trajectory


@dataclass
class Replan:
    solution: object  # OcpSolution of the rest of the maneuver (its time from the re-plan)
    elapsed: float  # s into the original plan when its state was measured
    wall_time: float  # s, the solve
    iterations: int

    @property
    def success(self):
        return self.solution.success


def shifted(trajectory, elapsed):
    """The part of a trajectory after ``elapsed`` seconds, as a trajectory of its own (time
    from 0), sampled at the same normalized points: the start of the next solve."""
    t_final = trajectory.t_final - elapsed
    if not t_final > 0:
        raise ValueError(f"nothing left of a {trajectory.t_final:g} s plan after {elapsed:g} s")
    s = np.asarray(trajectory.s, float)
    old = (elapsed + s * t_final) / trajectory.t_final
    knots = np.asarray(trajectory.control_s, float)
    old_knots = (elapsed + knots * t_final) / trajectory.t_final
    return Trajectory(t_final, s, trajectory.states_at(old), trajectory.control_layout, knots,
                      trajectory.controls_at(old_knots), trajectory.intervals)


class Replanner:
    """Re-solves ``solver`` (an OcpSolver, kept built) from measured states.

    ``shift_parameters(p, elapsed)`` gives the terminal functions' parameters for a start
    ``elapsed`` seconds later (a target that moved on; None: the parameters stay)."""

    def __init__(self, solver, plan, shift_parameters=None, max_iter=50):
        self.solver, self.plan, self.max_iter = solver, plan, max_iter
        ocp = solver.problem.ocp
        self._parameters = np.array(ocp.parameters, float)
        self._shift = shift_parameters
        self.last = plan  # the newest plan, in its own time (from its re-plan)
        self.last_elapsed = 0.0

    def reset(self):
        """Start again from the stored plan (a new flight)."""
        self.last, self.last_elapsed = self.plan, 0.0

    def solve(self, state, elapsed, controls=None):
        """A Replan of the rest of the maneuver from ``state`` (the vehicle ``elapsed`` s
        into the original plan), the actuators at ``controls`` (held before the start: the
        rate bounds and cost of the first interval see them)."""
        ocp = self.solver.problem.ocp
        state = np.asarray(state, float)
        ocp.initial_lower, ocp.initial_upper = state.copy(), state.copy()
        if controls is not None and ocp.control_before is not None:
            ocp.control_before = np.asarray(controls, float)
        if self._shift is not None:
            ocp.parameters = self._shift(self._parameters, elapsed)
        guess = shifted(self.last, elapsed - self.last_elapsed)
        guess = guess.replace(states=np.vstack([state, guess.states[1:]]))
        solution = self.solver.solve(guess, max_iter=self.max_iter, near=True)
        if solution.success:
            self.last, self.last_elapsed = solution.trajectory, elapsed
        return Replan(solution, elapsed, solution.nlp.wall_time, solution.nlp.iterations)
