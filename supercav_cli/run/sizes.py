"""The NLPs a run would solve, built but not solved (the commands' --dry-run)."""

import math
from dataclasses import dataclass

from supercav_cli.run.family_solver import build_maneuver, grid_mesh
from supercav_cli.run.staged import trim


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
