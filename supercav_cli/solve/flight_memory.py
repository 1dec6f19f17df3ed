"""Flying a plan with the delayed cavity: a delay-differential equation (docs/cavity-physics.md).

The dynamics at t read the cavitator's position, velocity and sigma at t - a_k(y(t)) (one age
per memory station). CVODES cannot look back, so this integrator marches with classical RK4
in fixed steps of at most ``max_step`` (0.5 ms by default; the shortest delay, at 140 m/s, is
25 ms, so a query never falls inside the step being taken), with the controls exactly as
stored, and reads the past from its own flight: cubic Hermite interpolation between its steps
(states and derivatives), and before t = 0 the trimmed straight flight. Measured on the
delayed-cavity 50 m dive: 1 ms and 0.25 ms steps agree to 8e-9 m, 3e-7 rad/s (the flight
tolerances are 5 cm and 0.05 rad/s); at 2 ms the vehicle's fast pitch/roll modes make RK4
unstable (a cavitator step blows up), hence 0.5 ms, and a flight that turns non-finite is
flown again with halved steps down to MIN_STEP before it is reported as not finite.
tests/unit/test_flight_memory.py checks all of it.

``local=True`` flies every mesh interval alone from its planned start (the refinement's error
estimate); the past before that start is then the plan's.
"""

import bisect

import casadi as ca
import numpy as np

from supercav_cli import interrupt
from supercav_cli.model.rotation import rotation_matrix
from supercav_cli.model.states import STATE
from supercav_cli.solve.assembly import sx_function

POS, VEL, ATT = STATE.slices("position"), STATE.slices("velocity"), STATE.slices("attitude")
MIN_STEP = 6.25e-5  # s: three halvings of the default step


def hermite(ts, ys, fs, t):
    """(state at t, the step index i with ts[i] <= t < ts[i + 1]) by cubic Hermite
    interpolation of a record (times ``ts`` increasing, states ``ys`` and their derivatives
    ``fs``, at least two entries)."""
    i = min(max(bisect.bisect_right(ts, t) - 1, 0), len(ts) - 2)
    h = ts[i + 1] - ts[i]
    s = (t - ts[i]) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * ys[i] + h10 * h * fs[i] + h01 * ys[i + 1] + h11 * h * fs[i + 1], i


class MemorySimulator:
    memory = True

    def __init__(self, dynamics, delays, quantities, history_controls, max_step=5e-4):
        """``dynamics`` (y, u, m_1, ..., m_k) -> y', ``delays`` y -> ages, ``quantities``
        (y, u) -> m (problem.ocp.Memory or model.vehicle.MemoryFunctions); the controls held
        before t = 0."""
        self.max_step = float(max_step)
        self.delays = sx_function(delays)
        memory_quantities = sx_function(quantities)
        f = sx_function(dynamics)
        ny, nu = f.size1_in(0), f.size1_in(1)
        self.ny, self.nu = ny, nu
        k = f.n_in() - 2
        y, u = ca.SX.sym("y", ny), ca.SX.sym("u", nu)
        yd = [ca.SX.sym(f"yd{i}", ny) for i in range(k)]
        ud = [ca.SX.sym(f"ud{i}", nu) for i in range(k)]
        self.rhs = ca.Function("memory_rhs", [y, u, *yd, *ud],
                               [f(y, u, *[memory_quantities(a, b) for a, b in zip(yd, ud)])])
        self.history_controls = np.asarray(history_controls, float)
        self.n_stations = k

    # ------------------------------------------------------------------ the past
    def _straight(self, y0, t):
        """The trimmed straight flight at t < 0."""
        y = np.array(y0, float)
        rot = np.array(rotation_matrix(ca.DM(y0[ATT])).full())
        y[POS] = y0[POS] + rot @ y0[VEL] * t
        return y

    def _past(self, t, rec, plan, y0):
        """(state, control) at time t from the record (t >= its start), else the plan (or the
        straight flight before 0)."""
        ts, ys, fs, t_start = rec
        if t >= t_start and len(ts) > 1:
            y, _ = hermite(ts, ys, fs, t)
        elif t < 0:
            return self._straight(y0, t), self.history_controls
        else:
            y = plan.states_at([t / plan.t_final])[0]
        return y, self.control(plan, t)

    @staticmethod
    def control(plan, t):
        return plan.controls_at([min(max(t / plan.t_final, 0.0), 1.0)])[0]

    def _f(self, t, y, rec, plan, y0):
        ages = np.array(self.delays(y).full()).ravel()
        past = [self._past(t - a, rec, plan, y0) for a in ages]
        args = [y, self.control(plan, t)] + [p[0] for p in past] + [p[1] for p in past]
        return np.array(self.rhs(*args).full()).ravel()

    # ------------------------------------------------------------------ flying
    def _march(self, plan, y_start, t_a, t_b, rec, y0):
        """RK4 from t_a to t_b in equal steps <= max_step, recording every step."""
        n = max(int(np.ceil((t_b - t_a) / self.max_step - 1e-9)), 1)
        h = (t_b - t_a) / n
        y, t = np.array(y_start, float), t_a
        ts, ys, fs, _ = rec
        if not ts:  # the derivative first: the record must not hold a state without one
            f = self._f(t, y, rec, plan, y0)
            ts.append(t)
            ys.append(y.copy())
            fs.append(f)
        for _ in range(n):
            k1 = fs[-1]
            k2 = self._f(t + h / 2, y + h / 2 * k1, rec, plan, y0)
            k3 = self._f(t + h / 2, y + h / 2 * k2, rec, plan, y0)
            k4 = self._f(t + h, y + h * k3, rec, plan, y0)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t = t + h
            if not np.all(np.isfinite(y)):
                return None
            f = self._f(t, y, rec, plan, y0)
            ts.append(t)
            ys.append(y)
            fs.append(f)
        interrupt.check()
        return y

    def fly(self, plan, local=False):
        """The flown states at the plan's points (N, ny): one flight from the start, or with
        ``local`` every mesh interval alone from its planned start. NaN where it fails even
        with the smallest step."""
        step = self.max_step
        try:
            while True:
                out = self._fly(plan, local)
                if np.all(np.isfinite(out)) or self.max_step / 2 < MIN_STEP:
                    return out
                self.max_step /= 2
        finally:
            self.max_step = step

    def _fly(self, plan, local):
        states = np.asarray(plan.states, float)
        times = np.asarray(plan.s, float) * plan.t_final
        y0 = states[0]
        out = np.full_like(states, np.nan)
        out[0] = y0
        rec = ([], [], [], 0.0)
        for idx in plan.interval_slices():
            if local:
                rec = ([], [], [], times[idx[0]])
            y = states[idx[0]] if local else out[idx[0]]
            for a, b in zip(idx[:-1], idx[1:]):
                if not np.all(np.isfinite(y)):
                    break
                y = self._march(plan, y, times[a], times[b], rec, y0)
                if y is None:
                    break
                out[b] = y
        return out
