"""The truth flight with the delayed cavity (Logvinovich's independence principle): a
delay-differential flight, with the controllers in the loop.

The loads at t read the cavitator's position, velocity and sigma at t - a_k(y(t)), one age
per memory station (model/memory.py, docs/cavity-physics.md 3). As solve/flight_memory.py
flies a stored plan, this flight marches with classical RK4 in fixed steps of at most
``max_step`` (0.5 ms: the shortest age, at 140 m/s, is 25 ms, so a query never falls inside
the step being taken; at 2 ms RK4 is unstable on the fast modes), and reads the past from its
own record (cubic Hermite between its steps; before t = 0 the trimmed straight flight
relative to the water). Unlike that flight it is stepped piece by piece by fly/flight.fly,
with the commands the controller chooses, the actuators' lag as states and a current:

- The cavity's sections are formed in the water and move with it. The record keeps every
  position in the frame of the water, r_w(s) = r(s) - W(s), W(s) the current integrated up
  to s; the past read at t is put back into the ground frame of t: r_w(t - a) + W(t). The
  velocities of the truth state are relative to the water already (fly/flight.py).
- The past controls are the actuators' positions (the lag's states, or the saturated
  command without a lag), linear between the record's steps.

The state z = (y, the actuators' positions with a lag), as TruthFlight's; it has the same
interface (``begin`` starts a flight's record; ``step`` flies one piece).
"""

import casadi as ca
import numpy as np

from supercav_cli.fly.flight import TruthActuators
from supercav_cli.model.rotation import rotation_matrix
from supercav_cli.model.states import STATE
from supercav_cli.solve.assembly import sx_function
from supercav_cli.solve.flight_memory import hermite

POS, VEL, ATT = STATE.slices("position"), STATE.slices("velocity"), STATE.slices("attitude")


