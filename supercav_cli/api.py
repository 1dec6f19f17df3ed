"""Library API behind the command line: loading, trim, and the solved maneuver families.

The CLI (cli.py) only parses options, prints and maps exceptions to exit codes; result files
are written and read by results.py; sweeps run chains of these calls (sweep/).
"""

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.loader import (load_maneuver_config, load_model_config, located,
                                        maneuver_class, package_config, set_dotted, validate)
from supercav_cli.config.physics import build_model, flight_path_check
from supercav_cli.families import family as family_of
from supercav_cli.problem import maneuvers
from supercav_cli.problem.errors import ProblemError
from supercav_cli.problem.trim import TrimNotFound  # noqa: F401  (re-exported)
from supercav_cli.solve.compiled import default_compiler
from supercav_cli.solve.continuation import Stage, continuation
from supercav_cli.solve.flight_memory import MemorySimulator
from supercav_cli.solve.memory import link_map, map_fits
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.ocp_solver import OcpSolver
from supercav_cli.solve.schemes import SCHEMES, make_scheme
from supercav_cli.solve.refine import RefinementSettings, RefinementStep, refine_until_verified
from supercav_cli.solve.trim import solve_trim
from supercav_cli.solve.verify import Simulator, flight_check

__all__ = ["build_model", "load_model_config", "package_config"]


def load_model(config=None, speed=None, sigma=None):
    cfg = load_model_config(config, speed=speed, sigma=sigma)
    return cfg, build_model(cfg)


def trim(cfg, model, heading=0.0):
    """Solve the configured trim; raises TrimNotFound."""
    t = cfg.trim
    return solve_trim(model, t.speed, heading, t.extra_condition, math.radians(t.max_pitch_deg),
                      t.solver.ipopt(), allow_planing=t.planing == "allow")


# ============================================================================ maneuvers
class ManeuverNotConverged(Exception):
    """The final solve failed; ``run`` holds the best iterate (written flagged)."""

    def __init__(self, message, run):
        super().__init__(message)
        self.run = run


@dataclass
class ManeuverRun:
    family: str
    parameter: str  # the swept parameter's name (the family's own unless a sweep says)
    unit: str
    target: float  # its value
    reached: float  # the continuation's value at the end (== target when it converged)
    solution: object  # OcpSolution on the final (refined) mesh
    stages: list  # continuation steps (continuation.Stage)
    verification: object  # verify.FlightCheck of ``solution``
    trim: object
    maneuver_config: object
    wall_time: float
    build_time: float
    refinement: list = field(default_factory=list)  # refine.RefinementStep, the first mesh first
    solver: object = None  # the OcpSolver the solution belongs to (diagnostics)
    maneuver: object = None  # problem.maneuvers.Maneuver (its set_parameter, set_stage)
    # with a separate continuation transcription: its own solution at the target (the paper's
    # scheme and grid in the shipped maneuvers) and that plan flown, for comparison
    step_solution: object = None
    step_check: object = None
    step_solver: object = None
    # the parameter the continuation steps of this case marched in (name, unit): the swept
    # one, or the family's own for the first case of a sweep over another number
    stage_parameter: tuple = None
    # the transcription of ``solution`` (the continuation's when it failed before the end)
    transcription_label: str = ""
    extra: dict = field(default_factory=dict)

    @property
    def converged(self):
        return (self.solution.success and abs(self.reached - self.target) < 1e-9
                and self.finite)

    @property
    def verified(self):
        """Converged, and the plan flies: the re-simulation with the stored controls stays
        within the tolerances and meets the end condition."""
        return self.converged and self.verification.verified

    @property
    def finite(self):
        """No NaN/Inf in the solution or its re-simulation."""
        sol = self.solution
        return bool(np.isfinite(sol.t_final) and np.all(np.isfinite(sol.states))
                    and np.all(np.isfinite(sol.controls)) and self.verification.finite)

    @property
    def value(self):
        """The family's own parameter value (depth, heading, ...) of this case."""
        return self.maneuver_config.section_value()

    @property
    def iterations_total(self):
        return int(sum(s.iterations for s in self.stages)
                   + sum(r.iterations for r in self.refinement))

    @property
    def solve_time(self):
        return float(sum(s.wall_time for s in self.stages)
                     + sum(r.solve_time for r in self.refinement))


