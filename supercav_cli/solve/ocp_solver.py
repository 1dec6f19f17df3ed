"""Solve a transcribed OptimalControlProblem with IPOPT; the NLP is built once and re-solved."""

from dataclasses import dataclass

import numpy as np

from supercav_cli.solve.ipopt import NlpResult, NlpSolver, ipopt_options
from supercav_cli.solve.transcription import TranscribedProblem


@dataclass
class OcpSolution:
    t_final: float
    time: np.ndarray  # (n+1,) node times
    states: np.ndarray  # (n+1, ny) at the nodes
    controls: np.ndarray  # (n, nu) on the intervals
    nlp: NlpResult
    max_violation: float  # largest violation of any constraint row (scaled units)
    worst_group: str  # constraint group with that violation
    cost_time: float  # T^2
    cost_rates: float  # integral of normalized control rates squared

    @property
    def success(self):
        return self.nlp.success

    @property
    def status(self):
        return self.nlp.status


class OcpSolver:
    def __init__(self, ocp, nodes, scheme="midpoint", solver_options=None, time_scale=1.0,
                 compiler=None):
        self.problem = tp = TranscribedProblem(ocp, nodes, scheme, time_scale=time_scale,
                                               compiler=compiler)
        derivatives = {k: tp.functions[k] for k in ("grad_f", "jac_g", "hess_lag")}
        options = dict(solver_options or {})
        options["extra"] = {**options.get("extra", {}), **derivatives}
        self._options = options
        self.nlp = NlpSolver(tp.nlp, ipopt_options(**options))
        self._limited = {}  # max_iter -> the same NLP with a smaller iteration budget (~7 ms)

    @property
    def ocp(self):
        return self.problem.ocp

    def _solver(self, max_iter):
        if max_iter is None or max_iter >= self._options.get("max_iter", np.inf):
            return self.nlp
        if max_iter not in self._limited:
            self._limited[max_iter] = NlpSolver(self.problem.nlp, ipopt_options(
                **{**self._options, "max_iter": int(max_iter)}))
        return self._limited[max_iter]

    def solve(self, t_final, states, controls, max_iter=None):
        """Solve from a guess; ``max_iter`` lowers the configured iteration budget (for
        extra starts that are only worth a bounded effort)."""
        tp = self.problem
        lbx, ubx, lbg, ubg = tp.bounds()
        x0 = tp.pack(t_final, states.T, controls.T)
        x0 = np.clip(x0, lbx, ubx)
        p = tp.params()
        res = self._solver(max_iter).solve(x0, lbx, ubx, lbg, ubg, p=p)
        t, y, u = tp.unpack(res.x)
        viol = np.maximum(np.maximum(lbg - res.g, res.g - ubg), 0)
        worst, worst_name = 0.0, ""
        for name, sl in tp.group_slices().items():
            if sl.stop > sl.start and viol[sl].max() > worst:
                worst, worst_name = float(viol[sl].max()), name
        ct, cr = (float(v) for v in tp.cost_terms(res.x, p))
        return OcpSolution(t, tp.nodes * t, y, u, res, worst, worst_name, ct, cr)
