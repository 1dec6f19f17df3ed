"""The delayed-cavity route of a target solve: how the delayed (Logvinovich) problem is reached
on a mesh, and the fallbacks tried when the direct solve fails.

The delayed NLP links every point to the cavity's past (solve/memory.py), which makes it much
harder for IPOPT than the quasi-steady one from a guess that is not already near its optimum.
``solve_delayed`` therefore

1. solves the quasi-steady problem on the same mesh and scheme first (``quasi_steady_first``;
   skipped when the guess already is a delayed optimum, a refinement), so the delayed solve
   starts where the two problems differ only by the memory;
2. solves the delayed problem from there (``delayed_solve``: L-BFGS first, then the exact
   Hessian);
3. on a failure tries ``FALLBACKS`` in their order, each from the same start, until one
   converges (docs/solver.md lists them in the same order, with the cases that need them);
4. re-solves on the solution's own map of the delayed queries while they moved out of the
   map the NLP was built on (at most ``MEMORY_RESOLVES`` times).

The iterations and time of every solve are carried by the returned solution. A strategy here
only decides what to solve from where; the NLPs are the FamilySolver's (run/family_solver.py).
"""

from dataclasses import dataclass
from typing import Callable

from supercav_cli.run.values import with_value
from supercav_cli.solve.memory import map_fits
from supercav_cli.solve.schemes import SCHEMES

# re-solves of a delayed-cavity problem on its solution's own map of the delayed queries
MEMORY_RESOLVES = 3


def is_delayed(family):
    """The maneuver has the cavity's memory and its scheme takes delayed inputs."""
    return family.maneuver.ocp.memory is not None and SCHEMES[
        family.mcfg.transcription.scheme].supports_memory


def quasi_steady_first(family, mesh, guess):
    """(start, (iterations, time)): the quasi-steady problem solved on ``mesh`` from ``guess``
    (the continuation's solution, on its own grid and scheme), so that the delayed cavity
    starts from an optimum of the same transcription, where it differs only by the memory
    (and the quasi-steady NLP is much cheaper per iteration). A failed quasi-steady solve
    leaves ``guess`` as it was."""
    solution = family.quasi_steady_solver_on(mesh).solve(guess)
    spent = (solution.nlp.iterations, solution.nlp.wall_time)
    return (solution.trajectory if solution.success else guess), spent


def delayed_solve(family, solver, guess, near=False):
    """A delayed-cavity solve: solver.quasi_newton_first iterations with IPOPT's L-BFGS
    Hessian, then the exact Hessian from that iterate (unless L-BFGS converged), warm-started
    with the L-BFGS multipliers. Why: at the delayed problem's start the exact Hessian is far
    from positive definite (the fins' delayed section, the transom offset near the cavity's
    axis), IPOPT regularizes it into gradient steps and crawls; L-BFGS is positive definite
    and comes near the optimum, where the exact Hessian converges (docs/cavity-physics.md).
    ``near``: the guess is a delayed optimum on another mesh (NEAR_OPTIMUM). The solution
    carries the iterations and time of both."""
    first_n = family.mcfg.solver.quasi_newton_first
    if not first_n:
        return solver.solve(guess, near=near)
    first = solver.solve(guess, max_iter=first_n, quasi_newton=True, near=near)
    if first.success:
        return first
    solution = solver.solve_from(first.nlp.x, multipliers=(first.nlp.lam_x, first.nlp.lam_g))
    solution.nlp.iterations += first.nlp.iterations
    solution.nlp.wall_time += first.nlp.wall_time
    return solution


def relaxed_contact(mcfg):
    """The maneuver config with the no-contact margin at 0 (the cavity wall itself), or
    None when there is no margin to relax."""
    nc = mcfg.no_contact
    field = "margin" if nc.kind == "clearance" else "margin_deg"
    if not nc.enabled or getattr(nc, field) <= 0:
        return None
    return with_value(mcfg, f"no_contact.{field}", 0.0)


def margin_in_steps(family, mesh, solver, guess, start):
    """(solver, solution): the delayed cavity reached with the no-contact margin relaxed
    first: the quasi-steady and then the delayed problem solved with the margin at 0 (the
    wall, ``relaxed_contact``), then the file's margin from that delayed optimum
    (NEAR_OPTIMUM). Why: a plan that rides along its margin in the quasi-steady model starts
    the delayed NLP on the wrong side of its delayed rows; with the margin at 0 that start
    is inside, and the file's margin is then one small step. Only bounds change, so the NLPs
    are the same ones. Tried from two starts, ``guess`` (the quasi-steady optimum at the
    file's margin) and then ``start`` (the continuation's solution), since which one leads
    IPOPT to the delayed optimum depends on the case (docs/solver.md). The file's config is
    back in place afterwards. Returns None when there is no margin to relax; the last failed
    try when both fail."""
    relaxed, shipped = relaxed_contact(family.mcfg), family.mcfg
    if relaxed is None:
        return None
    spent, tried = (0, 0.0), None
    for point in (guess, start):
        if not family.configure(relaxed):  # not expected: a margin is a bound (ocp_signature)
            family.configure(shipped)
            break
        try:
            qs, cost = quasi_steady_first(family, mesh, point)
            solver = family.solver_on(mesh, qs)
            solution = delayed_solve(family, solver, qs)
        finally:
            family.configure(shipped)
        spent = (spent[0] + cost[0] + solution.nlp.iterations,
                 spent[1] + cost[1] + solution.nlp.wall_time)
        if solution.success:  # the file's margin from the optimum at the wall
            solver = family.solver_on(mesh, solution.trajectory)
            solution = delayed_solve(family, solver, solution.trajectory, near=True)
            spent = (spent[0] + solution.nlp.iterations,
                     spent[1] + solution.nlp.wall_time)
        tried = (solver, solution)
        if solution.success:
            break
    if tried is not None:
        tried[1].nlp.iterations, tried[1].nlp.wall_time = spent
    return tried


