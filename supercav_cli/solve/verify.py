"""Re-simulation check (spec section 9): integrate the dynamics with the optimal
piecewise-constant controls by an adaptive stiff integrator (CVODES, BDF) and compare
with the transcribed states at the nodes."""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from supercav_cli import interrupt


@dataclass
class Verification:
    states: np.ndarray  # (n+1, ny) re-simulated at the nodes
    max_position_error: float  # m
    max_velocity_error: float  # m/s (body velocity)
    max_rate_error: float  # rad/s
    max_attitude_error_deg: float  # angle of the relative rotation
    quaternion_norm_drift: float  # max | |q| - 1 | of the transcribed solution
    simulated_norm_drift: float  # same, along the re-simulation

    def as_dict(self):
        return {k: float(v) for k, v in self.__dict__.items() if k != "states"}


class Simulator:
    """One CVODES integrator over a unit interval with (u, h) as parameters, reused."""

    def __init__(self, dynamics, tol=1e-9):
        ny, nu = dynamics.size1_in(0), dynamics.size1_in(1)
        y = ca.MX.sym("y", ny)
        p = ca.MX.sym("p", nu + 1)
        ode = p[nu] * dynamics(y, p[:nu])
        self.nu = nu
        self.integrator = ca.integrator("resim", "cvodes", {"x": y, "p": p, "ode": ode}, 0.0,
                                        1.0, {"abstol": tol, "reltol": tol,
                                              "max_num_steps": 100000})

    def run(self, y0, controls, steps):
        out = [np.asarray(y0, float)]
        ny = len(out[0])
        for u, h in zip(controls, steps):
            if not np.all(np.isfinite(out[-1])):
                out.append(np.full(ny, np.nan))  # NaN/Inf reached: report it, do not integrate
                continue
            try:
                res = self.integrator(x0=out[-1], p=np.concatenate([u, [h]]))
                out.append(np.array(res["xf"].full()).ravel())
            except RuntimeError:  # CVODES failed (e.g. a non-finite derivative): NaN from here
                interrupt.check()
                out.append(np.full(ny, np.nan))
            interrupt.check()  # CasADi turns a signal inside CVODES into an error
        return np.array(out)


def attitude_error_deg(q_a, q_b):
    """Rotation angle between two attitudes (rows of unit quaternions), deg."""
    dot = np.abs(np.sum(q_a * q_b, axis=1)) / (np.linalg.norm(q_a, axis=1)
                                               * np.linalg.norm(q_b, axis=1))
    return np.degrees(2 * np.arccos(np.clip(dot, -1, 1)))


def verify(dynamics, time, states, controls, tol=1e-9, simulator=None):
    sim = simulator or Simulator(dynamics, tol)
    resim = sim.run(states[0], controls, np.diff(time))
    d = resim - states
    return Verification(
        states=resim,
        max_position_error=float(np.linalg.norm(d[:, 6:9], axis=1).max()),
        max_velocity_error=float(np.linalg.norm(d[:, 0:3], axis=1).max()),
        max_rate_error=float(np.linalg.norm(d[:, 3:6], axis=1).max()),
        max_attitude_error_deg=float(attitude_error_deg(resim[:, 9:13], states[:, 9:13]).max()),
        quaternion_norm_drift=float(np.abs(np.linalg.norm(states[:, 9:13], axis=1) - 1).max()),
        simulated_norm_drift=float(np.abs(np.linalg.norm(resim[:, 9:13], axis=1) - 1).max()),
    )
