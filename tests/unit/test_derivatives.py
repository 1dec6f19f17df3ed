"""Exact (CasADi AD) Jacobian of the dynamics against central finite differences.

IPOPT is given exact derivatives (spec 7): a wrong Jacobian would stall it or make it converge
to a non-solution, and a kink (plain max/min, linear table interpolation) shows up as a
disagreement between AD and finite differences. The finite differences are Richardson-
extrapolated central differences, D = (4 D(h/2) - D(h)) / 3 with error O(h^4), so a relative
agreement of 1e-5 is meaningful.
"""

import math

import casadi as ca
import numpy as np
import pytest

from supercav_cli.model.rotation import quaternion_from_euler_321
from supercav_cli.model.states import STATE
from supercav_cli.config.physics import build_model
from helpers.scopes import shared

# step scale per variable: u v w | p q r | x y z | q0..q3 | thrust, cavitator, fins
STEP_SCALE = np.array([100, 10, 10, 1, 1, 1, 100, 100, 100, 1, 1, 1, 1,
                       1e4, 0.1, 0.1, 0.1, 0.1], float)
REL_STEP = 1e-4
RATE, POS, ATT = STATE.slices("rate", "position", "attitude")
TOLERANCE = 1e-5
FLOOR = 1e-6  # entries below FLOOR * (largest entry of their row) are compared absolutely


def linear_fin_config(model_config):
    """The default config with fins.coefficients.model = linear (frozen models: copy)."""
    fins = model_config.vehicle.fins
    assert fins.coefficients.linear is not None
    coeffs = fins.coefficients.model_copy(update={"model": "linear"})
    vehicle = model_config.vehicle.model_copy(
        update={"fins": fins.model_copy(update={"coefficients": coeffs})})
    return model_config.model_copy(update={"vehicle": vehicle})


@pytest.fixture(scope=shared("module"))
def linear_model(model_config):
    return build_model(linear_fin_config(model_config))


def test_linear_config_selects_linear_coefficients(linear_model, model):
    from supercav_cli.model.fins import LinearFinCoefficients, TableFinCoefficients
    assert isinstance(linear_model.fin_coefficients, LinearFinCoefficients)
    assert isinstance(model.fin_coefficients, TableFinCoefficients)


def perturbed_state(trim, contact):
    """Trim perturbed: sideslip, extra incidence, non-zero rates, attitude and position."""
    y = trim.state.copy()
    y[STATE.index("v")] += 1.0  # sideslip ~0.67 deg
    y[STATE.index("w")] += 0.3
    y[RATE] = [0.5, 0.05, -0.03]  # roll, pitch, yaw rates, rad/s
    y[POS] = [10.0, -3.0, -7.0]
    if contact:
        # incidence ~2.3 deg > critical 1.71 deg: the transom planes on the cavity wall
        y[STATE.index("w")] = 85.0 * math.tan(math.radians(2.3))
        y[RATE] = [0.2, 0.02, -0.01]
    y[ATT] = np.array(quaternion_from_euler_321(0.2, 0.03, 0.1).full()).ravel()
    u = trim.controls.copy()
    u[3], u[4] = 0.02, -0.01  # rudders
    return y, u


def fd_jacobian(model, z):
    ny = model.n_states
    f = lambda zz: np.array(model.dynamics(zz[:ny], zz[ny:]).full()).ravel()  # noqa: E731
    jac = np.zeros((ny, z.size))
    for j in range(z.size):
        def central(h, j=j):
            e = np.zeros(z.size)
            e[j] = h
            return (f(z + e) - f(z - e)) / (2 * h)
        h = REL_STEP * STEP_SCALE[j]
        jac[:, j] = (4 * central(h / 2) - central(h)) / 3
    return jac


def ad_jacobian(model, y0, u0):
    y = ca.MX.sym("y", model.n_states)
    u = ca.MX.sym("u", model.n_controls)
    jac = ca.Function("dynamics_jacobian", [y, u], [ca.jacobian(model.dynamics(y, u), ca.vertcat(y, u))])
    return np.array(jac(y0, u0).full())


@pytest.mark.parametrize("which", ["table", "linear"])
@pytest.mark.parametrize("contact", [False, True], ids=["free", "planing"])
def test_jacobian_matches_finite_differences(model, linear_model, trim85, which, contact):
    m = model if which == "table" else linear_model
    assert m.n_controls == STEP_SCALE.size - m.n_states
    y0, u0 = perturbed_state(trim85, contact)
    h_p = float(m.evaluate(y0, u0)["h_p"])
    # the planing case really is in contact, the free one really is clear of the wall
    assert (h_p > m.planing.activation_width) if contact else (h_p < -m.planing.activation_width)
    jad = ad_jacobian(m, y0, u0)
    jfd = fd_jacobian(m, np.concatenate([y0, u0]))
    assert np.all(np.isfinite(jad))
    floor = FLOOR * np.abs(jad).max(axis=1, keepdims=True) + 1e-300
    err = np.abs(jad - jfd) / np.maximum(np.abs(jad), floor)
    worst = np.unravel_index(np.argmax(err), err.shape)
    print(f"{which} {'planing' if contact else 'free'}: worst relative error {err.max():.2e} "
          f"at d ydot[{worst[0]}] / d z[{worst[1]}]")
    assert err.max() < TOLERANCE, (worst, jad[worst], jfd[worst])
    # the Jacobian is not trivially sparse: forces depend on velocities and controls
    assert np.count_nonzero(np.abs(jad[0:6, 0:6]) > 1e-8) >= 20
    if not contact:  # (in the planing case fin_4 is out of the water: its rudder does nothing)
        assert np.all(np.abs(jad[0:6, 13:]).max(axis=0) > 0)  # every control acts
