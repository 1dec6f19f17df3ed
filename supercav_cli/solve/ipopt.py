"""A thin, reusable wrapper around CasADi's IPOPT interface.

Build a solver once (``NlpSolver``), then call it many times with new bounds, parameters and
initial guesses: continuation re-solves instead of rebuilding.
"""

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from supercav_cli import interrupt

SUCCESS_STATUSES = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}


@dataclass
class NlpResult:
    x: np.ndarray
    objective: float
    status: str
    success: bool
    iterations: int
    wall_time: float
    g: np.ndarray
    lam_x: np.ndarray = field(repr=False, default=None)
    lam_g: np.ndarray = field(repr=False, default=None)
    timings: dict = field(default_factory=dict)


def ipopt_options(tol=1e-8, max_iter=500, max_wall_time=300.0, max_cpu_time=None,
                  print_level=0, mu_strategy="adaptive", mumps_pivtol=1e-8,
                  nlp_scaling="gradient-based",
                  mu_max=None, extra=None, final=None):
    """IPOPT options; ``final`` (the overrides for solves from a neighbouring solution,
    config solver.final) is applied by run.family_solver.FamilySolver, not here."""
    opts = {
        "ipopt.mu_strategy": mu_strategy,
        # Fixed variables (initial state, held controls, frozen states) as tightly bounded
        # variables (relative width 1e-8) instead of IPOPT's default of removing them:
        # measured on the planar dive, removal stalled IPOPT at 1000 iterations on the first
        # step while this converges (~400 iterations, then ~20 per continuation step).
        "ipopt.fixed_variable_treatment": "relax_bounds",
        # MUMPS' threshold for numerical pivoting (IPOPT default 1e-6; IPOPT raises it itself
        # when a factorization is inaccurate). Measured on the 40 -> 50 deg turn step: with
        # 1e-6 delayed pivots made 60 iterations take 28 s, with 1e-8 they take 0.8 s.
        "ipopt.mumps_pivtol": float(mumps_pivtol),
        # Measured for the solves of the Radau transcription from the continuation's
        # solution (solver.final): IPOPT's gradient-based scaling on top of the
        # transcription's own slowed the final convergence of the 90 deg intercept on a
        # refined mesh to a crawl (318 iterations, 34 s; without it 33, 3.2 s), and the
        # adaptive barrier strategy jumped to mu = 0.04 from the midpoint solution of the 10
        # and 50 deg turns and crawled for 651 and 321 iterations (with mu <= 1e-3: 24, 38).
        # The continuation steps keep IPOPT's defaults: without the scaling, the first
        # midpoint intercept step took 263 s of MUMPS pivoting, and with mu <= 1e-3 the 90
        # deg intercept ended in a local optimum 0.23 s slower.
        "ipopt.nlp_scaling_method": nlp_scaling,
        "ipopt.tol": tol,
        "ipopt.max_iter": int(max_iter),
        "ipopt.max_wall_time": float(max_wall_time),
        "ipopt.print_level": int(print_level),
        "ipopt.sb": "yes",
        "print_time": False,
        "error_on_fail": False,
        # NaN/Inf in an evaluation: no CasADi warning per evaluation on stderr; the failure is
        # reported once, located, by supercav_cli/solve/diagnostics.py
        "show_eval_warnings": False,
    }
    if max_cpu_time is not None:
        opts["ipopt.max_cpu_time"] = float(max_cpu_time)
    if mu_max is not None:  # unset, IPOPT bounds mu by 1000 x the initial complementarity
        opts["ipopt.mu_max"] = float(mu_max)
    opts.update(extra or {})
    return opts


class NlpSolver:
    """IPOPT on a CasADi NLP dict {x, f, g, p}; parameters default to an empty vector."""

    def __init__(self, nlp, options):
        self.has_p = "p" in nlp and nlp["p"].numel() > 0
        self.solver = ca.nlpsol("nlp", "ipopt", nlp, options)

    def solve(self, x0, lbx, ubx, lbg, ubg, p=None, lam_x0=None, lam_g0=None):
        args = dict(x0=x0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        if self.has_p:
            args["p"] = p
        if lam_x0 is not None:
            args["lam_x0"], args["lam_g0"] = lam_x0, lam_g0
        start = time.perf_counter()
        with interrupt.quiet_casadi():
            sol = self.solver(**args)
        wall = time.perf_counter() - start
        interrupt.check()  # CasADi turns a signal inside IPOPT into a failed solve
        stats = self.solver.stats()
        status = stats.get("return_status", "unknown")
        timings = {k: v for k, v in stats.items() if k.startswith("t_wall_")}
        return NlpResult(
            x=np.array(sol["x"].full()).ravel(),
            objective=float(sol["f"]),
            status=status,
            success=bool(stats.get("success", False)) and status in SUCCESS_STATUSES,
            iterations=int(stats.get("iter_count", -1)),
            wall_time=wall,
            g=np.array(sol["g"].full()).ravel(),
            lam_x=np.array(sol["lam_x"].full()).ravel(),
            lam_g=np.array(sol["lam_g"].full()).ravel(),
            timings=timings,
        )
