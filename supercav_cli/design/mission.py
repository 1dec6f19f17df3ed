"""A design evaluated: the vehicle's model and trim, every leg of the mission solved and
flown, the objective and the design constraints (docs/design.md).

Two ways to solve a leg:
- as a single maneuver is solved (`supercav dive`): continuation, the target solve, mesh
  refinement until the plan flies, the flight check (run/staged.run_family). From the trim
  for the baseline; for the optimum with the continuation seeded by the optimizer's plan of
  the leg, so that it refines and flies the optimum the optimizer found (a continuation
  from the trim may end in another local optimum of a changed vehicle);
- warm: the leg's NLP built for the new vehicle and solved from another design's plan of that
  leg on that plan's mesh (``warm_solve``): what the optimizer's steps and finite differences
  use. These are converged, not flown: the optimizer's path, not results.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from supercav_cli.config.physics import build_model, cavity_clearance
from supercav_cli.design import variables as dv
from supercav_cli.problem.trim import TrimNotFound
from supercav_cli.run.family_solver import build_maneuver, solve_options
from supercav_cli.run.staged import ManeuverNotConverged, run_family, trim as solve_trim
from supercav_cli.solve.ocp_solver import OcpSolver

# the value of a design constraint that cannot be computed (no trim): violated by far
INFEASIBLE = -1e3


@dataclass(frozen=True)
class LegSpec:
    """A leg of the mission as the design file and its maneuver file give it."""

    name: str
    maneuver_config: object  # the leg's validated maneuver config at the baseline
    source: str  # the maneuver file
    weight: float


@dataclass(frozen=True)
class ConstraintSpec:
    """A design constraint: ``sense`` +1 for value >= limit, -1 for value <= limit."""

    name: str
    limit: float
    sense: int
    unit: str
    label: str

    def slack(self, value):
        """>= 0 when kept (in the value's unit)."""
        return self.sense * (value - self.limit)


def constraint_specs(constraints):
    """The design constraints the file asks for, plus the one every design keeps: a cavity
    that encloses the hull (clearance >= 0)."""
    specs = []
    if constraints.min_cruise_margin is not None:
        specs.append(ConstraintSpec("cruise_margin", constraints.min_cruise_margin, 1, "1",
                                    "cruise margin 1 - alpha_p / alpha_p_critical at trim"))
    if constraints.min_fin_immersion is not None:
        specs.append(ConstraintSpec("fin_immersion", constraints.min_fin_immersion, 1, "1",
                                    "least fin immersion at trim"))
    specs.append(ConstraintSpec("cavity_clearance", constraints.min_cavity_clearance or 0.0,
                                1, "m", "cavity radius at the transom minus the hull radius"))
    if constraints.max_trim_thrust is not None:
        specs.append(ConstraintSpec("trim_thrust", constraints.max_trim_thrust, -1, "N",
                                    "thrust at trim"))
    return specs


@dataclass
class LegResult:
    name: str
    duration: float  # s, nan when it failed
    solution: object  # OcpSolution (None when it failed before a solve)
    verified: bool
    failure: str = ""  # why it does not count, in words
    run: object = None  # the ManeuverRun of a full solve (written to the result file)
    iterations: int = 0


@dataclass
class Evaluation:
    values: np.ndarray  # of every design variable, in the file's units
    cfg: object = None  # the model config of the design
    model: object = None
    trim: object = None
    legs: list = field(default_factory=list)
    trim_figures: dict = field(default_factory=dict)  # name -> value (constraints, thrust)
    objective: float = math.nan
    failure: str = ""  # "" when every leg converged and flies
    wall_time: float = 0.0

    @property
    def ok(self):
        return not self.failure

    def durations(self):
        return np.array([leg.duration for leg in self.legs])


def trim_figures(cfg, model, tr):
    """The numbers of a trim that the design constraints and the objective read."""
    parts = model.evaluate(tr.state, tr.controls)
    d_cavity, d_hull = cavity_clearance(cfg.vehicle, cfg.environment)
    return {"cruise_margin": 1.0 - float(parts["alpha_p"]) / model.alpha_p_critical,
            "fin_immersion": float(np.min(parts["immersion"])) if model.fins else 1.0,
            "cavity_clearance": (d_cavity - d_hull) / 2,
            "trim_thrust": float(tr.controls[model.control_index("thrust")]),
            "trim_pitch_deg": math.degrees(tr.pitch)}


# IPOPT iterations of a start near the optimum before it is given up for a default start: a
# finite-difference step converges in 10-60 iterations; one that wanders (measured on the
# dive at its thrust limit: 1000 iterations for a 1 N step) is cut short
NEAR_START_MAX_ITER = 150


def warm_solve(maneuver, mcfg, start, near=False):
    """The leg's target NLP for a new vehicle, solved from ``start`` (an OcpSolution of the
    leg for another design) on its mesh. Interpreted derivatives: compiling the blocks of every
    new vehicle would cost more than its solve (the compiled code depends on the vehicle's
    numbers). Not flown: a step of the optimizer, not a result (the optimum is solved and
    flown as a single maneuver). ``near``: the design is a small step from ``start``'s (a
    finite difference), so IPOPT first starts near the optimum (solve/ocp_solver.NEAR_OPTIMUM:
    measured on the 50 m dive, a 1e-5 m step of the fin span took 19 iterations so and 161
    from IPOPT's default start), with NEAR_START_MAX_ITER, then from its default start."""
    maneuver.set_parameter(mcfg.section_value())
    if maneuver.set_stage is not None:
        maneuver.set_stage(True)
    tr = mcfg.transcription
    solver = OcpSolver(maneuver.ocp, start.mesh, tr.scheme, solve_options(mcfg),
                       time_scale=mcfg.final_time.guess, controls=tr.control_layout)
    if near:
        solution = solver.solve(start.trajectory, max_iter=NEAR_START_MAX_ITER, near=True)
        if solution.success:
            return solution
        spent = solution.nlp.iterations
        solution = solver.solve(start.trajectory)
        solution.nlp.iterations += spent
        return solution
    return solver.solve(start.trajectory)


def warm_leg(cfg, trim_result, mcfg, source, start, near):
    """A leg's warm solve from nothing but picklable inputs (a worker process's task): the
    vehicle of ``cfg`` at its trim, the leg solved from ``start`` (warm_solve)."""
    model = build_model(cfg)
    return warm_solve(build_maneuver(model, trim_result, mcfg, source), mcfg, start, near)


class Mission:
    """The legs of a design file, evaluated for any values of its variables; with
    ``workers`` > 1 the warm solves of the legs run side by side in worker processes (the
    same solves: the same numbers as one process)."""

    def __init__(self, design, base_cfg, legs, workers=1):
        self.design, self.base_cfg, self.legs = design, base_cfg, legs
        self.variables = design.variables
        self.constraints = constraint_specs(design.constraints)
        self.evaluations = 0
        self.workers, self._pool = workers, None
        self.parallel_solves = 0  # warm leg solves done by the workers

    def close(self):
        """Stop the worker processes (none with one worker)."""
        if self._pool is not None:
            from supercav_cli.sweep.runner import terminate_pool

            terminate_pool(self._pool)
            self._pool = None

    def _parallel(self, ev, mcfgs, start, seeded, near):
        """{leg index: OcpSolution} of the quasi-steady legs solved warm in the workers, or {}
        when they run here."""
        warm = [k for k in range(len(mcfgs))
                if start is not None and not seeded and start.legs[k].solution is not None
                and ev.model.params.environment.memory == "quasi_steady"]
        if self.workers <= 1 or len(warm) < 2:
            return {}
        if self._pool is None:
            from supercav_cli.sweep.runner import new_pool

            self._pool = new_pool(min(self.workers, len(self.legs)))
        futures = {k: self._pool.submit(warm_leg, ev.cfg, ev.trim, mcfgs[k],
                                        self.legs[k].source, start.legs[k].solution, near)
                   for k in warm}
        self.parallel_solves += len(futures)
        return {k: f.result() for k, f in futures.items()}

    def configs(self, values):
        """(model config, [leg maneuver configs]) of the design ``values``."""
        return dv.model_config(self.base_cfg, self.variables, values), \
            self.leg_configs(values)

    def leg_configs(self, values):
        """The legs' maneuver configs of the design ``values``."""
        return [dv.maneuver_config(leg.maneuver_config, self.variables, values)
                for leg in self.legs]

    def trim(self, values):
        """(model config, model, trim) of the design; raises DesignInvalid or TrimNotFound."""
        cfg = dv.model_config(self.base_cfg, self.variables, values)
        model = build_model(cfg)
        return cfg, model, solve_trim(cfg, model)

    def evaluate(self, values, start=None, seeded=False, near=False):
        """The design at ``values``: every leg solved as a single maneuver (``start`` None:
        from scratch; ``seeded``: its continuation seeded with ``start``'s plan of the leg),
        or warm from ``start``'s plans (the optimizer's steps; ``near``: a small step)."""
        began = time.perf_counter()
        self.evaluations += 1
        ev = Evaluation(np.array(values, float))
        try:
            ev.cfg, ev.model, ev.trim = self.trim(values)
        except (dv.DesignInvalid, TrimNotFound) as exc:
            ev.failure = str(exc)
            return ev
        ev.trim_figures = trim_figures(ev.cfg, ev.model, ev.trim)
        mcfgs = self.leg_configs(values)
        solved = self._parallel(ev, mcfgs, start, seeded, near)
        for k, (leg, mcfg) in enumerate(zip(self.legs, mcfgs)):
            warm = start.legs[k] if start is not None and start.legs[k].solution else None
            if k in solved:
                result = self._leg_result(leg, solved[k])
            elif warm is None or seeded:
                result = self._single(ev, leg, mcfg, warm)
            else:
                result = self._warm(ev, leg, mcfg, warm, near)
            ev.legs.append(result)
            if not result.verified and not ev.failure:
                ev.failure = f"{leg.name}: {result.failure}"
        if ev.ok:
            thrust_kn = ev.trim_figures["trim_thrust"] / 1000.0
            ev.objective = float(sum(leg.weight * r.duration for leg, r in
                                     zip(self.legs, ev.legs))
                                 + self.design.objective.trim_thrust_weight * thrust_kn)
        ev.wall_time = time.perf_counter() - began
        return ev

    def _single(self, ev, leg, mcfg, seed):
        """The leg as `supercav dive` solves it: continuation (from the trim, or from the
        plan ``seed`` at the target), target solve, refinement, flight check."""
        value = mcfg.section_value()
        if seed is not None:  # a new vehicle: compiling its blocks would cost more than a solve
            mcfg = mcfg.model_copy(update={"compiled_code": mcfg.compiled_code.model_copy(
                update={"enabled": False})})
        try:
            run = run_family(ev.cfg, ev.model, mcfg, leg.source, [value], trim_result=ev.trim,
                             seed=None if seed is None else (value, seed.solution))[0]
        except ManeuverNotConverged as exc:
            return LegResult(leg.name, math.nan, exc.run.solution, False,
                             f"did not converge ({exc.run.solution.status})", exc.run)
        failure = "" if run.verified else (
            "; ".join(run.verification.failures()) or "does not fly")
        return LegResult(leg.name, run.solution.t_final, run.solution, run.verified, failure,
                         run, run.iterations_total)

    def _warm(self, ev, leg, mcfg, warm, near=False):
        man = build_maneuver(ev.model, ev.trim, mcfg, leg.source)
        if man.ocp.memory is not None:  # the delayed cavity: its own staged route
            return self._single(ev, leg, mcfg, warm)
        return self._leg_result(leg, warm_solve(man, mcfg, warm.solution, near))

    @staticmethod
    def _leg_result(leg, solution):
        """The LegResult of a warm solve (converged, not flown)."""
        failure = "" if solution.success else f"IPOPT {solution.status}"
        return LegResult(leg.name, solution.t_final if solution.success else math.nan,
                         solution, solution.success, failure,
                         iterations=int(solution.nlp.iterations))

    def constraint_values(self, ev):
        """{name: slack} of every design constraint (>= 0 kept); INFEASIBLE without a trim."""
        return {c.name: (c.slack(ev.trim_figures[c.name]) if ev.trim_figures else INFEASIBLE)
                for c in self.constraints}
