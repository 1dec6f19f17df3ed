"""Delayed inputs in the transcription: the cavity's memory (docs/cavity-physics.md, section 3).

With the delayed cavity the dynamics at a point t read the states and controls at t - a_k(y(t))
for every memory station k (the fins, the transom; a_k = L_k / |v_N(t)|). Those come from the
unknowns of the interval that holds t - a_k, through the scheme's own interpolant: the Radau
polynomial through the interval's points (Lagrange basis at the local time, a polynomial in
the unknowns, T and a_k), and the control layout's piece; before t = 0 from the trimmed
straight flight: the first point moved back along its inertial velocity, with the controls
held before the maneuver. The derivatives are exact (CasADi differentiates the expression).

The delayed quantities are unknowns of the NLP (``Links``: 7 per point and station, the
cavitator's position, velocity and sigma at the query time) tied to the source interval by
link rows, so that the dynamics' Hessian stays small (it sees 14 more inputs, not the source
interval's 4 x 13 states per station). Which interval holds each query is fixed when the NLP
is built (``link_map``, from a guess: its T and speeds); inside the NLP the local time moves
smoothly with T and the speed, and the solver re-solves on a new map when the solution's
queries left their intervals (``FamilySolver``). Sparsity: 14 unknowns more per point; each
link row reads one earlier interval's states and controls and the point's own state and T:
the Jacobian stays banded, with a band about one delay (one to two intervals) wide below the
diagonal.
"""

import casadi as ca
import numpy as np

from supercav_cli.model.vehicle import MEMORY
from supercav_cli.solve.assembly import sx_function

R_N, V_N = MEMORY.slices("r_N", "v_N")  # in the memory quantities m
SIGMA = MEMORY.index("sigma")
HISTORY = -1  # the query is before t = 0
MEMORY_PREFIX = "memory_"  # the link rows' constraint groups


def lagrange_basis(taus, x):
    """The Lagrange basis on the points ``taus`` at x (SX or number): list of len(taus)."""
    out = []
    for a, ta in enumerate(taus):
        term = 1
        for b, tb in enumerate(taus):
            if b != a:
                term = term * (x - tb) / (ta - tb)
        out.append(term)
    return out


def query_times(memory, scheme, t_final, states):
    """(n_points, n_stations) normalized times s_p - a_k(y_p) / T of every point's queries.
    ``states``: (n_points, ny) physical states at the scheme's points."""
    states = np.asarray(states, float)
    ages = np.array(memory.delays.map(len(states))(states.T).full()).T
    return np.asarray(scheme.points, float)[:, None] - ages / t_final


def link_map(memory, scheme, t_final, states, nodes):
    """(n_points, n_stations) int: the interval holding each point's query, HISTORY before 0."""
    s_query = query_times(memory, scheme, t_final, states)
    k = np.searchsorted(np.asarray(nodes, float), s_query, side="right") - 1
    k = np.clip(k, 0, len(nodes) - 2)
    return np.where(s_query < 0, HISTORY, k)


