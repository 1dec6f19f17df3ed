"""The water's current estimated along a plan: the Kalman filter of `--controller lqr-water`.

The hydrodynamic loads see the velocity relative to the water, v_rel = v_g - R^T w (w the
current, inertial), not the velocity over ground v_g that the navigation measures. A tracker
that holds the measured v_g to the plan's fights a current with sideslip: the body turns
against its cavity and the transom planes on the wall (docs/fly.md, "Findings"). The
``lqr-water`` tracker feeds the LQR the velocity relative to the water instead, with the
current estimated here, and keeps the position over ground: against a cross-current it then
crabs (heads into the current) rather than sideslips.

The current is not measured. It is observable through the vehicle's dynamics: a wrong
estimate puts the water-relative velocity where the model's loads would change it, and the
measured motion does not follow. The filter's state is s = (x, w, b): x the tracking error
of fly/errors.py with the velocity relative to the water, w the current, b a constant
acceleration in body axes that the model does not have (thrust, drag or mass off): without b
the filter would read every such error as current. Between two samples, the actuators'
deviation from the plan a_k held,

    x_k+1 = Ad_k x_k + Bd_k a_k + Gd_k (w_k, b_k) + process noise   (the model's errors)
    w_k+1 = w_k + random walk,   b_k+1 = b_k

(Ad, Bd, Gd: the error dynamics linearized along the plan, as the LQR's, with w entering the
position's rate r' = R v_rel + w and b the velocity's), and the measured error holds the
velocity over ground:

    z_k = x_k + H_k w_k + sensor noise,   H_k = [0; R_ref,k^T; 0; 0] (the velocity rows).

The gains L_k of this time-varying filter depend on the plan, the scenario's noises and the
controller's rate only, so they are computed once per plan, forward (as the LQR's are
backward): L_k = P C' (C P C' + R)^-1, P <- (I - L C) P, P <- F P F' + Q h_k, with Q the
process noise per second and h_k the sample's own length (the last sample of a plan is
shorter than the controller's period).
"""

from dataclasses import dataclass

import numpy as np

from supercav_cli.fly.errors import ATT, N_ERROR, POS, RATE, VEL
from supercav_cli.fly.flight import rotation
from supercav_cli.fly.lqr import discretize

N_FILTER = N_ERROR + 6  # the tracking error, the current and the acceleration bias
CURRENT, BIAS = slice(N_ERROR, N_ERROR + 3), slice(N_ERROR + 3, N_ERROR + 6)
# the smallest measurement noise the filter assumes (1 sigma; perfect sensors would make its
# innovation covariance singular): m/s, rad/s, m, rad
NOISE_FLOOR = {"velocity": 1e-3, "rate": 1e-4, "position": 1e-3, "attitude": 1e-5}


@dataclass
class FilterGains:
    f: np.ndarray  # (N, 18, 18) the filter state's transition over sample k
    g: np.ndarray  # (N, 18, nu) the held actuator deviation's effect over sample k
    c: np.ndarray  # (N, 12, 18) the measured error of the filter state at sample k
    gains: np.ndarray  # (N, 18, 12) L_k
    sigma: np.ndarray  # (N, 3) the current's 1-sigma uncertainty after sample k's update, m/s

    def __len__(self):
        return len(self.gains)


def measurement(q_ref):
    """C_k = [I, H_k]: the measured error (velocity over ground) of the filter state."""
    c = np.zeros((N_ERROR, N_FILTER))
    c[:, :N_ERROR] = np.eye(N_ERROR)
    c[VEL, CURRENT] = rotation(q_ref).T
    return c


def transition(a, b, h):
    """(F, G) of one sample of length h for the continuous error dynamics (A, B)."""
    nu = b.shape[1]
    e = np.zeros((N_ERROR, 6))
    e[POS, :3] = np.eye(3)  # the current moves the position: r' = R v_rel + w
    e[VEL, 3:] = np.eye(3)  # the bias accelerates the body: v_rel' = ... + b
    ad, inputs = discretize(a, np.hstack([b, e]), h)
    f = np.eye(N_FILTER)
    f[:N_ERROR, :N_ERROR], f[:N_ERROR, N_ERROR:] = ad, inputs[:, nu:]
    g = np.zeros((N_FILTER, nu))
    g[:N_ERROR] = inputs[:, :nu]
    return f, g


