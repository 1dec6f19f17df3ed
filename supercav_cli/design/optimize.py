"""The design loop: the vehicle's numbers optimized over the mission (docs/design.md).

A nested method. The outer problem

    minimize    J(d) = sum_i w_i T_i(d) + w_thrust * thrust_trim(d) / 1 kN
    subject to  d_min <= d <= d_max,  c_j(d) >= 0 (the design constraints at trim)

is solved by SciPy's SLSQP on the variables divided by their scales; each evaluation of
J(d) re-solves the trim and every leg warm from the plans of the design it was reached from
(design/mission.py), so every value the optimizer sees is a converged plan. The
gradients are forward differences of those re-solved problems (a step may poke out of the
box by its size: ``one_sided`` says why).

At the optimum, the sensitivities: dJ/dd_i by central differences inside the box and outwards
at a bound (the slope that moving the bound meets), and the multipliers of the
active bounds and constraints from the first-order optimality conditions (least squares over
the active set): dJ*/d(bound) says what moving a bound would buy.
"""

import time
from dataclasses import dataclass, field

import numpy as np

# a bound or a constraint counts as active within this fraction of the variable's scale
ACTIVE = 1e-6


def bound_held(value, lower, upper, scale):
    """"min" or "max" when ``value`` sits on that bound (within ACTIVE of the scale), else
    None."""
    tol = ACTIVE * scale + 1e-12 * abs(value)
    if value - lower <= tol:
        return "min"
    if upper - value <= tol:
        return "max"
    return None


class DesignFailed(Exception):
    """The baseline, or the optimum, does not give converged plans that fly."""


@dataclass
class Sensitivities:
    gradient: np.ndarray  # dJ/dd_i, s per unit of d_i (0 for a held variable)
    lower: np.ndarray  # dJ*/d(min_i): > 0 when raising the min would cost
    upper: np.ndarray  # dJ*/d(max_i): < 0 when raising the max would pay
    constraints: dict  # name -> dJ*/d(limit) in s per unit of the limit
    active: list  # words: which bounds and constraints hold the optimum


@dataclass
class DesignResult:
    baseline: object  # Evaluation (full solves)
    optimum: object  # Evaluation (full solves)
    sensitivities: Sensitivities
    history: list = field(default_factory=list)  # (iteration, values, objective)
    status: str = ""
    success: bool = False
    iterations: int = 0
    evaluations: int = 0
    wall_time: float = 0.0
    monte_carlo: list = field(default_factory=list)  # design/monte_carlo.LegOdds per leg
    failed_evaluations: int = 0  # designs whose trim or a leg failed (the optimizer's path)
    replayed_evaluations: int = 0  # designs answered from an interrupted run's journal


class _Evaluator:
    """Evaluations cached by their values; each warm from the nearest evaluated design.
    ``journal`` (design/journal.Journal): every new evaluation is appended to it; ``kept``:
    the evaluations an interrupted run journaled, answered without a solve (they have no
    plans, so a warm start is always from a design solved in this run)."""

    def __init__(self, mission, baseline, journal=None, kept=()):
        self.mission, self.done = mission, {}
        for ev in kept:
            self.done[self._key(ev.values)] = ev
        self.done[self._key(baseline.values)] = baseline
        self.centre, self.failed, self.journal, self.replayed = baseline, 0, journal, 0
        self._kept = {self._key(ev.values) for ev in kept}

    @staticmethod
    def _key(values):
        return tuple(np.round(values, 15))

    def __call__(self, values, near=False):
        key = self._key(values)
        if key not in self.done:
            self.done[key] = self.mission.evaluate(values, start=self.centre, near=near)
            self.failed += not self.done[key].ok
            if self.journal is not None:
                self.journal.add(self.done[key])
        elif key in self._kept:
            self._kept.discard(key)
            self.replayed += 1
            self.failed += not self.done[key].ok
        return self.done[key]

    def accept(self, ev):
        if ev.ok and all(leg.solution is not None for leg in ev.legs):
            self.centre = ev


class Scaled:
    """The variables as the optimizer sees them: x = d / scale."""

    def __init__(self, variables):
        self.scale = np.array([v.typical_step() for v in variables])
        self.lower = np.array([v.min for v in variables])
        self.upper = np.array([v.max for v in variables])
        self.free = np.array([not v.fixed for v in variables])

    def to_values(self, x_free, template):
        d = np.array(template, float)
        d[self.free] = np.clip(x_free * self.scale[self.free], self.lower[self.free],
                               self.upper[self.free])
        return d

    def to_x(self, d):
        return np.asarray(d, float)[self.free] / self.scale[self.free]


