"""Direct transcription of an OptimalControlProblem onto a mesh (spec section 7, eq. 48-50).

t = s T with 0 = s_0 < ... < s_n = 1. A *scheme* (``solve/schemes/``: midpoint, trapezoidal,
radau) places the states at its points and writes the defect rows; a *control layout*
(``solve/controls.py``: constant per interval or linear between nodes) says how the controls
act. Everything else is the problem's and written once here, whatever the scheme: the cost
(T^2 and the control-rate integral), the rate bounds, the terminal, event, path and integral
constraints, and the bounds. Unknowns x = (T, y at every point, control values), all scaled
(the NLP sees y / state_scale, u / control_scale, T / T_scale), and every constraint row is
divided by the scale of the quantity it constrains.

The NLP is a sum of small *blocks*: one scalar (SX) function of a few local unknowns (e.g. the
defect of one interval), repeated over the mesh. Its derivatives are taken once, on the block,
and assembled into the NLP's sparse Jacobian and Hessian by a constant sparse matrix
(``solve/assembly.py``). Measured on the 80-interval dive: the whole-NLP scalar graph took
5-13 s to differentiate and 15 ms per Hessian; blocks take well under a second to build and
evaluate faster, and the build no longer grows with the grid.

The NLP is built once per (problem structure, mesh); ``bounds()`` and ``params()`` read the
numeric data of the problem each time, so continuation changes depths, headings, target paths
and cost weights without rebuilding.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.solve.assembly import Block, assemble
from supercav_cli.solve.assembly import sx_function as _sx
from supercav_cli.solve.memory import MEMORY_PREFIX, Links, link_map
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.schemes import SCHEMES, make_scheme
from supercav_cli.solve.schemes.base import BlockContext

__all__ = ["SCHEMES", "Layout", "TranscribedProblem"]


@dataclass
class Layout:
    """Where T, the states (at every point) and the control values sit in the decision
    vector: T (one copy, or one per interval), then the states point by point, then the
    control values."""

    n_points: int
    ny: int
    n_values: int
    nu: int
    n_time: int = 1  # copies of T: 1, or one per mesh interval (linked by equality rows)
    n_links: int = 0  # memory unknowns per point (solve/memory.py), after the controls

    @property
    def size(self):
        return self.link_start + self.n_points * self.n_links

    @property
    def link_start(self):
        return self.control_start + self.n_values * self.nu

    def w(self, k):
        """Decision-vector indices of the memory unknowns of point k."""
        return self.link_start + k * self.n_links + np.arange(self.n_links)

    @property
    def state_start(self):
        return self.n_time

    @property
    def control_start(self):
        return self.n_time + self.n_points * self.ny

    def t(self, intervals):
        """Decision-vector index of the T read by each of the given intervals."""
        intervals = np.asarray(intervals, int)
        return intervals if self.n_time > 1 else np.zeros_like(intervals)

    def y(self, k):
        """Decision-vector indices of the states at point k."""
        return self.state_start + k * self.ny + np.arange(self.ny)

    def u(self, k):
        """Decision-vector indices of control value k."""
        return self.control_start + k * self.nu + np.arange(self.nu)


DEFECT_PREFIX = "dynamics"


class TranscribedProblem:
    """``time_copies``: one copy of T per mesh interval, linked by equality rows, instead of
    one T read by every block (default: for schemes with a degree). A single T is a dense
    column of the KKT matrix: measured on the 100-interval Radau turn, 79 ms per iteration with
    one T and 39 ms with the copies (same 21-22 iterations, same optimum). ``memory=False``:
    a problem with a delayed cavity transcribed with its quasi-steady dynamics (the start of
    the delayed solve, run/strategies.py)."""

    def __init__(self, ocp, mesh, scheme="midpoint", controls=None, time_scale=1.0,
                 compiler=None, time_copies=None, eliminate_frozen=None, memory_map=None,
                 memory=True):
        if not isinstance(mesh, Mesh):
            mesh = Mesh(np.asarray(mesh, float), 1)
        self.ocp, self.mesh = ocp, mesh
        self.scheme = make_scheme(scheme, mesh, controls)
        self.scheme_name = scheme
        self.control_layout = self.scheme.controls
        self.nodes = mesh.nodes
        self.ds = mesh.ds
        self.points = self.scheme.points
        self.control_knots = self.control_layout.knots(mesh)
        if time_copies is None:
            time_copies = self.scheme.uses_degrees
        if eliminate_frozen is None:
            eliminate_frozen = self.scheme.uses_degrees
        self.frozen = [i for i in range(ocp.n_states) if i in ocp.frozen_states]
        self.eliminated = bool(eliminate_frozen and self.frozen)
        self.local_states = [i for i in range(ocp.n_states)
                             if not (self.eliminated and i in self.frozen)]
        self.time_scale = float(time_scale)
        # the delayed inputs: which interval holds each point's queries (solve/memory.py)
        self.memory_map, n_links = None, 0
        if memory and ocp.memory is not None and self.scheme.supports_memory:
            if memory_map is None:  # the initial state flown straight for the guessed T
                guess = np.tile(np.asarray(ocp.initial_lower, float), (len(self.points), 1))
                memory_map = link_map(ocp.memory, self.scheme, self.time_scale, guess,
                                      self.nodes)
            self.memory_map = np.asarray(memory_map, int)
            n_links = self.memory_map.shape[1] * ocp.memory.quantities.size1_out(0)
        self.layout = Layout(self.scheme.n_points, len(self.local_states),
                             self.control_layout.count(mesh), ocp.n_controls,
                             mesh.n if time_copies else 1, n_links)
        self.n_user_params = len(ocp.parameters)
        # NLP parameters: the problem's own (e.g. a target's path), then the two cost weights,
        # so that an alpha study re-solves instead of rebuilding, then the values of the
        # frozen states when they are eliminated
        self.n_params = self.n_user_params + 2 + (len(self.frozen) if self.eliminated else 0)
        self.running_weight_index = None
        if ocp.running_cost is not None:  # its weight last, after the frozen values
            self.running_weight_index = self.n_params
            self.n_params += 1
        self.blend_index = None
        if self.memory_map is not None:  # the quasi-steady-to-delayed homotopy, then
            self.blend_index = self.n_params
            self.n_params += 1
        constraints, costs = self._blocks()
        self.row_info = {b.name: (b.row_times, b.row_states) for b in constraints
                         if b.row_times is not None}
        self.functions, self.nlp, self.groups = assemble(constraints, costs, self.layout.size,
                                                         self.n_params, compiler)
        self.cost_terms = self.functions["cost_terms"]  # (x, p) -> (T^2, rate integral)

    @property
    def defect_groups(self):
        return [name for name, _ in self.groups if name.startswith(DEFECT_PREFIX)]

    def params(self):
        """The NLP parameter vector for the problem's current data."""
        ocp = self.ocp
        frozen = np.asarray(ocp.initial_lower, float)[self.frozen] if self.eliminated else []
        running = [] if ocp.running_cost is None else [ocp.running_weight]
        blend = [] if self.blend_index is None else [ocp.memory.blend]
        return np.concatenate([np.asarray(ocp.parameters, float),
                               [ocp.time_weight, ocp.rate_weight], frozen, running, blend])

    # ------------------------------------------------------------------ blocks
    def _blocks(self):
        """(constraint blocks, cost blocks) of the NLP, in the order of its rows: the links
        of the delayed inputs, the dynamics defects, the control rates, the links of the
        copies of T, the terminal, event, path and integral constraints; the costs T^2, the
        control-rate integral and the running cost. ``p`` is the NLP parameter symbol that
        every block reads."""
        p = ca.SX.sym("p", self.n_params)
        ctx = self._block_context(p)
        constraints = self._memory_link_blocks(ctx, p)
        constraints += self.scheme.defect_blocks(ctx)
        rate_rows, rate_cost = self._rate_blocks(p)
        constraints += rate_rows
        constraints += self._time_link_blocks(p)
        constraints += self._terminal_blocks(ctx, p)
        constraints += self._event_blocks(ctx, p)
        constraints += self._path_blocks(ctx, p)
        constraints += self._integral_blocks(ctx, p)
        costs = [self._time_cost_block(p), rate_cost, *self._running_cost_blocks(ctx, p)]
        return constraints, costs

    def _block_context(self, p):
        """What the scheme needs to write its blocks (schemes/base.py), kept as
        ``self.context``; with the delayed inputs' links when the problem has a memory."""
        ocp = self.ocp
        # frozen states are constants of the problem: their dynamics rows would only repeat it
        active = [i for i in range(ocp.n_states) if i not in ocp.frozen_states]
        ctx = BlockContext(self.layout, _sx(ocp.dynamics), np.asarray(ocp.state_scale, float),
                           np.asarray(ocp.control_scale, float), self.time_scale, active, p,
                           self.eliminated, self.n_user_params + 2)
        self.context = ctx
        if self.memory_map is not None:
            ctx.links = Links(ctx, self.scheme, ocp.memory, self.memory_map,
                              p[self.blend_index])
            ctx.memory_dynamics = _sx(ocp.memory.dynamics)
        return ctx

    def _user_p(self, f, index, p):
        """The p input ``index`` of a problem function: the problem's parameters for the
        functions that use them; declared YAML constraints take none (an empty input)."""
        n = f.size1_in(index)
        return p[:self.n_user_params] if n == self.n_user_params else ca.DM.zeros(n)

    def _memory_link_blocks(self, ctx, p):
        """The rows that tie the memory unknowns to the delayed inputs (solve/memory.py);
        none without a memory."""
        if ctx.links is None:
            return []
        link_blocks = ctx.links.blocks(Block, p)
        self._link_blocks = {b.name: b for b in link_blocks}
        return link_blocks

    def _rate_blocks(self, p):
        """(the rate bound rows of the rated controls, the rate cost block): one block per
        pair of control values, du_j = u[next] - (a u[prev] + (1 - a) u_before) over dt_j T
        (controls.RatePairs). Keeps ``self.rated`` and ``self.rate_pairs``."""
        ocp, lay = self.ocp, self.layout
        nu, us, ts = lay.nu, ocp.control_scale, self.time_scale
        pairs = self.control_layout.rate_pairs(self.mesh, ocp.control_before, nu)
        t_s = ca.SX.sym("T", 1)
        up_s, un_s, c = ca.SX.sym("u_prev", nu), ca.SX.sym("u_next", nu), ca.SX.sym("c", 2 + nu)
        hm, weight_prev, u_before = c[0], c[1], c[2:]
        du = un_s * us - (weight_prev * up_s * us + (1 - weight_prev) * u_before)
        dt = t_s * ts * hm
        z = ca.vertcat(t_s, up_s, un_s)
        index = np.vstack([lay.t(pairs.interval)[None, :],
                           np.column_stack([lay.u(v) for v in pairs.prev]),
                           np.column_stack([lay.u(v) for v in pairs.next])])
        data = np.vstack([pairs.dt[None, :], pairs.a[None, :], pairs.before.T])
        change_times = np.asarray(self.control_knots, float)[pairs.next]
        rated = [i for i in range(nu) if np.isfinite(ocp.control_rate[i])]
        self.rated = rated
        rows = []
        if rated:
            rate = ca.DM(np.asarray(ocp.control_rate, float)[rated])
            scale = ca.DM(us[rated])
            for side, bound_rows in (("rate_upper", du[rated] - rate * dt),
                                     ("rate_lower", du[rated] + rate * dt)):
                block = Block(side, ca.Function(side, [z, c, p], [bound_rows / scale]), index,
                              data)
                block.row_times = np.repeat(change_times, len(rated))
                block.row_states = np.tile(rated, len(pairs.dt))  # here: the control of the row
                rows.append(block)
        self.rate_pairs = pairs
        # integral of normalized rates squared: sum_k w . (du_k / range)^2 / dt_k
        du_n = du / ca.DM(ocp.rate_normalization)
        rate_term = ca.dot(ca.DM(ocp.rate_weights), du_n**2) / dt
        cost = Block("rate_cost", ca.Function("rate_cost", [z, c, p], [rate_term]), index, data,
                     weight=self.n_user_params + 1)
        return rows, cost

    def _time_cost_block(self, p):
        """(T scaled back)^2, read from the copy of T of the last interval."""
        zt = ca.SX.sym("T", 1)
        last_t = self.layout.t([self.mesh.n - 1])
        return Block("time_cost", ca.Function("time_cost", [zt, ca.SX.sym("c", 0), p],
                                              [(zt * self.time_scale)**2]),
                     last_t[:, None], np.zeros((0, 1)), weight=self.n_user_params)

    def _time_link_blocks(self, p):
        """The copies of T are one unknown: T_k+1 - T_k = 0 (none with a single T)."""
        if self.layout.n_time <= 1:
            return []
        ta, tb = ca.SX.sym("Ta", 1), ca.SX.sym("Tb", 1)
        n = self.mesh.n
        block = Block("time_link", ca.Function("time_link", [ca.vertcat(ta, tb),
                                                             ca.SX.sym("c", 0), p], [tb - ta]),
                      np.vstack([np.arange(n - 1), np.arange(1, n)]),
                      np.zeros((0, n - 1)))
        block.row_times = self.nodes[1:-1]
        block.row_states = np.full(n - 1, -1)
        return [block]

    def _terminal_blocks(self, ctx, p):
        """The terminal constraints on (y(T), the control at T, T, p)."""
        lay, us, ts = self.layout, self.ocp.control_scale, self.time_scale
        t_s, yn_s, u_end = ca.SX.sym("T", 1), ca.SX.sym("y", lay.ny), ca.SX.sym("u", lay.nu)
        z = ca.vertcat(t_s, yn_s, u_end)
        index = np.concatenate([lay.t([self.mesh.n - 1]), lay.y(lay.n_points - 1),
                                lay.u(self.control_layout.terminal(self.mesh))])[:, None]
        blocks = []
        for con in self.ocp.terminal:
            fc = _sx(con.function)
            out = fc(ctx.state(yn_s), u_end * us, t_s * ts, self._user_p(fc, 3, p))
            blocks.append(Block(con.name, ca.Function(con.name, [z, ca.SX.sym("c", 0), p],
                                                      [out]), index, np.zeros((0, 1))))
        return blocks

    def _event_blocks(self, ctx, p):
        """The interior events, each on the states at the node nearest to its s."""
        yn_s = ca.SX.sym("y", self.layout.ny)
        blocks = []
        for con in self.ocp.events:
            k = int(np.argmin(np.abs(self.nodes - con.s)))
            fc = _sx(con.function)
            out = fc(ctx.state(yn_s), self._user_p(fc, 1, p))
            blocks.append(Block(con.name, ca.Function(con.name, [yn_s, ca.SX.sym("c", 0), p],
                                                      [out]),
                                self.layout.y(self.scheme.node_points[k])[:, None],
                                np.zeros((0, 1))))
        return blocks

    def _path_blocks(self, ctx, p):
        """The path constraints at every point, with the control that acts there; those
        that read the delayed inputs too (the memory's path) from _memory_path_blocks."""
        lay, ocp = self.layout, self.ocp
        point_index, slot_data, u_fn = self._point_controls(ctx)
        yn_s = ca.SX.sym("y", lay.ny)
        slots = [ca.SX.sym(f"u{j}", lay.nu) for j in range(self.control_layout.slots)]
        z = ca.vertcat(yn_s, *slots)
        all_points = np.column_stack([lay.y(k) for k in range(lay.n_points)])
        blocks = []
        for con in ocp.path:
            if ctx.links is not None and con.name in ocp.memory.path:
                blocks += self._memory_path_blocks(con, ctx, point_index, slot_data, u_fn, p)
                continue
            fc = _sx(con.function)
            cdat = ca.SX.sym("c", slot_data.shape[0])
            out = fc(ctx.state(yn_s), u_fn(slots, cdat), self._user_p(fc, 2, p))
            blocks.append(Block(con.name, ca.Function(con.name, [z, cdat, p], [out]),
                                np.vstack([all_points, point_index]), slot_data))
        return blocks

    def _integral_blocks(self, ctx, p):
        """The integral constraints: the scheme's quadrature of each."""
        blocks = []
        for con in self.ocp.integrals:
            fc = _sx(con.function)
            blocks += self.scheme.integral_blocks(
                con.name, lambda y, u, fc=fc: fc(y, u, self._user_p(fc, 2, p)), ctx)
        return blocks

    def _running_cost_blocks(self, ctx, p):
        """The running cost (e.g. the ventilation's gas), the scheme's quadrature weighted by
        its NLP parameter; none without one."""
        if self.ocp.running_cost is None:
            return []
        fc = _sx(self.ocp.running_cost)
        blocks = self.scheme.integral_blocks(
            "running_cost", lambda y, u: fc(y, u, self._user_p(fc, 2, p)), ctx)
        for block in blocks:
            block.weight = self.running_weight_index
        return blocks

    def _memory_path_blocks(self, con, ctx, point_index, slot_data, u_fn, p):
        """A path constraint that reads the memory unknowns of every point too."""
        lay, links = self.layout, ctx.links
        fc = _sx(self.ocp.memory.path[con.name])
        y_s, w = ctx.sym("y", lay.ny), ctx.sym("w", lay.n_links)
        slots = [ctx.sym(f"u{j}", lay.nu) for j in range(self.control_layout.slots)]
        cdat = ctx.sym("c", slot_data.shape[0])
        y, u = ctx.state(y_s), u_fn(slots, cdat)
        out = fc(y, u, *links.seen(w, y, u), ca.DM.zeros(fc.size1_in(fc.n_in() - 1)))
        index = np.vstack([np.column_stack([lay.y(k) for k in range(lay.n_points)]),
                           point_index,
                           np.column_stack([lay.w(k) for k in range(lay.n_points)])])
        return [Block(con.name, ca.Function(con.name, [ca.vertcat(y_s, *slots, w), cdat, p],
                                            [out]), index, slot_data)]

    def _point_controls(self, ctx):
        """Index table (slots * nu, N) and data of the control that acts at every point, and
        a function of (slot symbols, data) giving it in physical units. Constant controls read
        one value (no data); linear ones two, weighted by (1 - tau, tau)."""
        lay, scheme = self.layout, self.scheme
        us = ca.DM(self.ocp.control_scale)
        cols, weights = [], []
        for k, tau in zip(scheme.point_interval, scheme.point_tau):
            sample = self.control_layout.sample(int(k), float(tau), self.mesh)
            cols.append(np.concatenate([lay.u(v) for v, _ in sample]))
            weights.append([w for _, w in sample])
        index = np.column_stack(cols)
        if self.control_layout.slots == 1:
            return index, np.zeros((0, lay.n_points)), lambda slots, c: slots[0] * us
        return index, np.array(weights).T, \
            lambda slots, c: (c[0] * slots[0] + c[1] * slots[1]) * us

    # ------------------------------------------------------------------ numeric data
    def bounds(self):
        """lbx, ubx, lbg, ubg from the problem's current numeric data."""
        ocp, lay = self.ocp, self.layout
        npt, nv = lay.n_points, lay.n_values
        ylo = np.tile(ocp.state_lower[:, None], (1, npt))  # full states, packed to local
        yhi = np.tile(ocp.state_upper[:, None], (1, npt))
        ylo[:, 0], yhi[:, 0] = np.maximum(ylo[:, 0], ocp.initial_lower), np.minimum(
            yhi[:, 0], ocp.initial_upper)
        for i in ocp.frozen_states:
            ylo[i, :], yhi[i, :] = ylo[i, 0], yhi[i, 0]
        ylo[:, -1], yhi[:, -1] = np.maximum(ylo[:, -1], ocp.terminal_lower), np.minimum(
            yhi[:, -1], ocp.terminal_upper)
        ulo = np.tile(np.asarray(ocp.control_lower, float)[:, None], (1, nv))
        uhi = np.tile(np.asarray(ocp.control_upper, float)[:, None], (1, nv))
        end = self.control_layout.terminal(self.mesh)
        ulo[:, end] = np.maximum(ulo[:, end], ocp.terminal_control_lower)
        uhi[:, end] = np.minimum(uhi[:, end], ocp.terminal_control_upper)
        if self.control_layout.name == "linear" and ocp.control_before is not None:
            # continuous actuators start where they were held before t = 0
            ulo[:, 0] = uhi[:, 0] = np.clip(ocp.control_before, ulo[:, 0], uhi[:, 0])
        t_lo, t_hi = ocp.final_time
        lbx = self.pack(t_lo, ylo, ulo, -np.inf)
        ubx = self.pack(t_hi, yhi, uhi, np.inf)

        lbg, ubg = [], []
        defects = set(self.defect_groups)
        for name, size in self.groups:
            if name in defects or name == "time_link":
                lo, hi = np.zeros(size), np.zeros(size)
            elif name == "rate_upper":
                lo, hi = np.full(size, -np.inf), np.zeros(size)
            elif name == "rate_lower":
                lo, hi = np.zeros(size), np.full(size, np.inf)
            elif name.startswith(MEMORY_PREFIX):  # the memory unknowns are their sources
                lo, hi = np.zeros(size), np.zeros(size)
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

    def pack(self, t_final, states, controls, links=None):
        """Scaled decision vector from T, states (all n_states x N points) and controls
        (nu x values). The memory unknowns (if any): ``links`` (a number for every one, e.g.
        a bound), or by default their values for these states (what the link rows say)."""
        ocp = self.ocp
        local = self.local_states
        ys = np.asarray(states, float)[local] / ocp.state_scale[local, None]
        us = np.asarray(controls, float) / ocp.control_scale[:, None]
        n_w = self.layout.n_points * self.layout.n_links
        x = np.concatenate([np.full(self.layout.n_time, t_final / self.time_scale),
                            ys.ravel(order="F"), us.ravel(order="F"),
                            np.full(n_w, 0.0 if links is None else links)])
        if n_w and links is None:  # W = source: the link rows at W = 0 are -source / scale
            g = np.array(self.functions["g"](x, self.params()).full()).ravel()
            for name, rows in self.group_slices().items():
                if name.startswith(MEMORY_PREFIX):
                    block = self._link_blocks[name]
                    x[block.index[block.w_rows, :].ravel(order="F")] = -g[rows]
        return x

    def unpack(self, x):
        """(T, states (N points x ny), controls (values x nu)) in physical units."""
        lay, ocp = self.layout, self.ocp
        x = np.asarray(x, float)
        npt, ny, nu = lay.n_points, lay.ny, lay.nu
        local = self.local_states
        t_final = x[lay.n_time - 1] * self.time_scale
        y = np.tile(np.asarray(ocp.initial_lower, float)[:, None], (1, npt))  # frozen values
        y[local] = x[lay.state_start:lay.control_start].reshape(ny, npt, order="F") \
            * ocp.state_scale[local, None]
        u = x[lay.control_start:lay.link_start].reshape(nu, lay.n_values, order="F") \
            * ocp.control_scale[:, None]
        return t_final, y.T, u.T

    def guess_from(self, trajectory):
        """(T, states (N x ny), control values) on this problem's points from any trajectory:
        states from its interpolant; constant controls sampled at the interval mid-points,
        linear ones at the nodes."""
        states = trajectory.states_at(self.points)
        if self.control_layout.name == "linear":
            at = self.nodes
        else:
            at = 0.5 * (self.nodes[:-1] + self.nodes[1:])
        return trajectory.t_final, states, trajectory.controls_at(at)

    def trajectory(self, t_final, states, controls):
        """A Trajectory of this problem's points and control layout."""
        from supercav_cli.problem.trajectory import Trajectory

        return Trajectory(t_final, self.points, states, self.control_layout.name,
                          np.asarray(self.control_knots, float), controls, self.nodes)

    def controls_at_points(self, controls):
        """The control acting at every point (N x nu), from the control values."""
        return np.array([sum(w * controls[v] for v, w in self.control_layout.sample(
            int(k), float(tau), self.mesh))
            for k, tau in zip(self.scheme.point_interval, self.scheme.point_tau)])

    def group_slices(self):
        out, start = {}, 0
        for name, size in self.groups:
            out[name] = slice(start, start + size)
            start += size
        return out
