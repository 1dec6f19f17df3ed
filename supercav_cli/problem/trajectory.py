"""A trajectory as a transcription, a first guess and a result file hold it: the states at a
set of points in time and the control values with the layout that says how they act.

The states between the points are the scheme's own interpolant: inside each mesh interval the
polynomial through the interval's points (Radau: degree d; one-step schemes: the straight
line between the two nodes). That is what a refined mesh is seeded with.
"""

from dataclasses import dataclass, replace

import numpy as np



def controls_at(layout, knots, values, s):
    """Controls at normalized times ``s`` (N,) for values acting at ``knots``: ``constant``,
    the value of the last knot <= s; ``linear``, interpolated between the knots."""
    knots, values, s = np.asarray(knots, float), np.asarray(values, float), np.asarray(s, float)
    if layout == "linear":
        return np.column_stack([np.interp(s, knots, values[:, i])
                                for i in range(values.shape[1])])
    idx = np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(knots) - 1)
    return values[idx]


def lagrange_matrix(x, x_new):
    """L[i, m] = l_m(x_new[i]) for the Lagrange basis on the points x."""
    x, x_new = np.asarray(x, float), np.asarray(x_new, float)
    return lagrange_rows(np.broadcast_to(x, (len(x_new), len(x))), x_new)


def lagrange_rows(x, x_new):
    """L[i, m] = l_m(x_new[i]) for the Lagrange basis on the points x[i] (one row of points
    per new point, all rows of the same length): lagrange_matrix for many intervals at once,
    with the same operations in the same order for every element."""
    x, x_new = np.asarray(x, float), np.asarray(x_new, float)
    out = np.ones(x.shape)
    for m in range(x.shape[1]):
        for j in range(x.shape[1]):
            if j != m:
                out[:, m] *= (x_new - x[:, j]) / (x[:, m] - x[:, j])
    return out


@dataclass
class Trajectory:
    t_final: float  # s
    s: np.ndarray  # (N,) normalized times of the state points, 0 .. 1
    states: np.ndarray  # (N, ny)
    control_layout: str  # "constant" (value i holds from knot i) or "linear" (between knots)
    control_s: np.ndarray  # (M,) normalized times of the control values (knots)
    controls: np.ndarray  # (M, nu)
    intervals: np.ndarray = None  # (n+1,) mesh nodes; None: every pair of points is one

    @property
    def time(self):
        return np.asarray(self.s) * self.t_final

    @property
    def control_time(self):
        return np.asarray(self.control_s) * self.t_final

    @property
    def nodes(self):
        return np.asarray(self.s if self.intervals is None else self.intervals, float)

    def replace(self, **changes):
        return replace(self, **changes)

    def _interval_starts(self):
        """Index of the first point of every mesh interval, and of the last node."""
        s, nodes = np.asarray(self.s, float), self.nodes
        return np.searchsorted(s, nodes - 1e-12 * max(1.0, abs(nodes[-1])))

    def interval_slices(self):
        """Point indices of every mesh interval (both end nodes included)."""
        first = self._interval_starts()
        return [np.arange(first[k], first[k + 1] + 1) for k in range(len(first) - 1)]

    def states_at(self, s_new):
        """States at normalized times ``s_new``: the interval's interpolating polynomial."""
        s_new = np.atleast_1d(np.asarray(s_new, float))
        s = np.asarray(self.s, float)
        states = np.asarray(self.states)
        nodes = self.nodes
        k_of = np.clip(np.searchsorted(nodes, s_new, side="right") - 1, 0, len(nodes) - 2)
        first = self._interval_starts()
        length = first[k_of + 1] - first[k_of] + 1  # points of each new point's interval
        out = np.empty((len(s_new), states.shape[1]))
        # the basis of every new point at once (per interval length), then one product per
        # interval, as lagrange_matrix(s[idx], s_new[rows]) @ states[idx] of each interval
        basis = {}
        where = np.empty(len(s_new), int)  # a new point's row in its length's basis
        for n in set(length.tolist()):
            rows = np.flatnonzero(length == n)
            idx = first[k_of[rows]][:, None] + np.arange(n)
            basis[n] = lagrange_rows(s[idx], s_new[rows])
            where[rows] = np.arange(len(rows))
        # the new points grouped by interval, each group in increasing order
        order = np.argsort(k_of, kind="stable")
        sorted_k = k_of[order]
        bounds = [0, *(np.flatnonzero(sorted_k[1:] != sorted_k[:-1]) + 1).tolist(), len(order)]
        for a, b in zip(bounds[:-1], bounds[1:]):
            if a == b:
                continue
            group = order[a:b]
            k = sorted_k[a]
            lo, hi = first[k], first[k + 1]
            out[group] = basis[hi - lo + 1][where[group]] @ states[np.arange(lo, hi + 1)]
        return out

    def controls_at(self, s_new):
        return controls_at(self.control_layout, self.control_s, self.controls,
                           np.atleast_1d(np.asarray(s_new, float)))
