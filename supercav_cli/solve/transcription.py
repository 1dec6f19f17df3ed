"""Direct transcription of an OptimalControlProblem onto a grid (spec section 7, eq. 48-50).

t = s T with 0 = s_0 < ... < s_n = 1, h_i = T (s_{i+1} - s_i); states at the nodes, controls
constant on each interval, unknowns x = (T, y_0..y_n, u_0..u_{n-1}), all scaled (the NLP sees
y / state_scale, u / control_scale, T / T_scale) and every constraint row divided by the scale of
the quantity it constrains. Schemes are swappable: ``midpoint`` (the paper's reference) and
``trapezoidal``.

The NLP is a sum of small *blocks*: one scalar (SX) function of a few local unknowns (e.g. the
defect of one interval, of T, y_k, y_k+1 and u_k), repeated over the grid. Its derivatives are
taken once, on the block, and assembled into the NLP's sparse Jacobian and Hessian by a
constant sparse matrix (``solve/assembly.py``). Measured on the 80-interval dive: the whole-NLP
scalar graph took 5-13 s to differentiate and 15 ms per Hessian; blocks take well under a second
to build and evaluate faster, and the build no longer grows with the grid.

The NLP is built once per (problem structure, grid); ``bounds()`` and ``params()`` read the
numeric data of the problem each time, so continuation changes depths, headings, target paths
and cost weights without rebuilding.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.solve.assembly import Block, assemble

SCHEMES = ("midpoint", "trapezoidal")


def uniform_grid(intervals):
    return np.linspace(0.0, 1.0, intervals + 1)


def geometric_grid(intervals, ratio):
    """Steps growing by ``ratio`` from the start: fine where the maneuver begins."""
    steps = ratio ** np.arange(intervals)
    nodes = np.concatenate([[0.0], np.cumsum(steps)])
    return nodes / nodes[-1]


def check_grid(nodes):
    nodes = np.asarray(nodes, float)
    if nodes.ndim != 1 or len(nodes) < 3:
        raise ValueError("a grid needs at least 3 nodes (2 intervals)")
    if abs(nodes[0]) > 1e-12 or abs(nodes[-1] - 1) > 1e-12:
        raise ValueError("grid nodes must run from 0 to 1")
    if np.any(np.diff(nodes) <= 0):
        raise ValueError("grid nodes must be strictly increasing")
    return nodes


@dataclass
class Layout:
    """Where T, the states and the controls sit in the decision vector."""

    n: int
    ny: int
    nu: int

    @property
    def size(self):
        return 1 + (self.n + 1) * self.ny + self.n * self.nu

    def y(self, k):
        """Decision-vector indices of the states at node k."""
        return 1 + k * self.ny + np.arange(self.ny)

    def u(self, k):
        """Decision-vector indices of the controls of interval k."""
        return 1 + (self.n + 1) * self.ny + k * self.nu + np.arange(self.nu)


def _sx(f):
    """An SX version of a CasADi Function, so that blocks are scalar graphs."""
    return f.expand() if f.is_a("MXFunction") else f


class TranscribedProblem:
    def __init__(self, ocp, nodes, scheme="midpoint", time_scale=1.0, compiler=None):
        if scheme not in SCHEMES:
            raise ValueError(f"unknown scheme '{scheme}' (allowed: {', '.join(SCHEMES)})")
        self.ocp, self.scheme = ocp, scheme
        self.nodes = check_grid(nodes)
        self.ds = np.diff(self.nodes)
        n, ny, nu = len(self.ds), ocp.n_states, ocp.n_controls
        self.layout = Layout(n, ny, nu)
        self.time_scale = float(time_scale)
        self.n_user_params = len(ocp.parameters)
        # NLP parameters: the problem's own (e.g. a target's path), then the two cost weights,
        # so that an alpha study re-solves instead of rebuilding
        self.n_params = self.n_user_params + 2
        constraints, costs = self._blocks()
        self.functions, self.nlp, self.groups = assemble(constraints, costs, self.layout.size,
                                                         self.n_params, compiler)
        self.cost_terms = self.functions["cost_terms"]  # (x, p) -> (T^2, rate integral)

    def params(self):
        """The NLP parameter vector for the problem's current data."""
        ocp = self.ocp
        return np.concatenate([np.asarray(ocp.parameters, float),
                               [ocp.time_weight, ocp.rate_weight]])

    # ------------------------------------------------------------------ blocks
    def _blocks(self):
        ocp, lay = self.ocp, self.layout
        n, ny, nu = lay.n, lay.ny, lay.nu
        ys, us = ocp.state_scale, ocp.control_scale
        p = ca.SX.sym("p", self.n_params)
        p_user = p[:self.n_user_params]
        w_time, w_rate = self.n_user_params, self.n_user_params + 1
        ts = self.time_scale
        nodes_y = np.column_stack([lay.y(k) for k in range(n + 1)])  # (ny, n+1)
        nodes_u = np.column_stack([lay.u(k) for k in range(n)])  # (nu, n)
        i_t = np.zeros((1, n), int)

        def sym(name, size):
            return ca.SX.sym(name, size)

        def user_p(f, index):
            """p for functions that use the problem's parameters; declared YAML constraints
            take none (an empty input)."""
            return p_user if f.size1_in(index) == self.n_user_params else \
                ca.DM.zeros(f.size1_in(index))

        constraints, costs = [], []
        dyn = _sx(ocp.dynamics)

        # ---- dynamics defects, one block per interval
        t_s, ya_s, yb_s, u_s, ds = (sym("T", 1), sym("ya", ny), sym("yb", ny), sym("u", nu),
                                    sym("ds", 1))
        ya, yb, u, h = ya_s * ys, yb_s * ys, u_s * us, t_s * ts * ds
        if self.scheme == "midpoint":
            f = dyn(0.5 * (ya + yb), u)
        else:
            f = 0.5 * (dyn(ya, u) + dyn(yb, u))
        # frozen states are constants of the problem: their dynamics rows would only repeat it
        active = [i for i in range(ny) if i not in ocp.frozen_states]
        defect = ((yb - ya - h * f) / ys)[active]
        z = ca.vertcat(t_s, ya_s, yb_s, u_s)
        constraints.append(Block("dynamics", ca.Function("defect", [z, ds, p], [defect]),
                                 np.vstack([i_t, nodes_y[:, :-1], nodes_y[:, 1:], nodes_u]),
                                 self.ds[None, :]))

        # ---- control rates and the rate cost, one block per pair of consecutive controls.
        # du_k = u_k - u_{k-1} with u_{-1} the control held before t = 0 (when given). The
        # first pair then reads u_0 twice with weight ``a`` = 0 on the second read.
        h_full = np.concatenate([[self.ds[0]], self.ds]) if ocp.control_before is not None \
            else self.ds
        h_mid = 0.5 * (h_full[:-1] + h_full[1:])  # time between interval centres, per unit T
        if ocp.control_before is not None:
            prev_cols = np.column_stack([nodes_u[:, 0], nodes_u[:, :-1]])
            next_cols = nodes_u
            before = np.tile(np.asarray(ocp.control_before, float)[:, None], (1, n))
            a = np.ones(n)
            a[0], before[:, 1:] = 0.0, 0.0
        else:
            prev_cols, next_cols = nodes_u[:, :-1], nodes_u[:, 1:]
            before, a = np.zeros((nu, n - 1)), np.ones(n - 1)
        m = len(h_mid)
        up_s, un_s, c = sym("u_prev", nu), sym("u_next", nu), sym("c", 2 + nu)
        hm, weight_prev, u_before = c[0], c[1], c[2:]
        du = un_s * us - (weight_prev * up_s * us + (1 - weight_prev) * u_before)
        dt = t_s * ts * hm
        z = ca.vertcat(t_s, up_s, un_s)
        index = np.vstack([np.zeros((1, m), int), prev_cols, next_cols])
        data = np.vstack([h_mid[None, :], a[None, :], before])
        rated = [i for i in range(nu) if np.isfinite(ocp.control_rate[i])]
        self.rated = rated
        if rated:
            rate = ca.DM(np.asarray(ocp.control_rate, float)[rated])
            scale = ca.DM(us[rated])
            constraints.append(Block("rate_upper", ca.Function(
                "rate_upper", [z, c, p], [(du[rated] - rate * dt) / scale]), index, data))
            constraints.append(Block("rate_lower", ca.Function(
                "rate_lower", [z, c, p], [(du[rated] + rate * dt) / scale]), index, data))
        # integral of normalized rates squared: sum_k w . (du_k / range)^2 / dt_k
        du_n = du / ca.DM(ocp.rate_normalization)
        rate_term = ca.dot(ca.DM(ocp.rate_weights), du_n**2) / dt
        costs.append(Block("rate_cost", ca.Function("rate_cost", [z, c, p], [rate_term]),
                           index, data, weight=w_rate))
        zt = sym("T", 1)
        costs.insert(0, Block("time_cost", ca.Function("time_cost", [zt, sym("c", 0), p],
                                                       [(zt * ts)**2]),
                              np.zeros((1, 1), int), np.zeros((0, 1)), weight=w_time))

        # ---- terminal constraints on (y(T), u of the last interval, T, p)
        yn_s, un_last = sym("y", ny), sym("u", nu)
        z = ca.vertcat(t_s, yn_s, un_last)
        index = np.concatenate([[0], lay.y(n), lay.u(n - 1)])[:, None]
        for con in ocp.terminal:
            fc = _sx(con.function)
            out = fc(yn_s * ys, un_last * us, t_s * ts, user_p(fc, 3))
            constraints.append(Block(con.name, ca.Function(con.name, [z, sym("c", 0), p],
                                                           [out]), index, np.zeros((0, 1))))
        # ---- interior events at the node nearest to s
        for con in ocp.events:
            k = int(np.argmin(np.abs(self.nodes - con.s)))
            fc = _sx(con.function)
            out = fc(yn_s * ys, user_p(fc, 1))
            constraints.append(Block(con.name, ca.Function(con.name, [yn_s, sym("c", 0), p],
                                                           [out]),
                                     lay.y(k)[:, None], np.zeros((0, 1))))
        # ---- path constraints at every node; node n uses the last interval's control
        z = ca.vertcat(yn_s, un_last)
        u_at_nodes = np.column_stack([nodes_u, nodes_u[:, -1:]])
        for con in ocp.path:
            fc = _sx(con.function)
            out = fc(yn_s * ys, un_last * us, user_p(fc, 2))
            constraints.append(Block(con.name, ca.Function(con.name, [z, sym("c", 0), p],
                                                           [out]),
                                     np.vstack([nodes_y, u_at_nodes]), np.zeros((0, n + 1))))
        # ---- integral constraints: sum_k h_k L(y_mid, u_k, p)
        z = ca.vertcat(t_s, ya_s, yb_s, u_s)
        for con in ocp.integrals:
            fc = _sx(con.function)
            out = h * fc(0.5 * (ya + yb), u, user_p(fc, 2))
            constraints.append(Block(con.name, ca.Function(con.name, [z, ds, p], [out]),
                                     np.vstack([i_t, nodes_y[:, :-1], nodes_y[:, 1:], nodes_u]),
                                     self.ds[None, :], reduce=True))
        return constraints, costs

    # ------------------------------------------------------------------ numeric data
    def bounds(self):
        """lbx, ubx, lbg, ubg from the problem's current numeric data."""
        ocp, lay = self.ocp, self.layout
        n = lay.n
        ylo = np.tile(ocp.state_lower[:, None], (1, n + 1))
        yhi = np.tile(ocp.state_upper[:, None], (1, n + 1))
        ylo[:, 0], yhi[:, 0] = np.maximum(ylo[:, 0], ocp.initial_lower), np.minimum(
            yhi[:, 0], ocp.initial_upper)
        for i in ocp.frozen_states:
            ylo[i, :], yhi[i, :] = ylo[i, 0], yhi[i, 0]
        ylo[:, -1], yhi[:, -1] = np.maximum(ylo[:, -1], ocp.terminal_lower), np.minimum(
            yhi[:, -1], ocp.terminal_upper)
        ulo = np.tile(np.asarray(ocp.control_lower, float)[:, None], (1, n))
        uhi = np.tile(np.asarray(ocp.control_upper, float)[:, None], (1, n))
        ulo[:, -1] = np.maximum(ulo[:, -1], ocp.terminal_control_lower)
        uhi[:, -1] = np.minimum(uhi[:, -1], ocp.terminal_control_upper)
        t_lo, t_hi = ocp.final_time
        lbx = self.pack(t_lo, ylo, ulo)
        ubx = self.pack(t_hi, yhi, uhi)

        lbg, ubg = [], []
        for name, size in self.groups:
            if name == "dynamics":
                lo, hi = np.zeros(size), np.zeros(size)
            elif name == "rate_upper":
                lo, hi = np.full(size, -np.inf), np.zeros(size)
            elif name == "rate_lower":
                lo, hi = np.zeros(size), np.full(size, np.inf)
            else:
                c = self._constraint(name)
                reps = size // np.size(c.lower)
                lo, hi = np.tile(c.lower, reps), np.tile(c.upper, reps)
            lbg.append(lo)
            ubg.append(hi)
        return lbx, ubx, np.concatenate(lbg), np.concatenate(ubg)

    def _constraint(self, name):
        for c in self.ocp.terminal + self.ocp.events + self.ocp.path + self.ocp.integrals:
            if c.name == name:
                return c
        raise KeyError(name)

    def pack(self, t_final, states, controls):
        """Scaled decision vector from T, states (ny x n+1) and controls (nu x n)."""
        ocp = self.ocp
        ys = np.asarray(states, float) / ocp.state_scale[:, None]
        us = np.asarray(controls, float) / ocp.control_scale[:, None]
        return np.concatenate([[t_final / self.time_scale], ys.ravel(order="F"),
                               us.ravel(order="F")])

    def unpack(self, x):
        """(T, states (n+1 x ny), controls (n x nu)) in physical units."""
        lay, ocp = self.layout, self.ocp
        x = np.asarray(x, float)
        n, ny, nu = lay.n, lay.ny, lay.nu
        t_final = x[0] * self.time_scale
        y = x[1:1 + (n + 1) * ny].reshape(ny, n + 1, order="F") * ocp.state_scale[:, None]
        u = x[1 + (n + 1) * ny:].reshape(nu, n, order="F") * ocp.control_scale[:, None]
        return t_final, y.T, u.T

    def group_slices(self):
        out, start = {}, 0
        for name, size in self.groups:
            out[name] = slice(start, start + size)
            start += size
        return out