def one_sided(evaluate, d, i, step, read):
    """d read(ev) / d d_i by a difference of ``step`` (signed), or None when a side has no
    plan. A step may leave the design's box by that much: the vehicle there is only
    evaluated, never chosen, and a step that keeps an actuator limit's plan feasible
    converges where one into the box has to move the plan off the limit first (measured: the
    50 m dive at its 34 kN limit took 11 iterations a newton above it and failed after 1000
    a newton below)."""
    e = np.array(d, float)
    e[i] += step
    base, moved = evaluate(d), evaluate(e, near=True)
    if not (base.ok and moved.ok):
        return None
    return (np.asarray(read(moved)) - np.asarray(read(base))) / step


def finite_difference(evaluate, d, i, h, read):
    """d read(ev) / d d_i forwards, backwards when the forward side has no plan."""
    forward = one_sided(evaluate, d, i, h, read)
    return forward if forward is not None else one_sided(evaluate, d, i, -h, read)


def bound_side_difference(evaluate, d, i, h, lower, upper, read, scale):
    """The slope that a bound holding variable i sees: outwards at a bound (raising the max,
    lowering the min: what moving it would buy), central inside the box; the other side or
    one-sided when a side has no plan. ``scale``: the variable's, for bound_held."""
    held = bound_held(d[i], lower[i], upper[i], scale)
    if held is not None:
        outwards = h if held == "max" else -h
        slope = one_sided(evaluate, d, i, outwards, read)
        return slope if slope is not None else one_sided(evaluate, d, i, -outwards, read)
    lo, hi = np.array(d, float), np.array(d, float)
    lo[i] -= h
    hi[i] += h
    a, b = evaluate(lo, near=True), evaluate(hi, near=True)
    if not (a.ok and b.ok):
        return finite_difference(evaluate, d, i, h, read)
    return (np.asarray(read(b)) - np.asarray(read(a))) / (2 * h)


def _read(mission):
    """(objective, constraint slacks...) of an evaluation, as one vector."""
    def read(ev):
        slacks = mission.constraint_values(ev)
        return np.array([ev.objective] + [slacks[c.name] for c in mission.constraints])
    return read


def sensitivities(mission, evaluate, optimum, step):
    """Sensitivities of the optimal objective at ``optimum`` (module docstring)."""
    sc = Scaled(mission.variables)
    d, n = optimum.values, len(optimum.values)
    read = _read(mission)
    jac = np.zeros((1 + len(mission.constraints), n))
    for i in np.flatnonzero(sc.free):
        col = bound_side_difference(evaluate, d, i, step * sc.scale[i], sc.lower, sc.upper,
                                    read, sc.scale[i])
        jac[:, i] = np.nan if col is None else col
    gradient, cons_grad = jac[0], jac[1:]
    slacks = mission.constraint_values(optimum)
    columns, owners, active = [], [], []
    for i in np.flatnonzero(sc.free):
        held = bound_held(d[i], sc.lower[i], sc.upper[i], sc.scale[i])
        if held is None:
            continue
        columns.append(np.eye(n)[i] if held == "min" else -np.eye(n)[i])
        owners.append(("lower" if held == "min" else "upper", i))
        bound = sc.lower[i] if held == "min" else sc.upper[i]
        active.append(f"{mission.variables[i].key} at its {held} {bound:g}")
    for j, c in enumerate(mission.constraints):
        if abs(slacks[c.name]) <= 1e-6 * max(1.0, abs(c.limit)):
            columns.append(cons_grad[j])
            owners.append(("constraint", j))
            active.append(f"{c.label} at its limit {c.limit:g} {c.unit}")
    lower, upper = np.zeros(n), np.zeros(n)
    by_constraint = {c.name: 0.0 for c in mission.constraints}
    if columns and np.all(np.isfinite(gradient)):
        # grad J = sum of multiplier * (gradient of the active constraint, as >= 0)
        a = np.column_stack(columns)[sc.free]
        mult = np.linalg.lstsq(a, gradient[sc.free], rcond=None)[0]
        for m, (kind, k) in zip(np.maximum(mult, 0.0), owners):
            if kind == "lower":
                lower[k] = m
            elif kind == "upper":
                upper[k] = -m
            else:
                by_constraint[mission.constraints[k].name] = m * mission.constraints[k].sense
    return Sensitivities(gradient, lower, upper, by_constraint, active)