def diagnose_run(solver, sol, verification, mcfg):
    """Plain-language reasons why ``sol`` (the last step of a continuation) failed, most severe
    first (supercav_cli/solve/diagnostics.py). Never raises: a diagnostic must not hide the
    failure it describes."""
    from supercav_cli.solve import diagnostics

    nc = mcfg.no_contact
    labels = {"no_contact": ("no-contact clearance", "m") if nc.kind == "clearance"
              else ("no-contact angle alpha_p", "rad")}
    labels.update(family_of(mcfg.family).diagnostic_labels(mcfg))
    try:
        problem = solver.problem
        return diagnostics.diagnose(problem, sol.nlp.x, sol.nlp.g, problem.bounds(),
                                    p=problem.params(), status=sol.status,
                                    resimulated=verification.states, labels=labels)
    except Exception as exc:  # pragma: no cover - reported instead of a traceback
        from supercav_cli import interrupt

        interrupt.check()
        return [f"(diagnostics failed: {type(exc).__name__}: {exc})"]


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


def load_maneuver(family, path=None, overrides=None, cfg=None):
    """The maneuver file of ``family`` (default: the shipped one), validated; with the model
    config ``cfg`` also checked against the vehicle (names, bounds at the start)."""
    path = Path(path) if path is not None else package_config(f"maneuvers/{family}.yaml")
    return load_maneuver_config(path, overrides, family=family, model_config=cfg)


def with_value(mcfg, key, value, where="maneuver", label=None):
    """The maneuver config with the number at the dotted ``key`` replaced, validated; an
    invalid value is reported as ``where: label: what is allowed`` (label: the key)."""
    data = mcfg.model_dump(mode="json")
    keys = set_dotted(data, key, value, where, {})
    return validate(maneuver_class(data, where, {}), data, where, {},
                    overrides={keys: (where, label or key)})


# Extra starts of a continuation step (turns: the previous turn as it is, after the stretched
# one) get a bounded budget: near the optimum they converge in ~20 iterations; measured on the
# 50 deg turn, the unstretched start wandered for 149 iterations and 55 s of inertia
# corrections while the stretched one converged in 17.
EXTRA_START_MAX_ITER = 60
# re-solves of a delayed-cavity problem on its solution's own map of the delayed queries
MEMORY_RESOLVES = 3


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


