"""One maneuver family's NLPs, built once and re-solved: the cache and what decides it.

``FamilySolver`` owns the built NLPs of a family (the continuation step's and the maneuver's
transcription on every mesh it met, with the delayed cavity per map of the delayed queries) and
the solves on them: a continuation step (``solve_at``), the target solve (``solve_final``, whose
delayed-cavity route is run/strategies.py) and the refinement until the plan flies
(``finish``). A new maneuver config keeps the NLPs when only numbers they read at each solve
changed (``ocp_signature`` and ``build_key`` say what a build depends on).
"""

import time

import numpy as np

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.loader import located
from supercav_cli.config.physics import flight_path_check
from supercav_cli.families import family as family_of
from supercav_cli.problem import maneuvers
from supercav_cli.problem.errors import ProblemError
from supercav_cli.run import strategies
from supercav_cli.solve.compiled import default_compiler
from supercav_cli.solve.continuation import Stage
from supercav_cli.solve.flight_memory import MemorySimulator
from supercav_cli.solve.memory import link_map
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.ocp_solver import OcpSolver
from supercav_cli.solve.refine import RefinementSettings, RefinementStep, refine_until_verified
from supercav_cli.solve.schemes import make_scheme
from supercav_cli.solve.verify import Simulator, flight_check

# Extra starts of a continuation step (turns: the previous turn as it is, after the stretched
# one) start near an optimum, so they get a bounded budget: an extra start that wanders is cut
# short instead of costing more than the step (docs/solver.md has the measurement).
EXTRA_START_MAX_ITER = 60


def grid_mesh(grid, transcription, intervals=None):
    """The mesh of a maneuver's grid for a transcription (its degrees); ``intervals`` replaces
    the number of intervals (a geometric grid keeps its ratio of last to first step)."""
    if grid.nodes is not None:
        nodes = np.asarray(grid.nodes, float)
    else:
        n = intervals or grid.intervals
        if grid.spacing == "geometric":
            ratio = grid.ratio ** ((grid.intervals - 1) / max(n - 1, 1))
            nodes = Mesh.geometric(n, ratio).nodes
        else:
            nodes = Mesh.uniform(n).nodes
    return Mesh(nodes, transcription.degrees(len(nodes) - 1))


def tolerances(mcfg):
    return mcfg.verification.tolerances()


def refinement_settings(mcfg):
    m = mcfg.mesh
    return RefinementSettings(m.max_refinements, m.tolerance, m.min_degree, m.max_degree,
                              m.max_intervals)


def build_maneuver(model, trim_result, mcfg, source):
    """The family's Maneuver; a ProblemError becomes a ConfigError at the field's line."""
    try:
        return family_of(mcfg.family).build(model, trim_result, mcfg)
    except ProblemError as exc:
        where = located(source, *exc.path)
        raise ConfigError(f"{where}: {exc.field + ': ' if exc.path else ''}{exc.message}") \
            from None


def solve_options(mcfg, final=True):
    """IPOPT's options of a solve of the maneuver: with a separate continuation transcription
    (or grid) a final solve, which starts from another scheme's solution, gets solver.final's
    settings (solve/ipopt.py); every other solve the maneuver file's own."""
    cont = mcfg.continuation
    separate = cont.transcription is not None or cont.intervals is not None
    return mcfg.solver.for_final_solve() if final and separate else mcfg.solver.ipopt()


def build_key(mcfg):
    """What the NLPs are built from besides the problem's functions: a change of any of it
    needs new NLPs (a changed bound, weight or target does not)."""
    parts = ("grid", "transcription", "continuation", "final_time", "solver", "compiled_code")
    dumped = mcfg.model_dump(mode="json", include=set(parts))
    dumped["final_time"] = dumped["final_time"]["guess"]  # the time scale
    for k in ("first_step", "step", "min_step"):
        dumped["continuation"].pop(k, None)
    return repr(sorted(dumped.items()))


def ocp_signature(ocp):
    """Everything of an OptimalControlProblem that a transcription builds into its NLP
    (functions, scales, the rated controls and their limits); numbers read at every solve
    (bounds, targets, parameters, cost weights) are left out."""
    def arr(a):
        return None if a is None else np.asarray(a, float).tobytes()

    cons = [(c.name, c.function.serialize(), getattr(c, "s", None))
            for c in ocp.terminal + ocp.events + ocp.path + ocp.integrals]
    return (id(ocp.dynamics), ocp.state_names, ocp.control_names, tuple(ocp.frozen_states),
            arr(ocp.state_scale), arr(ocp.control_scale), arr(ocp.control_rate),
            arr(ocp.rate_normalization), arr(ocp.rate_weights), arr(ocp.control_before),
            len(ocp.parameters), cons,
            None if ocp.running_cost is None else ocp.running_cost.serialize(),
            None if ocp.memory is None else (id(ocp.memory.dynamics),
                                             tuple(sorted(ocp.memory.path))))


