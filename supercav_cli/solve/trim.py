"""Solve the trim NLP of problem/trim.py with IPOPT."""

import math

from supercav_cli.problem.trim import TrimNotFound, planing, trim_problem, trim_result
from supercav_cli.solve.ipopt import NlpSolver, ipopt_options


def solve_trim(model, speed, yaw=0.0, extra_condition="least_deflection", max_pitch=None,
               solver_options=None, allow_planing=False):
    """The TrimResult at ``speed`` and ``yaw``; raises problem.trim.TrimNotFound.

    The trim NLP leaves the transom free. When IPOPT finds a trim that planes on the cavity
    wall and ``allow_planing`` is off (config trim.planing: forbid), the NLP is solved again
    with the transom kept off the wall; if that has no solution, no trim exists. (At 20-25 m/s
    the free NLP finds a planing trim with the nose 4 deg up and the transom 0.1 m into the
    wall on some machines and calls it infeasible on others: the IPOPT path decides.) Only
    that second solve carries the constraint, so a trim clear of the wall is computed as
    before, to the last digit."""
    options = ipopt_options(**(solver_options or {}))
    free = trim_problem(model, speed, yaw, extra_condition, max_pitch)
    result = solve_trim_problem(model, free, options, speed, yaw)
    if allow_planing or not planing(result):
        return result
    clear = trim_problem(model, speed, yaw, extra_condition, max_pitch, no_contact=True)
    try:
        return solve_trim_problem(model, clear, options, speed, yaw)
    except TrimNotFound as exc:
        raise TrimNotFound(
            f"no level trim at {speed:g} m/s clear of the cavity wall: the only one found "
            f"planes on it (transom {result.transom_immersion:.3g} m into the wall, pitch "
            f"{math.degrees(result.pitch):.3g} deg, positive nose down; config trim.planing: "
            f"allow accepts it); kept off the wall, IPOPT ended {exc.status} after "
            f"{exc.iterations} iterations", exc.status, exc.iterations) from exc


def solve_trim_problem(model, problem, options, speed, yaw=0.0):
    """The TrimResult of one trim NLP (problem/trim.py TrimProblem) solved with IPOPT
    ``options``; raises TrimNotFound."""
    res = NlpSolver(problem.nlp, options).solve(problem.x0, problem.lbx, problem.ubx,
                                                problem.lbg, problem.ubg)
    return trim_result(model, problem, res, speed, yaw)