class Links:
    """The memory unknowns and their link rows. Every point p has unknowns W_pk, the memory
    quantities m (model: the cavitator's inertial position, velocity and sigma) at its query
    time for each station k; the defects and path constraints read them like states. One
    link block per (point, station) ties W_pk to the source:

        W_pk = sum_a l_a(tau) m(Y_ma, u_m(tau))     tau = (s_p - a_k(y_p)/T - s_m) / ds_m

    (the quantities at the source interval's points, through its Lagrange basis), or before
    t = 0, W_pk = m(y_0, u_before) with r_N moved back by v_N (a_k - s_p T). The blocks are
    grouped by the source's degree (or the history), one block function per group."""

    def __init__(self, ctx, scheme, memory, mapping, blend):
        self.ctx, self.scheme, self.memory, self.map = ctx, scheme, memory, mapping
        self.n_stations = mapping.shape[1]
        self.n_m = memory.quantities.size1_out(0)
        self.scale = ca.DM(np.asarray(memory.scale, float))
        self.blend = blend  # the NLP parameter of the homotopy (problem.ocp.Memory.blend)
        self.quantities = sx_function(memory.quantities)  # expanded once, read by every block
        self.delays = sx_function(memory.delays)

    def unknowns(self, w_scaled):
        """The memory quantities per station (physical) from a point's scaled unknowns."""
        n = self.n_m
        return [w_scaled[k * n:(k + 1) * n] * self.scale for k in range(self.n_stations)]

    def seen(self, w_scaled, y, u):
        """What the dynamics read at a point: blend * m + (1 - blend) * m_qs, with m_qs the
        past of a straight flight at the present state (r_N - v_N a_k, v_N, sigma), for which
        the delayed cavity is the quasi-steady one (blend 1: the delayed cavity alone)."""
        present = self.quantities(y, u)
        ages = self.delays(y)
        out = []
        for k, m in enumerate(self.unknowns(w_scaled)):
            m_qs = ca.vertcat(present[R_N] - present[V_N] * ages[k], present[V_N],
                              present[SIGMA])
            out.append(self.blend * m + (1 - self.blend) * m_qs)
        return out

    def blocks(self, block_class, p):
        """The link blocks: one group per (station, source degree or history)."""
        ctx, scheme, lay = self.ctx, self.scheme, self.ctx.layout
        degrees, nodes, ds, pts = scheme.mesh.degrees, scheme.mesh.nodes, scheme.mesh.ds, \
            scheme.points
        quantities, delays = self.quantities, self.delays
        groups = {}
        for point in range(lay.n_points):
            for k in range(self.n_stations):
                m = int(self.map[point, k])
                d = HISTORY if m == HISTORY else int(degrees[m])
                groups.setdefault((k, d), []).append((point, m))
        out = []
        for (k, d), members in groups.items():
            t_s, y_p = ctx.sym("T", 1), ctx.sym("y", lay.ny)
            w = ctx.sym("w", self.n_m)
            c = ctx.sym("c", 2)
            t_phys = t_s * ctx.time_scale
            y = ctx.state(y_p)
            age = delays(y)[k]
            if d == HISTORY:  # the straight trim flight before t = 0 (y_p is the first point)
                y0_s = ctx.sym("y0", lay.ny)
                m0 = quantities(ctx.state(y0_s), ca.DM(self.memory.history_controls))
                t_q = c[0] * t_phys - age
                source = ca.vertcat(m0[R_N] + m0[V_N] * t_q, m0[V_N], m0[SIGMA])
                z = ca.vertcat(t_s, y_p, w, y0_s)
                index = [lay.t(scheme.point_interval[[pt for pt, _ in members]])[None, :],
                         np.column_stack([lay.y(pt) for pt, _ in members]),
                         np.column_stack([lay.w(pt)[k * self.n_m:(k + 1) * self.n_m]
                                          for pt, _ in members]),
                         np.column_stack([lay.y(0) for _ in members])]
                data = np.array([[pts[pt], 0.0] for pt, _ in members]).T
            else:
                ys = [ctx.sym(f"y{a}", lay.ny) for a in range(d + 1)]
                slots = [ctx.sym(f"u{j}", lay.nu) for j in range(scheme.controls.slots)]
                tau = (c[0] - age / t_phys) / c[1]  # may leave [0, 1] a little: extrapolated
                basis = lagrange_basis(scheme.local_taus(d), tau)
                local_taus = scheme.local_taus(d)
                source = sum(b * quantities(ctx.state(v), scheme.control_at(slots, ta, ctx))
                             for b, v, ta in zip(basis, ys, local_taus))
                z = ca.vertcat(t_s, y_p, w, *ys, *slots)
                index = [lay.t(scheme.point_interval[[pt for pt, _ in members]])[None, :],
                         np.column_stack([lay.y(pt) for pt, _ in members]),
                         np.column_stack([lay.w(pt)[k * self.n_m:(k + 1) * self.n_m]
                                          for pt, _ in members])]
                index += [np.column_stack([lay.y(scheme.interval_points[m][a])
                                           for _, m in members]) for a in range(d + 1)]
                index.append(np.column_stack([scheme.control_index(ctx, [m])[:, 0]
                                              for _, m in members]))
                data = np.array([[pts[pt] - nodes[m], ds[m]] for pt, m in members]).T
            rows = (w * self.scale - source) / self.scale
            name = f"{MEMORY_PREFIX}s{k}_{'h' if d == HISTORY else f'd{d}'}"
            block = block_class(name, ca.Function(name, [z, c, p], [rows]), np.vstack(index),
                                data)
            block.w_rows = np.arange(1 + lay.ny, 1 + lay.ny + self.n_m)  # where W sits in z
            block.row_times = np.repeat(pts[[pt for pt, _ in members]], self.n_m)
            block.row_states = np.full(block.row_times.shape, -1)
            out.append(block)
        return out


# how far (in units of its interval) a query may move out of the interval the NLP reads it
# from before the problem is solved again on a new map: the source polynomial is then
# extrapolated by at most half an interval, and the flight (the true delayed dynamics) checks
# the result in any case
MAP_SLACK = 0.5


def map_fits(mapping, memory, scheme, t_final, states, nodes):
    """Whether every query of a trajectory (T, states at the scheme's points) is within
    MAP_SLACK of the interval ``mapping`` reads it from (history: before that slack of the
    first interval)."""
    nodes = np.asarray(nodes, float)
    ds = np.diff(nodes)
    s_query = query_times(memory, scheme, t_final, states)
    hist = mapping == HISTORY
    m = np.where(hist, 0, mapping)
    tau = (s_query - nodes[m]) / ds[m]
    ok_hist = tau <= MAP_SLACK  # before a half of the first interval
    ok_src = (tau >= -MAP_SLACK) & (tau <= 1 + MAP_SLACK)
    return bool(np.all(np.where(hist, ok_hist, ok_src)))