class FamilySolver:
    """One maneuver family: the NLPs built once, then ``solve_at`` (the step of the paper's
    continuation) re-solves the continuation's NLP for any parameter value from a neighbouring
    solution, or from the family's kinematic first guess when there is none yet; ``finish``
    solves the target value with the maneuver's own transcription from that solution and
    refines the mesh until the plan flies; ``configure`` takes another maneuver config (a
    swept number) and keeps the NLPs when only numbers they read at each solve changed.

    The continuation steps use ``continuation.transcription`` on ``continuation.intervals``
    when given (a cheap scheme: its solutions are only guesses), else the maneuver's own."""

    def __init__(self, model, trim_result, mcfg, source):
        self.model, self.trim, self.source = model, trim_result, source
        self.family = family_of(mcfg.family)
        self._setup(mcfg)
        memory = self.maneuver.ocp.memory
        self.simulator = Simulator(model.dynamics, mcfg.verification.tol) if memory is None \
            else MemorySimulator(memory.dynamics, memory.delays, memory.quantities,
                                 memory.history_controls)

    def _setup(self, mcfg):
        self.mcfg = mcfg
        self.maneuver = build_maneuver(self.model, self.trim, mcfg, self.source)
        self.signature, self.key = ocp_signature(self.maneuver.ocp), build_key(mcfg)
        self.compiler = default_compiler(mcfg.compiled_code.enabled, mcfg.compiled_code.flags)
        self._solvers = {}
        built = time.perf_counter()
        self.mesh = grid_mesh(mcfg.grid, mcfg.transcription)
        self.solver = self.solver_on(self.mesh)
        cont = mcfg.continuation
        if cont.transcription is None and cont.intervals is None:
            self.step_solver = self.solver
        else:
            steps = cont.transcription or mcfg.transcription
            self.step_solver = self._build(steps, grid_mesh(mcfg.grid, steps, cont.intervals),
                                           final=False)
        self.nodes = self.step_solver.mesh.nodes
        # the mesh the next value starts on: the last value's final (refined) mesh, since
        # neighbouring maneuvers need refinement in the same places (turns: the roll-in and
        # the roll-out); a family's meshes only grow
        self.next_mesh = self.mesh
        self.build_time = time.perf_counter() - built
        self.builds = getattr(self, "builds", 0) + 1

    def configure(self, mcfg):
        """Take another maneuver config of the family. The NLPs are kept when the problem
        differs only in numbers they read at each solve (a target, a bound, a cost weight:
        a sweep over them re-solves one built NLP); otherwise they are built again."""
        man = build_maneuver(self.model, self.trim, mcfg, self.source)
        if ocp_signature(man.ocp) != self.signature or build_key(mcfg) != self.key:
            self._setup(mcfg)
            return False
        self.mcfg, self.maneuver = mcfg, man
        for solver in [self.step_solver, *self._solvers.values()]:
            solver.problem.ocp = man.ocp
        return True

    def _build(self, transcription, mesh, final=True, memory_map=None, quasi_steady=False):
        """``final``: a solve of the maneuver's transcription from the continuation's
        solution; with a separate continuation transcription it gets solver.final's IPOPT
        settings (solve/ipopt.py). ``quasi_steady``: without the cavity's memory."""
        mcfg = self.mcfg
        return OcpSolver(self.maneuver.ocp, mesh, transcription.scheme,
                         solve_options(mcfg, final),
                         time_scale=mcfg.final_time.guess, compiler=self.compiler,
                         controls=transcription.control_layout, memory_map=memory_map,
                         memory=not quasi_steady)

    def _memory_map(self, mesh, guess):
        """Where the delayed cavity's queries of ``guess`` fall on ``mesh`` (solve/memory.py),
        or None without a memory (or a scheme without delayed inputs)."""
        ocp, tr = self.maneuver.ocp, self.mcfg.transcription
        if ocp.memory is None or guess is None:
            return None
        scheme = make_scheme(tr.scheme, mesh, tr.control_layout)
        if not scheme.supports_memory:
            return None
        return link_map(ocp.memory, scheme, guess.t_final, guess.states_at(scheme.points),
                        mesh.nodes)

    def solver_on(self, mesh, guess=None):
        """The maneuver's transcription on ``mesh``, built once per mesh (and, with the
        delayed cavity, per map of the guess's queries)."""
        memory_map = self._memory_map(mesh, guess)
        key = (mesh.nodes.tobytes(), mesh.degrees.tobytes(),
               None if memory_map is None else memory_map.tobytes())
        if key not in self._solvers:
            self._solvers[key] = self._build(self.mcfg.transcription, mesh,
                                             memory_map=memory_map)
        return self._solvers[key]

    def quasi_steady_solver_on(self, mesh):
        """The maneuver's transcription on ``mesh`` without the cavity's memory, built once
        per mesh (the delayed route's start, run/strategies.py)."""
        key = ("quasi-steady", mesh.nodes.tobytes(), mesh.degrees.tobytes())
        if key not in self._solvers:
            self._solvers[key] = self._build(self.mcfg.transcription, mesh, quasi_steady=True)
        return self._solvers[key]

    def solve_final(self, mesh, guess, guess_is_delayed=False):
        """(solver, solution) of the maneuver's transcription on ``mesh`` from ``guess``. With
        the delayed cavity this is the route of run/strategies.py (``solve_delayed``): the
        quasi-steady start, the delayed solve, the fallbacks in their order, the re-solves on
        the solution's own map of the queries. ``guess_is_delayed``: the guess is a delayed
        optimum on another mesh (a refinement), so the delayed solve starts from it."""
        if strategies.is_delayed(self):
            solver, solution = strategies.solve_delayed(self, mesh, guess, guess_is_delayed)
        else:
            solver = self.solver_on(mesh, guess)
            solution = solver.solve(guess)
        self._final_solver = solver
        return solver, solution

    def first_guess(self, value):
        man = self.maneuver
        if man.first_guess is not None:
            return man.first_guess(self.nodes, value)
        return maneuvers.trim_guess(self.model, self.trim, self.nodes,
                                    self.mcfg.final_time.guess)

    def solve_at(self, value, base, base_value):
        """The best converged optimum over the starts adapted from ``base`` (a solution at
        ``base_value`` of the family's own parameter; None: the first guess). Its iterations
        and wall time are those of all starts."""
        man = self.maneuver
        man.set_parameter(value)
        self._stage(final=self.step_solver is self.solver)
        if base is None:
            guesses = self.first_guess(value)
        elif base_value == value:
            guesses = base.trajectory  # another number changed: start from the neighbour
        else:
            guesses = man.adapt_guess(base.trajectory, base_value, value)
        if not isinstance(guesses, list):
            guesses = [guesses]
        best, spent = None, (0, 0.0)
        for k, guess in enumerate(guesses):
            sol = self.step_solver.solve(guess,
                                         max_iter=None if k == 0 else EXTRA_START_MAX_ITER)
            spent = (spent[0] + sol.nlp.iterations, spent[1] + sol.nlp.wall_time)
            better = sol.success and (best is None or not best.success
                                      or sol.nlp.objective < best.nlp.objective)
            if best is None or better:
                best = sol
        best.nlp.iterations, best.nlp.wall_time = spent  # the cost of all starts
        return best

    def _stage(self, final):
        if self.maneuver.set_stage is not None:
            self.maneuver.set_stage(final)

    def path_check(self):
        """The path constraints a flight of this maneuver must keep (PathLimits)."""
        return flight_path_check(self.model, self.mcfg)

    def end_condition(self, value):
        fam, mcfg, y0 = self.family, self.mcfg, self.trim.state
        tol = tolerances(mcfg)
        return lambda state, t_final: fam.end_condition(mcfg, value, y0, state, t_final, tol)

    def flight_check(self, solution, value):
        """The flight of ``solution``'s plan with its stored controls (verify.FlightCheck)."""
        return flight_check(solution.trajectory, self.simulator, tolerances(self.mcfg),
                            self.end_condition(value), self.path_check())

    def finish(self, value, step_solution, on_stage=None):
        """(solution, its solver, flight check, refinement steps) at ``value`` (already set on
        the problem) from the continuation's solution there."""
        solution, spent, iterations = step_solution, 0.0, 0
        self._stage(final=True)
        solver = self._final_solver = self.solver_on(self.next_mesh)
        if self.step_solver is not self.solver or self.maneuver.ocp.memory is not None:
            start = time.perf_counter()
            solver, solution = self.solve_final(self.next_mesh, step_solution.trajectory)
            spent, iterations = time.perf_counter() - start, solution.nlp.iterations
            if on_stage:
                on_stage(Stage(value, solution.success, solution.status, iterations, spent,
                               solution.t_final, note=f"final solve, "
                               f"{self.mcfg.transcription.label()}, {solver.mesh.n} intervals"))
        if not solution.success:
            check = self.flight_check(solution, value)
            return solution, solver, check, [RefinementStep(
                solution.mesh, len(solution.time), iterations, spent, float("nan"), check,
                success=False)]

        def solve_on(mesh, guess):
            start = time.perf_counter()
            sol = self.solve_final(mesh, guess, guess_is_delayed=True)[1]
            if on_stage:
                on_stage(Stage(value, sol.success, sol.status, sol.nlp.iterations,
                               time.perf_counter() - start, sol.t_final,
                               note=f"refined mesh, {mesh.describe()}"))
            return sol

        solution, check, steps = refine_until_verified(
            solution, solve_on, self.simulator, refinement_settings(self.mcfg),
            tolerances(self.mcfg), self.end_condition(value), iterations, spent,
            path=self.path_check())
        self.next_mesh = solution.mesh
        final = self._final_solver
        if not (np.array_equal(final.mesh.nodes, solution.mesh.nodes)
                and np.array_equal(final.mesh.degrees, solution.mesh.degrees)):
            final = self.solver_on(solution.mesh, solution.trajectory)  # an earlier mesh won
        return solution, final, check, steps
