"""Time-varying LQR about a plan: the tracker of `supercav fly --controller lqr`.

The plan's error dynamics (fly/errors.py) are linearized with exact CasADi Jacobians at every
controller sample t_k, x' = A_k x + B_k du, discretized for a zero-order hold of du over the
sample (the exponential of the block matrix [[A, B], [0, 0]] h), and the discrete Riccati
recursion runs backward from the final weight:

    K_k = (R + Bd_k' P_k+1 Bd_k)^-1 Bd_k' P_k+1 Ad_k
    P_k = Q + Ad_k' P_k+1 (Ad_k - Bd_k K_k),        P_N = Q_final

so the command is du_k = -K_k x_k on top of the plan's own controls. The gains depend on the
plan and the controller's rate only: computed once per plan and stored with the flights.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli.fly.errors import ATT, N_ERROR, POS, RATE, VEL, error_dynamics


@dataclass
class Gains:
    times: np.ndarray  # (N,) the controller's sample times, s
    gains: np.ndarray  # (N, nu, n) K_k: du = -K_k (x, actuator deviation, past corrections)
    a: np.ndarray  # (N, 12, 12) the continuous linearization at t_k
    b: np.ndarray  # (N, 12, nu)

    def at(self, k):
        return self.gains[min(k, len(self.gains) - 1)]


def expm(m):
    """Matrix exponential by scaling and squaring of a degree-12 Taylor series (accurate to
    the rounding for the small, well-scaled blocks of a controller sample)."""
    m = np.asarray(m, float)
    norm = np.max(np.sum(np.abs(m), axis=1)) if m.size else 0.0
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0.5 else 0
    a = m / 2.0**squarings
    out, term = np.eye(len(m)), np.eye(len(m))
    for k in range(1, 13):
        term = term @ a / k
        out = out + term
    for _ in range(squarings):
        out = out @ out
    return out


def discretize(a, b, h):
    """(Ad, Bd) of x' = A x + B u with u held over a step of length h."""
    n, nu = a.shape[0], b.shape[1]
    block = np.zeros((n + nu, n + nu))
    block[:n, :n], block[:n, n:] = a, b
    e = expm(block * h)
    return e[:n, :n], e[:n, n:]


def linearize(dynamics, reference, times):
    """A_k, B_k of the error dynamics at ``times`` along ``reference`` (a function t ->
    (y_ref, u_ref)), exact Jacobians at x = 0, du = 0."""
    f = error_dynamics(dynamics)
    x, u = ca.SX.sym("x", N_ERROR), ca.SX.sym("u", dynamics.size1_in(1))
    y_ref, u_ref = ca.SX.sym("y_ref", dynamics.size1_in(0)), ca.SX.sym("u_ref", u.numel())
    xdot = f(x, u, y_ref, u_ref)
    jac = ca.Function("error_jacobians", [x, u, y_ref, u_ref], [ca.jacobian(xdot, x), ca.jacobian(xdot, u)])
    n = len(times)
    ys, us = zip(*(reference(t) for t in times))
    ys, us = np.array(ys).T, np.array(us).T
    a, b = jac.map(n)(np.zeros((N_ERROR, n)), us, ys, us)
    a = np.array(a.full()).reshape(N_ERROR, n, N_ERROR).transpose(1, 0, 2)
    b = np.array(b.full()).reshape(N_ERROR, n, -1).transpose(1, 0, 2)
    return a, b


def bryson(errors, control_ranges):
    """(Q, R) by Bryson's rule: 1 / (largest acceptable value)^2 on the diagonal.
    ``errors``: (position m, attitude deg, velocity m/s, rate rad/s); ``control_ranges``:
    the largest acceptable correction of each control, in its unit."""
    position, attitude_deg, velocity, rate = errors
    scale = np.empty(N_ERROR)
    scale[VEL], scale[RATE], scale[POS] = velocity, rate, position
    scale[ATT] = np.radians(attitude_deg)
    return np.diag(1 / scale**2), np.diag(1 / np.asarray(control_ranges, float)**2)


def riccati(ad, bd, q, r, q_final):
    """The gains K_k of the discrete time-varying LQR (module docstring) and P_0."""
    p = np.array(q_final, float)
    gains = np.empty((len(ad), bd.shape[2], ad.shape[1]))
    for k in range(len(ad) - 1, -1, -1):
        a, b = ad[k], bd[k]
        bp = b.T @ p
        gains[k] = np.linalg.solve(r + bp @ b, bp @ a)
        p = q + a.T @ p @ (a - b @ gains[k])
        p = 0.5 * (p + p.T)  # keep it symmetric against rounding
    return gains, p


def sample_times(t_final, rate_hz):
    """The controller's sample times 0, h, 2h, ... < t_final."""
    h = 1.0 / rate_hz
    n = max(1, int(np.ceil(t_final / h - 1e-9)))
    return np.arange(n) * h


def augmented(a, b, h, time_constant=0.0, delay=0):
    """(Ad, Bd) of one controller sample of the error dynamics with the actuators: a first-
    order lag a' = (c - a) / time_constant between the held correction c and the actuator
    deviation a, and ``delay`` samples of dead time (a shift register of the last corrections).
    The state: (x, a if lagged, c_k-1, ..., c_k-delay); without lag or delay, (Ad, Bd) of x."""
    n, nu = a.shape[0], b.shape[1]
    if time_constant > 0:
        block = np.zeros((n + 2 * nu, n + 2 * nu))
        block[:n, :n], block[:n, n:n + nu] = a, b
        block[n:n + nu, n:n + nu] = -np.eye(nu) / time_constant
        block[n:n + nu, n + nu:] = np.eye(nu) / time_constant
        e = expm(block * h)
        ad, bd = e[:n + nu, :n + nu], e[:n + nu, n + nu:]
    else:
        ad, bd = discretize(a, b, h)
    if delay == 0:
        return ad, bd
    m = ad.shape[0]
    size = m + delay * nu
    a_full, b_full = np.zeros((size, size)), np.zeros((size, nu))
    a_full[:m, :m] = ad
    a_full[:m, m + (delay - 1) * nu:] = bd  # the correction of ``delay`` samples ago acts
    for j in range(1, delay):  # c_k-j becomes c_k-j-1
        a_full[m + j * nu:m + (j + 1) * nu, m + (j - 1) * nu:m + j * nu] = np.eye(nu)
    b_full[m:m + nu] = np.eye(nu)  # c_k is the newest entry
    return a_full, b_full


def plan_gains(dynamics, reference, t_final, rate_hz, q, r, q_final, time_constant=0.0,
               delay=0):
    """Gains of the LQR tracker for a plan of duration ``t_final`` at ``rate_hz``, designed
    with the actuators' lag and dead time (``augmented``): Q weighs the tracking error only
    (not the actuator deviation nor the corrections under way), R the correction."""
    times = sample_times(t_final, rate_hz)
    a, b = linearize(dynamics, reference, times)
    steps = np.diff(np.append(times, t_final))
    ad, bd = (np.array(v) for v in zip(*(augmented(a[k], b[k], steps[k], time_constant, delay)
                                         for k in range(len(times)))))
    size = ad.shape[1]
    q_full, qf_full = np.zeros((size, size)), np.zeros((size, size))
    q_full[:N_ERROR, :N_ERROR], qf_full[:N_ERROR, :N_ERROR] = q, q_final
    gains, _ = riccati(ad, bd, q_full, r, qf_full)
    return Gains(times, gains, a, b)