def _build_key(mcfg):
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
        self.signature, self.key = ocp_signature(self.maneuver.ocp), _build_key(mcfg)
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
        if ocp_signature(man.ocp) != self.signature or _build_key(mcfg) != self.key:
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
        separate = mcfg.continuation.transcription is not None or \
            mcfg.continuation.intervals is not None
        options = mcfg.solver.for_final_solve() if final and separate else \
            mcfg.solver.ipopt()
        return OcpSolver(self.maneuver.ocp, mesh, transcription.scheme, options,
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

    def _relaxed_contact(self):
        """The maneuver config with the no-contact margin at 0 (the cavity wall itself), or
        None when there is no margin to relax."""
        nc = self.mcfg.no_contact
        field = "margin" if nc.kind == "clearance" else "margin_deg"
        if not nc.enabled or getattr(nc, field) <= 0:
            return None
        return with_value(self.mcfg, f"no_contact.{field}", 0.0)

    def _margin_in_steps(self, mesh, solver, guess, start):
        """(solver, solution): the delayed cavity reached with the no-contact margin relaxed
        first, when the direct delayed solve fails: the quasi-steady and then the delayed
        problem solved with the margin at 0 (the wall, ``_relaxed_contact``), then the file's
        margin from that delayed optimum (NEAR_OPTIMUM). Only bounds change, so the NLPs are
        the same ones. Tried from two starts, ``guess`` (the quasi-steady optimum at the file's
        margin) and then ``start`` (the continuation's solution), since which one leads IPOPT
        to the delayed optimum depends on the case. Measured (AMD EPYC, 2026-12-18):

        - the delayed 10 deg intercept (configs/delayed.yaml; its margin is never active, 58
          mm): the direct solve fails, the route from ``guess`` fails, from ``start`` it
          converges and flies (T = 9.442593 s, 3100 iterations in all, 1073 s; twice, the same
          T to the last digit). The two starts give the same quasi-steady optimum to IPOPT's
          tolerance: the relaxed margin changes the path of a crawling solve, not the problem.
        - the 60 deg intercept with the spec's offset (no offset smoothing), whose
          quasi-steady optimum rides along its 10 mm margin: the direct solve fails, and the
          homotopy (``_blend_in_memory``) reached a blend of 0.3125 in 1769 s (Intel Xeon).
          The route from ``guess``, step by step: the quasi-steady solve at the margin 0 in 45
          iterations, the delayed one in 300 + 555 (T = 9.945226 s), the 10 mm margin from
          there in 318 (T = 9.945349 s, flies); inside one whole solve, with two other solves
          on the two cores, it failed: each IPOPT call's 300 s wall-time budget makes such
          solves depend on the load (docs/solver.md).

        Returns None when there is no margin to relax; the last failed try when both fail."""
        relaxed, shipped = self._relaxed_contact(), self.mcfg
        if relaxed is None:
            return None
        spent, tried = (0, 0.0), None
        for point in (guess, start):
            if not self.configure(relaxed):  # not expected: a margin is a bound (ocp_signature)
                self.configure(shipped)
                break
            try:
                qs, cost = self._quasi_steady_first(mesh, point)
                solver = self.solver_on(mesh, qs)
                solution = self._delayed_solve(solver, qs)
            finally:
                self.configure(shipped)
            spent = (spent[0] + cost[0] + solution.nlp.iterations,
                     spent[1] + cost[1] + solution.nlp.wall_time)
            if solution.success:  # the file's margin from the optimum at the wall
                solver = self.solver_on(mesh, solution.trajectory)
                solution = self._delayed_solve(solver, solution.trajectory, near=True)
                spent = (spent[0] + solution.nlp.iterations,
                         spent[1] + solution.nlp.wall_time)
            tried = (solver, solution)
            if solution.success:
                break
        if tried is not None:
            tried[1].nlp.iterations, tried[1].nlp.wall_time = spent
        return tried

    def _blend_in_memory(self, mesh, solver, guess, start):
        """(solver, solution): the delayed cavity reached from the quasi-steady one when a
        direct solve fails: Memory.blend from 0 (the quasi-steady dynamics, which ``guess``,
        the quasi-steady optimum, meets) to 1 in steps of 1/4, halved on a failure down to
        1/16, each from the last solution. Returns the solution at blend 1 (converged or the
        failed last try), carrying the iterations and time of all steps. (``mesh``, ``start``:
        unused, the fallbacks of ``solve_final`` share one signature.)"""
        memory = self.maneuver.ocp.memory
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

    def _quasi_steady_first(self, mesh, guess):
        """(start, (iterations, time)): the quasi-steady problem solved on ``mesh`` from
        ``guess`` (the continuation's solution, on its own grid and scheme), so that the
        delayed cavity starts from an optimum of the same transcription, where it differs
        only by the memory. Measured on the 90 deg intercept: from the continuation's
        midpoint solution directly, the delayed NLP did not converge in 1000 iterations
        (250 ms each) and the homotopy's blend 0 (the quasi-steady dynamics in the delayed
        NLP) not in 929. The quasi-steady NLP costs a tenth per iteration. A failed
        quasi-steady solve leaves ``guess`` as it was."""
        key = ("quasi-steady", mesh.nodes.tobytes(), mesh.degrees.tobytes())
        if key not in self._solvers:
            self._solvers[key] = self._build(self.mcfg.transcription, mesh, quasi_steady=True)
        solution = self._solvers[key].solve(guess)
        spent = (solution.nlp.iterations, solution.nlp.wall_time)
        return (solution.trajectory if solution.success else guess), spent

    def _delayed_solve(self, solver, guess, near=False):
        """A delayed-cavity solve: solver.quasi_newton_first iterations with IPOPT's L-BFGS
        Hessian, then the exact Hessian from that iterate (unless L-BFGS converged).
        Measured on the ventilated delayed 90 deg intercept from its quasi-steady optimum:
        the exact Hessian alone crawled (not converged, 2038 iterations, 681 s); 300 L-BFGS
        iterations, then the exact Hessian warm-started with their multipliers: converged in
        78 more. ``near``: the guess is a delayed optimum on another mesh (NEAR_OPTIMUM).
        The solution carries the iterations and time of both."""
        first_n = self.mcfg.solver.quasi_newton_first
        if not first_n:
            return solver.solve(guess, near=near)
        first = solver.solve(guess, max_iter=first_n, quasi_newton=True, near=near)
        if first.success:
            return first
        solution = solver.solve_from(first.nlp.x, multipliers=(first.nlp.lam_x, first.nlp.lam_g))
        solution.nlp.iterations += first.nlp.iterations
        solution.nlp.wall_time += first.nlp.wall_time
        return solution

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

    def solve_final(self, mesh, guess, guess_is_delayed=False):
        """(solver, solution) of the maneuver's transcription on ``mesh`` from ``guess``; with
        the delayed cavity, solved again on the solution's own map of the queries while they
        moved out of theirs (solve/memory.map_fits; at most MEMORY_RESOLVES times).
        ``guess_is_delayed``: the guess is a delayed optimum on another mesh (a refinement),
        so the delayed solve starts from it, with a small first barrier (NEAR_OPTIMUM),
        rather than from the quasi-steady optimum. Measured on the refined mesh (105
        intervals) of the ventilated delayed 90 deg intercept: from the quasi-steady optimum
        the L-BFGS and exact stages failed (the homotopy then ran for more than 10 minutes);
        from the coarser delayed optimum with IPOPT's default start too (767 exact
        iterations, wall-time limit); with the small barrier they converged (300 + 450)."""
        before = (0, 0.0)  # the quasi-steady solve's iterations and time
        delayed = self.maneuver.ocp.memory is not None and SCHEMES[
            self.mcfg.transcription.scheme].supports_memory
        start = guess
        if delayed and not guess_is_delayed:  # no delayed NLP built for the old guess
            guess, before = self._quasi_steady_first(mesh, guess)
        solver = self.solver_on(mesh, guess)
        solution = self._delayed_solve(solver, guess, near=guess_is_delayed) if delayed \
            else solver.solve(guess)
        for fallback in (self._margin_in_steps, self._blend_in_memory):
            if solution.success or not delayed:
                break
            tried = fallback(mesh, solver, guess, start)
            if tried is None:
                continue
            before = (before[0] + solution.nlp.iterations, before[1] + solution.nlp.wall_time)
            found_by, solution = tried
            if solution.success:
                solver = found_by  # else the next fallback starts from the first solve again
        solution.nlp.iterations += before[0]
        solution.nlp.wall_time += before[1]
        for _ in range(MEMORY_RESOLVES):
            used = solver.problem.memory_map
            if used is None or not solution.success:
                break
            scheme = solver.problem.scheme
            if map_fits(used, self.maneuver.ocp.memory, scheme, solution.t_final,
                        solution.trajectory.states_at(scheme.points), mesh.nodes):
                break
            solver = self.solver_on(mesh, solution.trajectory)
            solution = solver.solve(solution.trajectory)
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
            check = flight_check(solution.trajectory, self.simulator, tolerances(self.mcfg),
                                 self.end_condition(value), self.path_check())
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


def _parameter(mcfg, name):
    fam = family_of(mcfg.family)
    p = fam.primary if name is None else fam.sweep_parameter(name)
    if p is None:
        allowed = ", ".join(q.name for q in fam.all_parameters())
        raise ConfigError(f"parameter '{name}' is not a number of a {mcfg.family} maneuver "
                          f"(allowed: {allowed}, or a dotted key of the maneuver file)")
    return p


def run_family(cfg, model, mcfg, source, values, on_stage=None, trim_result=None, seed=None,
               on_run=None, parameter=None, keep_going=False):
    """Solve the family for each value of ``parameter`` in turn (None: the family's own, e.g.
    the depth): one NLP build, a kinematic first guess, each solution seeding the next value
    (the paper's continuation); each value is then solved with the maneuver's transcription
    and refined until it flies. Any other number of the maneuver file (a family parameter's
    name, e.g. "alpha", or a dotted key) is swept the same way: its first value is reached by
    continuation in the family's own parameter, each next one in a step from the previous
    solution, re-solving the same NLPs when only numbers they read change.

    Returns a ManeuverRun per value; stops at the first value that does not converge
    (raising ManeuverNotConverged with the runs so far in ``exc.runs``), unless
    ``keep_going``: then a failed value is returned (and passed to ``on_run``) flagged as
    not converged and the next value goes on from the last solution that was found: that
    value's continuation step when only its final solve failed (the chain of steps is
    intact), else the last value whose continuation reached its target. ``seed = (value,
    solution)`` starts the continuation from a known solution (an object with a
    ``trajectory``) at that value of the family's own parameter instead of the first guess;
    ``(value, solution, swept value)`` for another swept parameter goes on from that case."""
    start = time.perf_counter()
    tr = trim_result or trim(cfg, model)
    par = _parameter(mcfg, parameter)
    fam = family_of(mcfg.family)
    primary = par is fam.primary
    first = mcfg if primary else with_value(mcfg, par.key, values[0], str(source))
    family = FamilySolver(model, tr, first, source)
    c = mcfg.continuation
    runs, base, base_value = [], None, 0.0
    previous = None  # the swept value of the previous case (another parameter than primary)
    if seed is not None:
        base_value, base = seed[0], seed[1]
        previous = seed[2] if len(seed) > 2 else None
    for target in values:
        t0 = time.perf_counter()
        if primary:
            sol, stages, reached = continuation(family.solve_at, target, base_value,
                                                c.first_step, c.step, c.min_step, on_stage,
                                                base=base)
            value = target
        else:
            value = family.mcfg.section_value()
            if previous is None:  # the first case: continuation in the family's parameter
                if runs:  # the first cases failed (keep_going): this case's own config
                    family.configure(with_value(mcfg, par.key, target, str(source)))
                sol, stages, reached_primary = continuation(
                    family.solve_at, value, base_value if base is not None else 0.0,
                    c.first_step, c.step, c.min_step, on_stage, base=base)
                reached = target if abs(reached_primary - value) < 1e-12 else math.nan
            else:
                def step(v, b, b_value, value=value):
                    family.configure(with_value(mcfg, par.key, v, str(source)))
                    return family.solve_at(value, b, value)

                gap = abs(target - previous)
                sol, stages, reached = continuation(step, target, previous, gap, gap,
                                                    gap / 8, on_stage, base=base)
        step_solution = sol
        case_cfg = with_value(family.mcfg, par.key, target, str(source)) if primary \
            else family.mcfg  # the case's own value in its stored config
        cont = family.mcfg.continuation
        if sol.success and abs(reached - target) < 1e-12:
            sol, solver, check, steps = family.finish(value, sol, on_stage)
            label = family.mcfg.transcription.label()
        else:
            solver, steps = family.step_solver, []
            check = flight_check(sol.trajectory, family.simulator, tolerances(family.mcfg),
                                 family.end_condition(value), family.path_check())
            label = (cont.transcription or family.mcfg.transcription).label()
        marched = par if primary or previous is not None else fam.primary
        run = ManeuverRun(mcfg.family, par.name, par.unit, target, reached, sol, stages,
                          check, tr, case_cfg,
                          time.perf_counter() - (start if not runs else t0), family.build_time,
                          refinement=steps, solver=solver, maneuver=family.maneuver,
                          stage_parameter=(marched.name, marched.unit),
                          transcription_label=label)
        run.extra["builds"] = family.builds
        if step_solution is not sol and step_solution.success:
            run.step_solution, run.step_solver = step_solution, family.step_solver
            run.step_check = flight_check(step_solution.trajectory, family.simulator,
                                          tolerances(family.mcfg), family.end_condition(value),
                                          family.path_check())
        if not run.converged:
            run.extra["diagnostics"] = diagnose_run(solver, sol, check, family.mcfg)
            if not keep_going:
                raise _not_converged(mcfg, par, target, reached, sol, stages, run, runs)
        runs.append(run)
        if on_run:
            on_run(run)
        if not (step_solution.success and abs(reached - target) < 1e-12):
            continue  # the continuation did not get here: go on from the last value it did
        if primary:
            base, base_value = step_solution, target
        else:
            base, base_value, previous = step_solution, value, target
    return runs


def _not_converged(mcfg, par, target, reached, sol, stages, run, runs):
    last = (f"the last step ({stages[-1].value:g} {par.unit})" if abs(reached - target) > 1e-12
            else f"the solve with {mcfg.transcription.label()} from the continuation's "
                 f"solution")
    exc = ManeuverNotConverged(
        f"{mcfg.family} to {par.name} {target:g} {par.unit} not found: {last} ended with "
        f"IPOPT {sol.status} after {sol.nlp.iterations} iterations; largest violation "
        f"{sol.max_violation:.3g} in '{sol.worst_group}'; continuation reached {reached:g} "
        f"{par.unit}", run)
    exc.runs = runs
    exc.diagnostics = run.extra["diagnostics"]
    return exc


def run_maneuver(cfg, model, mcfg, source, on_stage=None, trim_result=None):
    """Trim, continuation from the trim guess to the target, verification."""
    return run_family(cfg, model, mcfg, source, [mcfg.section_value()], on_stage,
                      trim_result)[0]


def apply_options(mcfg, model, options):
    """mcfg with the family's command-line options ({name: value}, None: not given)."""
    fam = family_of(mcfg.family)
    for opt in fam.options:
        value = options.get(opt.name)
        if value is not None:
            mcfg = fam.apply_option(opt.name, value, mcfg, model)
    return mcfg


@dataclass(frozen=True)
class NlpSize:
    """One NLP of a maneuver run as IPOPT sees it (transcribed, not solved)."""

    role: str  # "continuation step" or "target"
    transcription: str
    intervals: int
    variables: int
    constraints: int
    jacobian_nonzeros: int
    hessian_nonzeros: int  # the upper triangle of the Lagrangian's Hessian

    def as_dict(self):
        return dict(self.__dict__)


def trim_nlp_size(cfg, model):
    """The size of the trim NLP at the config's speed (trim --dry-run; not solved)."""
    from supercav_cli.problem.trim import trim_problem

    t = cfg.trim
    problem = trim_problem(model, t.speed, 0.0, t.extra_condition, math.radians(t.max_pitch_deg))
    return {"role": "trim", "variables": int(problem.nlp["x"].numel()),
            "constraints": int(problem.nlp["g"].numel())}


def nlp_sizes(cfg, model, mcfg, source, trim_result=None):
    """The NLPs a maneuver run starts with, built on its grids but not solved (--dry-run):
    the continuation step's (when continuation.transcription or .intervals differ) and the
    target's. The trim is solved (it fixes the maneuver's boundary states); mesh refinement
    may add intervals later."""
    from supercav_cli.solve.transcription import TranscribedProblem

    trim_result = trim_result or trim(cfg, model)
    ocp = build_maneuver(model, trim_result, mcfg, source).ocp
    cont = mcfg.continuation
    plans = [("target", mcfg.transcription, grid_mesh(mcfg.grid, mcfg.transcription))]
    if cont.transcription is not None or cont.intervals is not None:
        steps = cont.transcription or mcfg.transcription
        plans.insert(0, ("continuation step", steps,
                         grid_mesh(mcfg.grid, steps, cont.intervals)))
    sizes = []
    for role, transcription, mesh in plans:
        tp = TranscribedProblem(ocp, mesh, transcription.scheme, transcription.control_layout,
                                time_scale=mcfg.final_time.guess)
        jac, hess = tp.functions["jac_g"], tp.functions["hess_lag"]
        sizes.append(NlpSize(role, transcription.label(), int(mesh.n), int(tp.layout.size),
                             int(jac.size1_out(1)), int(jac.sparsity_out(1).nnz()),
                             int(hess.sparsity_out(0).nnz())))
    return sizes
