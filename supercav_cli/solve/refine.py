"""Mesh refinement until the plan flies.

The loop (as in GPOPS-II and dymos' grid refinement, with the acceptance of this project):

1. fly the solution (solve/verify.py); if it stays within the tolerances and meets its end
   condition, stop: the plan is verified;
2. otherwise estimate the error of every mesh interval by flying it alone from its planned
   start (``verify.local_errors``: its largest error as a fraction of the tolerances);
3. refine the intervals above ``tolerance`` (``Mesh.refine``: raise the degree or split); if
   none is above it while the flight still misses, lower the tolerance tenfold and retry;
4. re-solve on the new mesh from the solution interpolated onto it, and repeat, at most
   ``max_refinements`` times.

A re-solve that fails ends the loop with the last converged solution (not verified).
"""

import time
from dataclasses import dataclass

import numpy as np

from supercav_cli.solve.verify import flight_check, local_errors

TOLERANCE_FLOOR = 1e-12  # the tolerance is never lowered below this


@dataclass(frozen=True)
class RefinementSettings:
    max_refinements: int = 5
    tolerance: float = 0.1  # an interval's own flown error, as a fraction of the tolerances
    min_degree: int = 3
    max_degree: int = 3
    max_intervals: int = 400


@dataclass
class RefinementStep:
    mesh: object
    points: int
    iterations: int  # IPOPT iterations of the solve on this mesh (0 for the first mesh)
    solve_time: float  # s, of that solve including the NLP build
    max_local_error: float  # of the mesh before refinement (NaN when not estimated)
    check: object  # verify.FlightCheck
    success: bool = True

    def row(self):
        c = self.check
        return (self.mesh.n, self.points, int(self.mesh.degrees.min()),
                int(self.mesh.degrees.max()), self.iterations, self.solve_time,
                self.max_local_error, c.max_position_error, c.max_attitude_error_deg,
                c.max_velocity_error, c.max_rate_error, float(c.verified), float(self.success))


ROW_COLUMNS = ("intervals", "points", "min_degree", "max_degree", "iterations", "solve_time",
               "max_local_error", "position_error", "attitude_error_deg", "velocity_error",
               "rate_error", "verified", "converged")
ROW_UNITS = ("1", "1", "1", "1", "1", "s", "1", "m", "deg", "m/s", "rad/s", "1", "1")


def refine_until_verified(solution, solve_on, simulator, settings, tolerances,
                          end_condition=None, first_iterations=0, first_time=0.0, path=None):
    """(solution, flight check, steps). ``solve_on(mesh, guess_trajectory)`` solves the
    problem on another mesh; the first step describes ``solution`` itself."""
    check = flight_check(solution.trajectory, simulator, tolerances, end_condition, path)
    steps = [RefinementStep(solution.mesh, len(solution.time), first_iterations, first_time,
                            float("nan"), check)]
    tol = settings.tolerance
    for _ in range(settings.max_refinements):
        if check.verified or not check.finite:
            break
        errors = local_errors(solution.trajectory, simulator, tolerances)
        steps[-1].max_local_error = float(np.max(errors))
        mesh = solution.mesh.refine(errors, tol, settings.min_degree, settings.max_degree,
                                    settings.max_intervals)
        while mesh.same_as(solution.mesh) and tol > TOLERANCE_FLOOR:
            tol /= 10
            mesh = solution.mesh.refine(errors, tol, settings.min_degree,
                                        settings.max_degree, settings.max_intervals)
        if mesh.same_as(solution.mesh):
            break  # nothing left to refine within max_intervals
        start = time.perf_counter()
        new = solve_on(mesh, solution.trajectory)
        spent = time.perf_counter() - start
        if not new.success:
            failed = flight_check(new.trajectory, simulator, tolerances, end_condition, path)
            steps.append(RefinementStep(mesh, len(new.time), new.nlp.iterations, spent,
                                        float("nan"), failed, success=False))
            break
        solution = new
        check = flight_check(solution.trajectory, simulator, tolerances, end_condition, path)
        steps.append(RefinementStep(mesh, len(solution.time), new.nlp.iterations, spent,
                                    float("nan"), check))
    return solution, check, steps