class OuterProblem:
    """The outer problem as SLSQP sees it: the free variables over their scales, the
    objective J / f_scale and the constraint slacks (per kN for thrust), their Jacobian by
    forward differences, every evaluation cached (_Evaluator). f_scale is the largest slope
    at the start (s per scaled unit), so that SLSQP's first step, from a unit Hessian, is of
    the variables' scale instead of as small as the slopes; a design without a plan counts
    as ten times the baseline's J."""

    def __init__(self, mission, baseline, on_iteration=None, journal=None, kept=()):
        self.mission, self.baseline, self.on_iteration = mission, baseline, on_iteration
        self.scaled = Scaled(mission.variables)
        self.evaluate = _Evaluator(mission, baseline, journal, kept)
        self.read = _read(mission)
        self.f_scale = baseline.objective
        self.history = [(0, baseline.values.copy(), baseline.objective)]

    def values(self, x):
        return self.scaled.to_values(x, self.baseline.values)

    def objective(self, x):
        ev = self.evaluate(self.values(x))
        return (ev.objective if ev.ok else 10 * self.baseline.objective) / self.f_scale

    def slacks(self, x):
        values = self.mission.constraint_values(self.evaluate(self.values(x)))
        return np.array([values[c.name] / _unit(c) for c in self.mission.constraints])

    def jacobian(self, x):
        """Rows: the objective, then each constraint's slack; columns: the free variables."""
        sc, d = self.scaled, self.values(x)
        ev = self.evaluate(d)
        jac = np.zeros((1 + len(self.mission.constraints), int(sc.free.sum())))
        for col, i in enumerate(np.flatnonzero(sc.free)):
            g = finite_difference(self.evaluate, d, i, self.mission.design.optimizer.step
                                  * sc.scale[i], self.read)
            jac[:, col] = 0.0 if g is None else g * sc.scale[i]
        jac[0] /= self.f_scale
        for j, c in enumerate(self.mission.constraints):
            jac[1 + j] /= _unit(c)
        self.evaluate.accept(ev)
        return jac

    def record(self, x):
        """SLSQP's callback: an iterate, kept and told."""
        d = self.values(x)
        ev = self.evaluate(d)
        self.evaluate.accept(ev)
        self.history.append((len(self.history), d, ev.objective))
        if self.on_iteration:
            self.on_iteration(len(self.history) - 1, d, ev)

    def solve(self):
        """(best Evaluation, status, success, iterations) of SLSQP from the baseline."""
        from scipy.optimize import minimize

        opt, sc = self.mission.design.optimizer, self.scaled
        x0 = sc.to_x(self.baseline.values)
        slope = np.abs(self.jacobian(x0)[0]).max() * self.f_scale
        self.f_scale = max(slope, 1e-6 * self.baseline.objective)
        cons = [{"type": "ineq", "fun": self.slacks, "jac": lambda x: self.jacobian(x)[1:]}] \
            if self.mission.constraints else []
        free = sc.free
        res = minimize(self.objective, x0, jac=lambda x: self.jacobian(x)[0],
                       bounds=list(zip(sc.lower[free] / sc.scale[free],
                                       sc.upper[free] / sc.scale[free])),
                       constraints=cons, method="SLSQP", callback=self.record,
                       options={"maxiter": opt.max_iterations, "ftol": opt.tolerance
                                * self.baseline.objective / self.f_scale})
        return self.evaluate(self.values(res.x)), str(res.message), bool(res.success), \
            int(res.nit)


def optimize(mission, baseline, on_iteration=None, journal=None, kept=()):
    """Optimize the design from ``baseline`` (an Evaluation of the start, full solves);
    ``journal``, ``kept``: see _Evaluator (design/journal.py)."""
    began = time.perf_counter()
    outer = OuterProblem(mission, baseline, on_iteration, journal, kept)
    best, status, success, iterations = baseline, "start evaluated only", True, 0
    if mission.design.optimizer.max_iterations > 0 and outer.scaled.free.any():
        best, status, success, iterations = outer.solve()
        if not best.ok:
            raise DesignFailed(f"the optimizer ended at a design without a plan that flies: "
                               f"{best.failure}")
    optimum = best if best is baseline else mission.evaluate(best.values, start=best,
                                                             seeded=True)
    if not optimum.ok:
        raise DesignFailed(f"the optimal design, each leg solved as a single maneuver from "
                           f"the optimizer's plan, gives no plan that flies: "
                           f"{optimum.failure}")
    # a fresh cache: the optimizer's evaluations sit on the meshes of its path, the optimum's
    # on its own refined mesh, and a difference across two meshes measures the meshes
    sens = sensitivities(mission, _Evaluator(mission, optimum), optimum,
                         mission.design.optimizer.step)
    return DesignResult(baseline, optimum, sens, outer.history, status, success, iterations,
                        mission.evaluations, time.perf_counter() - began,
                        failed_evaluations=outer.evaluate.failed,
                        replayed_evaluations=outer.evaluate.replayed)


def _unit(constraint):
    """A constraint's slack divided by this is of order one (N of thrust: per kN)."""
    return 1000.0 if constraint.unit == "N" else 1.0

