"""Direct transcription of an OptimalControlProblem onto a grid (spec section 7, eq. 48-50).

t = s T with 0 = s_0 < ... < s_n = 1, h_i = T (s_{i+1} - s_i); states at the nodes, controls
constant on each interval, unknowns x = (T, y_0..y_n, u_0..u_{n-1}), all scaled (the NLP sees
y / state_scale, u / control_scale, T / T_scale) and every constraint row divided by the scale of
the quantity it constrains. Schemes are swappable: ``midpoint`` (the paper's reference) and
``trapezoidal``.

The NLP is built once per (problem structure, grid); ``bounds()`` reads the numeric data of
the problem each time, so continuation changes depths and headings without rebuilding.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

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

    def split(self, x):
        """(T, Y (ny x n+1), U (nu x n)) from a (symbolic or numeric) decision vector."""
        ny, nu, n = self.ny, self.nu, self.n
        t = x[0]
        y = ca.reshape(x[1:1 + (n + 1) * ny], ny, n + 1)
        u = ca.reshape(x[1 + (n + 1) * ny:], nu, n)
        return t, y, u


class TranscribedProblem:
    def __init__(self, ocp, nodes, scheme="midpoint", expand=True, time_scale=1.0):
        if scheme not in SCHEMES:
            raise ValueError(f"unknown scheme '{scheme}' (allowed: {', '.join(SCHEMES)})")
        self.ocp, self.scheme = ocp, scheme
        self.nodes = check_grid(nodes)
        self.ds = np.diff(self.nodes)
        n, ny, nu = len(self.ds), ocp.n_states, ocp.n_controls
        self.layout = Layout(n, ny, nu)
        self.time_scale = float(time_scale)
        self._build(expand)

    # ------------------------------------------------------------------ NLP structure
    def _build(self, expand):
        ocp, lay = self.ocp, self.layout
        n, ny, nu = lay.n, lay.ny, lay.nu
        ys, us = ca.DM(ocp.state_scale), ca.DM(ocp.control_scale)
        # expand=True: one scalar (SX) graph for the whole NLP. Measured on the 80-interval
        # dive: its exact Hessian costs 15 ms against 45 ms for MX over map(), for a one-off
        # build of ~6 s instead of ~1 s. expand=False keeps MX (quick builds, slower solves).
        sym = ca.SX if expand else ca.MX

        def fn(f):
            return f.expand() if expand and f.is_a("MXFunction") else f

        def params(f, index):
            """p for functions that use the problem's parameters; declared YAML constraints
            take none (an empty input)."""
            return p if f.size1_in(index) == p.numel() else ca.DM.zeros(f.size1_in(index))

        xs = sym.sym("x", lay.size)
        p = sym.sym("p", len(ocp.parameters))
        t_s, y_s, u_s = lay.split(xs)
        t_final = t_s * self.time_scale
        y = y_s * ca.repmat(ys, 1, n + 1)
        u = u_s * ca.repmat(us, 1, n)
        h = t_final * ca.DM(self.ds).T  # 1 x n

        dyn = fn(ocp.dynamics)
        if self.scheme == "midpoint":
            f = dyn.map(n)(0.5 * (y[:, :-1] + y[:, 1:]), u)
            defect = y[:, 1:] - y[:, :-1] - ca.repmat(h, ny, 1) * f
        else:
            fmap = dyn.map(n)
            f = 0.5 * (fmap(y[:, :-1], u) + fmap(y[:, 1:], u))
            defect = y[:, 1:] - y[:, :-1] - ca.repmat(h, ny, 1) * f
        # frozen states are constants of the problem: their dynamics rows would only repeat it
        active = [i for i in range(ny) if i not in ocp.frozen_states]
        groups = [("dynamics", ca.vec((defect / ca.repmat(ys, 1, n))[active, :]))]

        # control rates: du_i = u_i - u_{i-1}, with u_{-1} the control held before t = 0
        u_prev = ca.horzcat(ca.DM(ocp.control_before), u[:, :-1]) if ocp.control_before is not None \
            else u[:, :-1]
        u_next = u if ocp.control_before is not None else u[:, 1:]
        du = u_next - u_prev
        h_full = ca.horzcat(h[0], h) if ocp.control_before is not None else h
        h_mid = 0.5 * (h_full[:-1] + h_full[1:])  # time between interval centres
        rated = [i for i in range(nu) if np.isfinite(ocp.control_rate[i])]
        self.rated = rated
        if rated:
            rate = ca.DM(ocp.control_rate[rated])
            m = du.shape[1]
            du_r = du[rated, :]
            lim = ca.repmat(rate, 1, m) * ca.repmat(h_mid, len(rated), 1)
            scale = ca.repmat(us[rated], 1, m)
            groups.append(("rate_upper", ca.vec((du_r - lim) / scale)))
            groups.append(("rate_lower", ca.vec((du_r + lim) / scale)))

        # cost: w_T T^2 + alpha * sum |du / range|^2 / h_mid  (integral of normalized rates^2)
        norm = ca.DM(ocp.rate_normalization)
        w = ca.DM(ocp.rate_weights)
        du_n = du / ca.repmat(norm, 1, du.shape[1])
        rate_cost = ca.sum2(ca.sum1(ca.repmat(w, 1, du.shape[1]) * du_n**2) / h_mid)
        cost = ocp.time_weight * t_final**2 + ocp.rate_weight * rate_cost

        y_end, u_end = y[:, -1], u[:, -1]
        for c in ocp.terminal:
            groups.append((c.name, fn(c.function)(y_end, u_end, t_final,
                                                   params(c.function, 3))))
        for c in ocp.events:
            k = int(np.argmin(np.abs(self.nodes - c.s)))
            groups.append((c.name, fn(c.function)(y[:, k], params(c.function, 1))))
        if ocp.path:
            u_nodes = ca.horzcat(u, u[:, -1])
            for c in ocp.path:
                pc = params(c.function, 2)
                groups.append((c.name, ca.vec(fn(c.function).map(n + 1)(y, u_nodes,
                                                                  ca.repmat(pc, 1, n + 1)))))
        if ocp.integrals:
            y_mid = 0.5 * (y[:, :-1] + y[:, 1:])
            for c in ocp.integrals:
                pc = params(c.function, 2)
                vals = fn(c.function).map(n)(y_mid, u, ca.repmat(pc, 1, n))
                groups.append((c.name, ca.mtimes(vals, h.T)))

        self.groups = [(name, expr.numel()) for name, expr in groups]
        g = ca.vertcat(*[expr for _, expr in groups])
        self.nlp = {"x": xs, "f": cost, "g": g, "p": p}
        self.cost_terms = ca.Function("cost_terms", [xs, p], [t_final**2, rate_cost])

    # ------------------------------------------------------------------ numeric data
    def bounds(self):
        """lbx, ubx, lbg, ubg from the problem's current numeric data."""
        ocp, lay = self.ocp, self.layout
        n, ny, nu = lay.n, lay.ny, lay.nu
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
