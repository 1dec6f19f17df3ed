"""Fin forces with cavity immersion (spec section 5, paper eq. 22-28).

Each fin is a flat surface of span L_fin rooted on the hull at a roll angle phi about b1:
undeflected triad f1 = b1 (chordwise, forward), f2 = cos(phi) b2 + sin(phi) b3 (span, outward),
f3 = f1 x f2. The deflection delta rotates f1 and f3 about f2.

Coefficient convention (the table and the linear model share it): with alpha_F = atan2(v_3, v_1)
from the deflected-fin components of the velocity of the force point F*, the force is
    s_F = 1/2 rho V_F^2 S_fin (-C_axial f1 + C_side f2 - C_normal f3),
so C_normal is odd in alpha_F and positive for alpha_F > 0 (a fin moving along +f3 is pushed
along -f3) and C_axial >= 0 is the drag along the chord. In the paper's notation
(C_x, C_y, C_z) = (-C_axial, C_side, -C_normal).
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.model.cavity import cavity_diameter
from supercav_cli.model.smooth import smooth_clamp

IMMERSION_SMOOTHING = 0.01  # half-width of the smooth [0, 1] clamp of dbar


@dataclass(frozen=True)
class FinGeometry:
    name: str
    roll: float  # rad, angle of the span axis from b2 towards b3
    root: np.ndarray  # root point F (on the hull surface), body components relative to the CG, m
    span: float  # m
    mixing: dict  # control name -> gain: delta_F = sum(gain * control)

    @property
    def area(self):
        """Reference area S_fin = L_fin^2 (paper)."""
        return self.span**2


def fin_axes(roll, delta):
    """Deflected fin triad (f1, f2, f3) in body components."""
    f1u = ca.DM([1.0, 0.0, 0.0])
    f2 = ca.vertcat(0.0, ca.cos(roll), ca.sin(roll))
    f3u = ca.vertcat(0.0, -ca.sin(roll), ca.cos(roll))
    f1 = ca.cos(delta) * f1u - ca.sin(delta) * f3u
    f3 = ca.sin(delta) * f1u + ca.cos(delta) * f3u
    return f1, f2, f3


def pierce_distance(r_cf, f2, t, r_c):
    """Distance lambda from the root along f2 where the fin line meets the cavity wall.

    Solves |(I - t t^T)(r_CF + lambda f2)| = r_c, a quadratic a l^2 + 2 b l + c = 0. The larger
    root is the crossing going outward. If the line misses the cavity (discriminant < 0) the
    root lies outside it and the fin is fully wetted; the discriminant, floored at 1e-12 (a
    kink, but only for a root outside the cavity), then gives a lambda < 0 that the clamp of
    dbar turns into full immersion.
    """
    a_vec = r_cf - t * ca.dot(t, r_cf)
    b_vec = f2 - t * ca.dot(t, f2)
    a = ca.dot(b_vec, b_vec)
    b = ca.dot(a_vec, b_vec)
    c = ca.dot(a_vec, a_vec) - r_c**2
    disc = ca.fmax(b**2 - a * c, 1e-12)
    return (-b + ca.sqrt(disc)) / a


def fin_immersion(fin: FinGeometry, r_pn, t, d_max, l_c):
    """Non-dimensional immersion dbar = 1 - lambda / L_fin, smoothly limited to [0, 1]."""
    r_cf = ca.DM(fin.root) - r_pn
    xi_f = ca.dot(r_cf, t)
    r_c = cavity_diameter(xi_f, d_max, l_c) / 2
    _, f2, _ = fin_axes(fin.roll, 0.0)
    lam = pierce_distance(r_cf, f2, t, r_c)
    raw = 1 - lam / fin.span
    return smooth_clamp(raw, 0.0, 1.0, IMMERSION_SMOOTHING)


class LinearFinCoefficients:
    """C_normal = dbar * slope * alpha, C_axial = dbar * axial, C_side = 0."""

    def __init__(self, normal_slope, axial):
        self.normal_slope = normal_slope
        self.axial = axial

    def __call__(self, alpha, dbar):
        return dbar * self.axial, 0 * alpha, dbar * self.normal_slope * alpha


def bspline_basis(knots, x, degree=3):
    """All B-splines of a knot vector at the points x: (len(x), len(knots) - degree - 1).

    Cox-de Boor recursion; the right end point belongs to the last span."""
    t, x = np.asarray(knots, float), np.atleast_1d(np.asarray(x, float))
    basis = ((t[:-1] <= x[:, None]) & (x[:, None] < t[1:])).astype(float)
    last = np.nonzero(t[:-1] < t[1:])[0].max()
    basis[x == t[-1], last] = 1.0
    for k in range(1, degree + 1):
        nxt = np.zeros((len(x), len(t) - 1 - k))
        for i in range(len(t) - 1 - k):
            left, right = t[i + k] - t[i], t[i + k + 1] - t[i + 1]
            if left > 0:
                nxt[:, i] += (x - t[i]) / left * basis[:, i]
            if right > 0:
                nxt[:, i] += (t[i + k + 1] - x) / right * basis[:, i + 1]
        basis = nxt
    return basis


def not_a_knot(x):
    """Knots of the cubic spline interpolating at the points x with the not-a-knot end
    conditions (what FITPACK's interpolating splines use)."""
    x = np.asarray(x, float)
    return np.concatenate([[x[0]] * 4, x[2:-2], [x[-1]] * 4])


def interpolating_bicubic(x, y, values):
    """Knots (tx, ty) and coefficients C of the tensor-product cubic spline through values on
    the grid x by y: S(a, b) = sum_ij C_ij B_i(a) B_j(b). numpy only (importing
    scipy.interpolate took 0.7 s of every command's start, measured)."""
    tx, ty = not_a_knot(x), not_a_knot(y)
    coef = np.linalg.solve(bspline_basis(tx, x), np.asarray(values, float))
    coef = np.linalg.solve(bspline_basis(ty, y), coef.T).T
    return tx, ty, coef


class PiecewiseCubic:
    """A 1-D cubic spline in piecewise-polynomial form, evaluable on SX, MX and numbers.

    The span's coefficients are selected with step functions (ca.pw_const) whose derivatives
    vanish, so the derivative graphs IPOPT needs contain only the short Horner polynomial; in
    B-spline-basis form the same spline made the whole vehicle model ten times larger.
    Comparisons are shared by the five selections through CasADi's common-subexpression pass.
    """

    def __init__(self, knots, coefficients, degree=3):
        t = np.asarray(knots, float)
        edges = np.unique(t[degree:len(t) - degree])
        # each span's cubic, exactly, from four points inside it (the basis of all spans'
        # points at once: bspline_basis works row by row)
        frac = np.array([0.1, 0.4, 0.7, 0.9])
        pts = [a + (b - a) * frac for a, b in zip(edges[:-1], edges[1:])]
        basis = bspline_basis(t, np.concatenate(pts), degree) if pts else None
        coefficients = np.asarray(coefficients, float)
        polys = []
        for k, (a, p) in enumerate(zip(edges[:-1], pts)):
            values = basis[4 * k:4 * k + 4] @ coefficients
            polys.append(np.linalg.solve(np.vander(p - a, degree + 1), values))
        starts = edges[:-1]
        self.interior = [float(v) for v in starts[1:]]
        self.starts = starts
        self.coefs = list(np.array(polys).T)  # highest power first

    def _select(self, x, values, steps=None):
        """values[k] on span k: a sum of steps (what ca.pw_const does, but also for MX).
        ``steps``: a dict that keeps each comparison x >= t, shared by the selections of one
        evaluation."""
        steps = {} if steps is None else steps
        out = float(values[0])
        for k, t in enumerate(self.interior):
            jump = float(values[k + 1] - values[k])
            if jump != 0.0:
                if k not in steps:
                    steps[k] = x >= t
                out = out + jump * steps[k]
        return out

    def __call__(self, x):
        steps = {}
        dx = x - self._select(x, self.starts, steps)
        value = 0
        for row in self.coefs:
            value = value * dx + self._select(x, row, steps)
        return value


class TableFinCoefficients:
    """Tabulated C_axial, C_side, C_normal(alpha, dbar), interpolated by bicubic splines.

    A cubic spline (not linear interpolation) keeps the second derivatives that IPOPT uses
    continuous. The spline passes through every table value (not-a-knot, as FITPACK's); alpha is
    held inside the table range, where beyond it the spline would extrapolate a cubic.
    The coefficient matrix is factored, C = sum_r a_r b_r^T, keeping singular values above
    ``rank_tolerance`` times the largest (default 1e-10: exact to the table's precision); a
    table of rank r costs r products of 1-D splines (the default table has rank 1).
    """

    def __init__(self, alpha_rad, dbar, axial, side, normal, rank_tolerance=1e-10):
        self.alpha_range = (float(alpha_rad[0]), float(alpha_rad[-1]))
        self.terms = {}
        for name, values in (("axial", axial), ("side", side), ("normal", normal)):
            values = np.asarray(values, float)
            if not np.any(values):
                self.terms[name] = []  # an all-zero table costs nothing
                continue
            tx, ty, c = interpolating_bicubic(alpha_rad, dbar, values)
            u_, s_, vt = np.linalg.svd(c, full_matrices=False)
            self.terms[name] = [(PiecewiseCubic(tx, u_[:, r] * s_[r]), PiecewiseCubic(ty, vt[r]))
                                for r in range(len(s_)) if s_[r] > rank_tolerance * s_[0]]
        self._function = None

    def __call__(self, alpha, dbar):
        """(C_axial, C_side, C_normal) at (alpha, dbar). On scalar SX the expression is
        built once, as an SX Function of two symbols, and called on the arguments, which
        inlines the same operations: the vehicle model asks for it eight times (four fins, in
        the loads of both the dynamics and the breakdown), and building the span selections
        in Python was most of the model's build."""
        if _scalar_sx(alpha) and _scalar_sx(dbar):
            if self._function is None:
                a, d = ca.SX.sym("alpha"), ca.SX.sym("dbar")
                self._function = ca.Function("fin_table", [a, d], list(self._expression(a, d)))
            return tuple(self._function(alpha, dbar))
        return self._expression(alpha, dbar)

    def _expression(self, alpha, dbar):
        a = ca.fmin(ca.fmax(alpha, self.alpha_range[0]), self.alpha_range[1])
        out = []
        for name in ("axial", "side", "normal"):
            value = 0 * a
            for fa, fd in self.terms[name]:
                value = value + fa(a) * fd(dbar)
            out.append(value)
        return tuple(out)


def _scalar_sx(x):
    """A 1 x 1 SX expression (numbers, MX and vectors take the expression directly)."""
    return isinstance(x, ca.SX) and x.is_scalar()


def flat_plate_table(alpha_deg, dbar, slope_small, slope_large, break_deg, axial):
    """The default coefficient table (spec section 5 choice), see configs/fin_table.yaml.

    Bilinear-like normal force on the wetted part of the span, smoothly joined by a tanh:
    C_normal = dbar (k2 a + (k1 - k2) a_b tanh(a / a_b)); slope k1 at small angles (both faces
    partly wetted), k2 past the break angle a_b (one supercavity, pressure face wetted only).
    C_axial = dbar * axial (friction and base drag of the wetted wedge); C_side = 0.
    """
    a = np.radians(np.asarray(alpha_deg, float))[:, None]
    d = np.asarray(dbar, float)[None, :]
    ab = np.radians(break_deg)
    normal = d * (slope_large * a + (slope_small - slope_large) * ab * np.tanh(a / ab))
    axial_tab = d * axial + 0 * a
    return {"axial": axial_tab, "side": 0 * axial_tab, "normal": normal}


def fin_force(fin: FinGeometry, delta, v_p, omega, dbar, rho, coefficients):
    """Force on one fin (body components) and the point F* it acts at (relative to the CG).

    F* is the mid-point of the wetted span, between the pierce point and the tip.
    """
    f1, f2, f3 = fin_axes(fin.roll, delta)
    r_star = ca.DM(fin.root) + fin.span * (1 - dbar / 2) * f2
    v_star = v_p + ca.cross(omega, r_star)
    v1, v3 = ca.dot(v_star, f1), ca.dot(v_star, f3)
    alpha = ca.atan2(v3, v1)
    q_dyn = 0.5 * rho * ca.sumsqr(v_star)
    c_axial, c_side, c_normal = coefficients(alpha, dbar)
    force = q_dyn * fin.area * (-c_axial * f1 + c_side * f2 - c_normal * f3)
    return force, r_star, alpha