def blend_in_memory(family, mesh, solver, guess, start):
    """(solver, solution): the delayed cavity reached from the quasi-steady one by homotopy:
    Memory.blend from 0 (the quasi-steady dynamics, which ``guess``, the quasi-steady optimum,
    meets) to 1 in steps of 1/4, halved on a failure down to 1/16, each from the last
    solution. Returns the solution at blend 1 (converged or the failed last try), carrying
    the iterations and time of all steps. (``mesh``, ``start``: unused, the fallbacks share
    one signature.)"""
    memory = family.maneuver.ocp.memory
    reached, step, point = None, 0.25, guess  # reached: the last converged blend
    spent, sol = (0, 0.0), None
    try:
        blend = 0.0
        while True:
            memory.blend = blend
            sol = solver.solve(point)
            spent = (spent[0] + sol.nlp.iterations, spent[1] + sol.nlp.wall_time)
            if sol.success:
                reached, point = blend, sol.trajectory
                if blend >= 1.0:
                    break
            elif reached is None or step <= 1 / 16:
                break  # not even the quasi-steady end, or the steps are too small
            else:
                step /= 2
            blend = min(1.0, (reached if reached is not None else 0.0) + step)
    finally:
        memory.blend = 1.0
    sol.nlp.iterations, sol.nlp.wall_time = spent
    return solver, sol


@dataclass(frozen=True)
class Fallback:
    """A named way to the delayed optimum after the direct solve failed. ``attempt(family,
    mesh, solver, guess, start)`` -> (solver, solution) or None when it does not apply;
    ``solver`` and ``guess`` are the direct solve's (its NLP, the quasi-steady optimum),
    ``start`` the guess the target solve was given."""

    name: str
    attempt: Callable


# The order they are tried in (docs/solver.md, "The delayed-cavity route", lists the same):
# the relaxed margin changes only bounds and keeps the problem, the homotopy changes the
# dynamics and is the slowest.
FALLBACKS = (
    Fallback("relaxed margin", margin_in_steps),
    Fallback("memory blend", blend_in_memory),
)


def solve_delayed(family, mesh, guess, guess_is_delayed=False):
    """(solver, solution) of the delayed-cavity problem on ``mesh`` from ``guess``: the route
    of this module's docstring. ``guess_is_delayed``: the guess is a delayed optimum on
    another mesh (a refinement), so the delayed solve starts from it, with a small first
    barrier (NEAR_OPTIMUM), rather than from a quasi-steady optimum: the coarser mesh's
    delayed optimum is nearer the new one than any quasi-steady point."""
    before = (0, 0.0)  # the iterations and time of the solves before the one returned
    start = guess
    if not guess_is_delayed:  # no delayed NLP built for the old guess
        guess, before = quasi_steady_first(family, mesh, guess)
    solver = family.solver_on(mesh, guess)
    solution = delayed_solve(family, solver, guess, near=guess_is_delayed)
    for fallback in FALLBACKS:
        if solution.success:
            break
        tried = fallback.attempt(family, mesh, solver, guess, start)
        if tried is None:
            continue
        before = (before[0] + solution.nlp.iterations, before[1] + solution.nlp.wall_time)
        found_by, solution = tried
        if solution.success:
            solver = found_by  # else the next fallback starts from the first solve again
    solution.nlp.iterations += before[0]
    solution.nlp.wall_time += before[1]
    return resolve_on_own_map(family, mesh, solver, solution)


def resolve_on_own_map(family, mesh, solver, solution):
    """(solver, solution) re-solved on the solution's own map of the delayed queries while
    they moved out of the map its NLP was built on (solve/memory.map_fits), at most
    MEMORY_RESOLVES times: which interval holds a query is fixed when the NLP is built."""
    for _ in range(MEMORY_RESOLVES):
        used = solver.problem.memory_map
        if used is None or not solution.success:
            break
        scheme = solver.problem.scheme
        if map_fits(used, family.maneuver.ocp.memory, scheme, solution.t_final,
                    solution.trajectory.states_at(scheme.points), mesh.nodes):
            break
        solver = family.solver_on(mesh, solution.trajectory)
        solution = solver.solve(solution.trajectory)
    return solver, solution
