"""The staged solve of a maneuver family: trim, continuation, target solve, refinement until
the plan flies, flight check; one ManeuverRun per value.

The stages (docs/solver.md, "The staged solve"):

1. **trim** (``trim``): level steady flight, the maneuver's start and end states;
2. **continuation** (``solve.continuation``, the paper's): the family's parameter stepped from
   the trim (or from the previous case), each solution seeding the next, on the continuation's
   cheap transcription when the maneuver file gives one;
3. **target solve** with the maneuver's own transcription from the continuation's solution
   (``FamilySolver.solve_final``; with the delayed cavity the route of run/strategies.py);
4. **refinement** of the mesh until the plan flies (``FamilySolver.finish``, solve/refine.py);
5. **flight check**: the plan flown with its stored controls (solve/verify.py); a case that
   does not converge gets its diagnostics (``diagnose_run``).
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from supercav_cli.families import family as family_of
from supercav_cli.run.family_solver import FamilySolver
from supercav_cli.run.values import swept_parameter, with_value
from supercav_cli.solve.continuation import continuation
from supercav_cli.solve.trim import solve_trim


def trim(cfg, model, yaw=0.0):
    """Solve the configured trim; raises TrimNotFound."""
    t = cfg.trim
    return solve_trim(model, t.speed, yaw, t.extra_condition, math.radians(t.max_pitch_deg),
                      t.solver.ipopt(), allow_planing=t.planing == "allow")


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
    par = swept_parameter(mcfg, parameter)
    fam = family_of(mcfg.family)
    primary = par is fam.primary
    first = mcfg if primary else with_value(mcfg, par.key, values[0], str(source))
    family = FamilySolver(model, tr, first, source)
    runs, base, base_value = [], None, 0.0
    previous = None  # the swept value of the previous case (another parameter than primary)
    if seed is not None:
        base_value, base = seed[0], seed[1]
        previous = seed[2] if len(seed) > 2 else None
    for target in values:
        t0 = time.perf_counter()
        step_solution, stages, reached, value = _march(
            family, mcfg, par, primary, target, (base, base_value, previous), bool(runs),
            on_stage, source)
        marched = par if primary or previous is not None else fam.primary
        run = _case_run(family, mcfg, par, primary, marched, target, value,
                        (step_solution, stages, reached), tr, start if not runs else t0,
                        on_stage, source)
        if not run.converged:
            run.extra["diagnostics"] = diagnose_run(run.solver, run.solution,
                                                    run.verification, family.mcfg)
            if not keep_going:
                raise _not_converged(mcfg, par, target, reached, run.solution, stages, run,
                                     runs)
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


def _march(family, mcfg, par, primary, target, start, after_failed, on_stage, source):
    """(solution, stages, reached, value): the continuation to ``target`` of ``par`` from
    ``start = (base, base_value, previous)`` (previous: the swept value of the last case that
    got there, for another parameter than the family's own). ``value`` is the family's own
    parameter of the case. Another parameter's first case marches in the family's own one
    (``after_failed``: earlier cases failed, so the family takes this case's config first);
    each next case is one step from the previous case's solution in the swept number."""
    base, base_value, previous = start
    c = mcfg.continuation
    if primary:
        sol, stages, reached = continuation(family.solve_at, target, base_value,
                                            c.first_step, c.step, c.min_step, on_stage,
                                            base=base)
        return sol, stages, reached, target
    value = family.mcfg.section_value()
    if previous is None:  # the first case: continuation in the family's parameter
        if after_failed:  # the first cases failed (keep_going): this case's own config
            family.configure(with_value(mcfg, par.key, target, str(source)))
        sol, stages, reached_primary = continuation(
            family.solve_at, value, base_value if base is not None else 0.0,
            c.first_step, c.step, c.min_step, on_stage, base=base)
        reached = target if abs(reached_primary - value) < 1e-12 else math.nan
        return sol, stages, reached, value

    def step(v, b, b_value, value=value):
        family.configure(with_value(mcfg, par.key, v, str(source)))
        return family.solve_at(value, b, value)

    gap = abs(target - previous)
    sol, stages, reached = continuation(step, target, previous, gap, gap, gap / 8, on_stage,
                                        base=base)
    return sol, stages, reached, value


def _case_run(family, mcfg, par, primary, marched, target, value, marching, tr, since,
              on_stage, source):
    """The ManeuverRun of one case from its continuation (``marching = (solution, stages,
    reached)``): the target solve and refinement when the continuation got there, the flight
    check of whichever solution is the case's."""
    sol, stages, reached = marching
    step_solution = sol
    case_cfg = with_value(family.mcfg, par.key, target, str(source)) if primary \
        else family.mcfg  # the case's own value in its stored config
    cont = family.mcfg.continuation
    if sol.success and abs(reached - target) < 1e-12:
        sol, solver, check, steps = family.finish(value, sol, on_stage)
        label = family.mcfg.transcription.label()
    else:
        solver, steps = family.step_solver, []
        check = family.flight_check(sol, value)
        label = (cont.transcription or family.mcfg.transcription).label()
    run = ManeuverRun(mcfg.family, par.name, par.unit, target, reached, sol, stages,
                      check, tr, case_cfg, time.perf_counter() - since, family.build_time,
                      refinement=steps, solver=solver, maneuver=family.maneuver,
                      stage_parameter=(marched.name, marched.unit),
                      transcription_label=label)
    run.extra["builds"] = family.builds
    if step_solution is not sol and step_solution.success:
        run.step_solution, run.step_solver = step_solution, family.step_solver
        run.step_check = family.flight_check(step_solution, value)
    return run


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
