"""Solve a transcribed OptimalControlProblem with IPOPT; the NLP is built once and re-solved."""

from dataclasses import dataclass

import numpy as np

from supercav_cli.solve.ipopt import NlpResult, NlpSolver, ipopt_options
from supercav_cli.solve.transcription import TranscribedProblem

# IPOPT's limited-memory quasi-Newton Hessian (L-BFGS, positive definite: no inertia
# correction), for the first part of a delayed-cavity solve (run/strategies.py)
QUASI_NEWTON = {"ipopt.hessian_approximation": "limited-memory",
                "ipopt.limited_memory_max_history": 20}
# a solve that continues another's iterate with its multipliers: IPOPT starts from them with a
# small barrier instead of pushing the iterate off its active bounds. Measured after 300
# L-BFGS iterations of the (c) delayed intercept: the exact Hessian converged in 78
# iterations (21 s) this way, in 643 (250 s) from the iterate alone
WARM_START = {"ipopt.warm_start_init_point": "yes", "ipopt.mu_init": 1e-6,
              "ipopt.warm_start_bound_push": 1e-9, "ipopt.warm_start_bound_frac": 1e-9,
              "ipopt.warm_start_slack_bound_push": 1e-9,
              "ipopt.warm_start_slack_bound_frac": 1e-9,
              "ipopt.warm_start_mult_bound_push": 1e-9}
# a solve from a point near an optimum but without its multipliers (a delayed optimum on a
# coarser mesh, a refinement): a small first barrier keeps the point instead of pushing it
# off its bounds. Measured on the refined mesh (105 intervals) of the (c) delayed intercept:
# 300 L-BFGS iterations with IPOPT's default start, then the exact Hessian, failed (767
# iterations, wall-time limit); with this start the same two stages converged (300 + 450)
NEAR_OPTIMUM = {"ipopt.mu_init": 1e-5, "ipopt.bound_push": 1e-8, "ipopt.bound_frac": 1e-8}
STARTS = {"cold": {}, "near": NEAR_OPTIMUM, "warm": WARM_START}  # IPOPT options of each start


@dataclass
class OcpSolution:
    trajectory: object  # solve.trajectory.Trajectory: states at every point, control values
    nlp: NlpResult
    max_violation: float  # largest violation of any constraint row (scaled units)
    worst_group: str  # constraint group with that violation
    cost_time: float  # T^2
    cost_rates: float  # integral of normalized control rates squared
    mesh: object = None  # solve.mesh.Mesh of the transcription
    scheme: str = ""
    controls_at_points: np.ndarray = None  # (N, nu) the control acting at every state point

    @property
    def success(self):
        return self.nlp.success

    @property
    def status(self):
        return self.nlp.status

    @property
    def t_final(self):
        return self.trajectory.t_final

    @property
    def time(self):
        """(N,) times of the state points (nodes and, for collocation, interior points)."""
        return self.trajectory.time

    @property
    def states(self):
        return self.trajectory.states

    @property
    def controls(self):
        """(M, nu) the control values (one per interval, or one per node for linear ones)."""
        return self.trajectory.controls

    @property
    def control_time(self):
        return self.trajectory.control_time

    @property
    def control_layout(self):
        return self.trajectory.control_layout


class OcpSolver:
    def __init__(self, ocp, mesh, scheme="midpoint", solver_options=None, time_scale=1.0,
                 compiler=None, controls=None, memory_map=None, memory=True):
        self.problem = tp = TranscribedProblem(ocp, mesh, scheme, controls,
                                               time_scale=time_scale, compiler=compiler,
                                               memory_map=memory_map, memory=memory)
        derivatives = {k: tp.functions[k] for k in ("grad_f", "jac_g", "hess_lag")}
        options = dict(solver_options or {})
        options["extra"] = {**options.get("extra", {}), **derivatives}
        self._options = options
        self.nlp = NlpSolver(tp.nlp, ipopt_options(**options))
        self._limited = {}  # (max_iter, quasi_newton, start) -> the NLP with those options

    @property
    def ocp(self):
        return self.problem.ocp

    @property
    def mesh(self):
        return self.problem.mesh

    def _solver(self, max_iter, quasi_newton=False, start="cold"):
        """The NLP with the configured IPOPT options, or with a lower iteration budget, the
        L-BFGS Hessian, or another ``start`` (STARTS)."""
        if not quasi_newton and start == "cold" and (
                max_iter is None or max_iter >= self._options.get("max_iter", np.inf)):
            return self.nlp
        key = (max_iter, quasi_newton, start)
        if key not in self._limited:
            options = {**self._options}
            if max_iter is not None:
                options["max_iter"] = int(max_iter)
            if quasi_newton:  # IPOPT's L-BFGS in place of the exact Hessian
                options["extra"] = {**options["extra"], **QUASI_NEWTON}
            options["extra"] = {**options["extra"], **STARTS[start]}
            self._limited[key] = NlpSolver(self.problem.nlp, ipopt_options(**options))
        return self._limited[key]

    def solve(self, guess, max_iter=None, quasi_newton=False, near=False):
        """Solve from a guess (a Trajectory on any points, resampled onto this problem's);
        ``max_iter`` lowers the configured iteration budget (for extra starts that are only
        worth a bounded effort); ``quasi_newton``: with a limited-memory Hessian; ``near``:
        the guess is near an optimum (NEAR_OPTIMUM)."""
        tp = self.problem
        t_guess, states, controls = tp.guess_from(guess)
        return self.solve_from(tp.pack(t_guess, states.T, controls.T), max_iter, quasi_newton,
                               near=near)

    def solve_from(self, x0, max_iter=None, quasi_newton=False, multipliers=None, near=False):
        """Solve from a decision vector of this problem (e.g. another solve's iterate);
        ``multipliers``: that solve's (lam_x, lam_g), for a warm start (WARM_START)."""
        tp = self.problem
        lbx, ubx, lbg, ubg = tp.bounds()
        x0 = np.clip(x0, lbx, ubx)
        p = tp.params()
        lam_x, lam_g = multipliers if multipliers is not None else (None, None)
        start = "warm" if multipliers is not None else "near" if near else "cold"
        res = self._solver(max_iter, quasi_newton, start).solve(
            x0, lbx, ubx, lbg, ubg, p=p, lam_x0=lam_x, lam_g0=lam_g)
        return self.solution(res, p, lbg, ubg)

    def solution(self, res, p, lbg, ubg):
        tp = self.problem
        t, y, u = tp.unpack(res.x)
        viol = np.maximum(np.maximum(lbg - res.g, res.g - ubg), 0)
        worst, worst_name = 0.0, ""
        for name, sl in tp.group_slices().items():
            if sl.stop > sl.start and viol[sl].max() > worst:
                worst, worst_name = float(viol[sl].max()), name
        ct, cr = (float(v) for v in tp.cost_terms(res.x, p)[:2])  # T^2, rate integral
        return OcpSolution(tp.trajectory(t, y, u), res, worst, worst_name, ct, cr,
                           mesh=tp.mesh, scheme=tp.scheme_name,
                           controls_at_points=tp.controls_at_points(u))