class DelayedTruth(TruthActuators):
    """A truth model with the delayed cavity and its RK4 integrator, built once per world's
    parameters; ``model`` must have been built with environment memory: delayed."""

    memory = True
    gas = sigma_index = None  # the gas inventory is not offered with the delayed cavity

    def __init__(self, model, scenario, eta_index, max_step=5e-4):
        mem = model.memory
        if mem is None:
            raise ValueError("the delayed truth flight needs a model with the delayed cavity")
        super().__init__(model, scenario, eta_index)
        self.max_step = float(max_step)
        k = self.n_stations = len(mem.stations)
        z = ca.SX.sym("z", self.actuators.stop)
        cmd, w, eta = ca.SX.sym("cmd", self.nu), ca.SX.sym("w", 3), ca.SX.sym("eta")
        m = [ca.SX.sym(f"m{i}", mem.scale.size) for i in range(k)]
        u_in, du, u_act = self.actuator_inputs(cmd, z[self.actuators], eta)
        ydot = sx_function(mem.dynamics)(z[:self.ny], u_in, *m)
        ydot_ground = ca.vertcat(ydot[:POS.start], ydot[POS] + w, ydot[POS.stop:])
        self._rhs = ca.Function("delayed_truth_rhs", [z, cmd, w, eta, *m],
                                [ca.vertcat(ydot_ground, du), ydot, u_act])
        self._delays = sx_function(mem.delays)
        self._quantities = sx_function(mem.quantities).map(k)
        self._breakdown = sx_function(mem.breakdown)
        self.begin(np.zeros(self.actuators.stop), np.zeros(self.nu))

    # ------------------------------------------------------------------ the record
    def begin(self, z0, u0):
        """Start a flight at t = 0 from the truth state ``z0``, the actuators at ``u0`` before
        (the trim's controls, held in the straight flight before the start)."""
        self.t, self.drift = 0.0, np.zeros(3)  # the current integrated since t = 0
        self.y_start = np.array(z0[:self.ny], float)
        self.u_before = np.array(u0, float)
        self._rot0 = np.array(rotation_matrix(ca.DM(self.y_start[ATT])).full())
        # per step: time, state (positions in the water frame), its rate, the actuators,
        # the current integrated since the start
        self.ts, self.ys, self.fs, self.us, self.ws = [], [], [], [], []

    def _past(self, s, drift_now):
        """(state, actuators) at time s <= now, positions in the ground frame of now."""
        ts = self.ts
        if s >= 0.0 and len(ts) > 1:
            y, i = hermite(ts, self.ys, self.fs, s)
            x = (s - ts[i]) / (ts[i + 1] - ts[i])
            u = self.us[i] + x * (self.us[i + 1] - self.us[i])
        elif s >= 0.0 and ts:  # only the start recorded: s is within the first step
            y, u = self.ys[0] + (s - ts[0]) * self.fs[0], self.us[0]
        else:  # before the start: the trimmed straight flight relative to the water
            y = np.array(self.y_start)
            y[POS] = self.y_start[POS] + self._rot0 @ self.y_start[VEL] * min(s, 0.0)
            u = self.u_before
        y = np.array(y, float)
        y[POS] += drift_now
        return y, u

    def _memory(self, t, y, drift):
        """The memory quantities per station (columns) of the state ``y`` at time ``t``, read
        from the record, ``drift`` the current integrated up to t."""
        ages = np.array(self._delays(y).full()).ravel()
        past = [self._past(t - a, drift) for a in ages]
        m = self._quantities(np.column_stack([p[0] for p in past]),
                             np.column_stack([p[1] for p in past]))
        m = np.array(m.full())
        return [m[:, i] for i in range(self.n_stations)]

    def _eval(self, t, z, cmd, w, eta, drift):
        """(z', the water-frame y', the actuators' positions) at time t."""
        out = self._rhs(z, cmd, w, eta, *self._memory(t, z[:self.ny], drift))
        return tuple(np.array(o.full()).ravel() for o in out)

    def _record(self, t, z, f_water, u_act, drift):
        y = np.array(z[:self.ny], float)
        y[POS] -= drift  # the water frame
        self.ts.append(t)
        self.ys.append(y)
        self.fs.append(f_water)
        self.us.append(u_act)
        self.ws.append(np.array(drift, float))

    # ------------------------------------------------------------------ flying
    def step(self, z0, ua, ub, dt, current, eta):
        """The truth state after a piece of length ``dt`` whose command runs linearly from
        ``ua`` to ``ub``, in the uniform ``current`` (inertial, m/s)."""
        z = np.array(z0, float)
        w = np.asarray(current, float)
        ua, ub = np.asarray(ua, float), np.asarray(ub, float)
        n = max(int(np.ceil(dt / self.max_step - 1e-9)), 1)
        h = dt / n
        t0, d0 = self.t, self.drift

        def rhs(s, zz):  # s: time since the piece's start
            cmd = ua + (s / dt if dt > 0 else 0.0) * (ub - ua)
            return self._eval(t0 + s, zz, cmd, w, eta, d0 + w * s)

        k1, fw, u_act = rhs(0.0, z)
        if not self.ts:
            self._record(t0, z, fw, u_act, d0)
        for j in range(n):
            s = j * h
            k2 = rhs(s + h / 2, z + h / 2 * k1)[0]
            k3 = rhs(s + h / 2, z + h / 2 * k2)[0]
            k4 = rhs(s + h, z + h * k3)[0]
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            if not np.all(np.isfinite(z)):
                return np.full_like(z, np.nan)
            k1, fw, u_act = rhs(s + h, z)
            self._record(t0 + s + h, z, fw, u_act, d0 + w * (s + h))
        self.t, self.drift = t0 + dt, d0 + w * dt
        return z

    def breakdown(self, times):
        """The delayed model's breakdown (VehicleModel.breakdown's outputs, laid out as its
        ``map(len(times))`` lays them out) at the flown ``times``: the recorded states and
        actuators there, the past read from the last flight's record."""
        ts = np.asarray(self.ts)
        cols = {}
        for t in times:
            j = min(int(np.searchsorted(ts, t - 1e-12)), len(ts) - 1)
            y = np.array(self.ys[j], float)
            y[POS] += self.ws[j]
            out = self._breakdown(y, self.us[j], *self._memory(ts[j], y, self.ws[j]))
            for name, value in zip(self._breakdown.name_out(), out):
                cols.setdefault(name, []).append(np.array(value.full()))
        return {name: ca.DM(np.hstack(v)) for name, v in cols.items()}