def noise_variances(settings, sensors, initial_errors, random_walk):
    """(P_0, Q per second, R) of the filter from the scenario: the initial errors (3 sigma)
    and the current's prior, the model's errors as white accelerations and the current's
    random walk (a variance growing as the time: Q h over a sample of length h), the
    sensors' noise (with NOISE_FLOOR)."""
    p0 = np.zeros(N_FILTER)
    p0[VEL], p0[RATE] = initial_errors.velocity / 3, initial_errors.rate / 3
    p0[POS], p0[ATT] = initial_errors.position / 3, np.radians(initial_errors.attitude_deg) / 3
    p0[:N_ERROR] = np.maximum(p0[:N_ERROR], 1e-6)
    p0[CURRENT] = (settings.current, settings.current, settings.vertical)
    p0[BIAS] = settings.acceleration_bias
    q = np.full(N_FILTER, 1e-12)
    q[VEL] = settings.acceleration**2
    q[RATE] = settings.angular_acceleration**2
    q[CURRENT] = max(random_walk**2, 1e-12)
    q[BIAS] = 1e-12
    n = sensors.noise
    r = np.empty(N_ERROR)
    r[VEL] = max(n.velocity, NOISE_FLOOR["velocity"])
    r[RATE] = max(n.rate, NOISE_FLOOR["rate"])
    r[POS] = max(n.position, NOISE_FLOOR["position"])
    r[ATT] = max(np.radians(n.attitude_deg), NOISE_FLOOR["attitude"])
    return np.diag(p0**2), np.diag(q), np.diag(r**2)


def filter_gains(a, b, attitudes, steps, p0, q, r):
    """The time-varying filter along a plan: ``a``, ``b`` (N, 12, 12), (N, 12, nu) the
    continuous error dynamics at the samples (fly/lqr.Gains.a, .b), ``attitudes`` (N, 4) the
    plan's quaternions there, ``steps`` (N,) the sample lengths; ``p0``, ``q``, ``r`` from
    noise_variances (``q`` per second)."""
    n = len(a)
    fs, gs, cs = [], [], []
    for k in range(n):
        f, g = transition(a[k], b[k], steps[k])
        fs.append(f)
        gs.append(g)
        cs.append(measurement(attitudes[k]))
    gains, sigma = np.empty((n, N_FILTER, N_ERROR)), np.empty((n, 3))
    p = np.array(p0, float)
    eye = np.eye(N_FILTER)
    for k in range(n):
        c = cs[k]
        s = c @ p @ c.T + r
        gains[k] = np.linalg.solve(s, c @ p).T  # P C' S^-1 (S and P symmetric)
        m = eye - gains[k] @ c
        p = m @ p @ m.T + gains[k] @ r @ gains[k].T  # Joseph form: stays positive
        sigma[k] = np.sqrt(np.diag(p)[CURRENT])
        p = fs[k] @ p @ fs[k].T + q * steps[k]
        p = 0.5 * (p + p.T)
    return FilterGains(np.array(fs), np.array(gs), np.array(cs), gains, sigma)


class CurrentEstimate:
    """The filter run along one flight: ``update(k, z, a)`` with the measured error z_k and
    the actuator deviation a held over the last sample returns the current's estimate."""

    def __init__(self, gains):
        self.g = gains
        self.s = np.zeros(N_FILTER)
        self.k = -1

    def update(self, k, z, deviation):
        g = self.g
        if self.k >= 0:  # predict over the last sample
            j = min(self.k, len(g) - 1)
            self.s = g.f[j] @ self.s + g.g[j] @ deviation
        j = min(k, len(g) - 1)
        self.s = self.s + g.gains[j] @ (z - g.c[j] @ self.s)
        self.k = k
        return self.current

    @property
    def current(self):
        """The current's estimate, m/s (inertial)."""
        return self.s[CURRENT].copy()
