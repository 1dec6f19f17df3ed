"""sigma from depth, speed and cavity pressure, and the ventilation law (issue 14), against
numbers computed by hand here (docs/cavity-physics.md, section 'Cavitation number'); the
model's cavity follows sigma; the trim is the fixed-sigma trim whatever the cavity model."""

import math

import numpy as np
import pytest
from helpers.scopes import shared

from supercav_cli.config.loader import load_model_config
from supercav_cli.config.physics import build_model
from supercav_cli.model import cavitation as cav
from supercav_cli.model.states import STATE

RHO, G, P_ATM, P_V, CD0, D_N = 1025.0, 9.81, 101325.0, 2339.0, 0.82, 0.07
Q85 = 0.5 * RHO * 85.0**2  # 3 702 812.5 Pa


@pytest.mark.parametrize("depth, speed, p_c, sigma", [
    # (p_atm + rho g h - p_c) / (rho V^2 / 2), the numbers written out
    (0.0, 85.0, P_V, (101325.0 - 2339.0) / 3702812.5),                   # 0.026733
    (25.0, 85.0, P_V, (101325.0 + 251381.25 - 2339.0) / 3702812.5),      # 0.094622
    (50.0, 85.0, 27268.75, (101325.0 + 502762.5 - 27268.75) / 3702812.5),  # 0.155779
    (0.0, 120.0, P_V, (101325.0 - 2339.0) / 7380000.0),                  # 0.013413
])
def test_sigma_from_depth_and_speed(depth, speed, p_c, sigma):
    p_inf = cav.ambient_pressure(depth, P_ATM, RHO, G)
    assert cav.cavitation_number(p_inf, p_c, speed, RHO) == pytest.approx(sigma, rel=1e-12)


def test_the_leakage_law_at_hand_points():
    """Q = gamma V S_max (sigma_v / sigma - 1), S_max = pi/4 d_N^2 C_D0 (1 + sigma) / sigma,
    at the surface and at 50 m, 85 m/s, sigma = 0.02, gamma = 0.01."""
    for depth, q_expected in ((0.0, 0.046054), (50.0, 0.974775)):
        sigma_v = (P_ATM + RHO * G * depth - P_V) / Q85
        s_max = math.pi / 4 * D_N**2 * CD0 * 1.02 / 0.02  # 0.160942 m^2
        flow = 0.01 * 85.0 * s_max * (sigma_v / 0.02 - 1)
        assert flow == pytest.approx(q_expected, rel=1e-4)
        c_q = cav.ventilation_coefficient(0.02, sigma_v, CD0, 0.01)
        assert c_q * 85.0 * D_N**2 == pytest.approx(flow, rel=1e-12)


def test_sigma_from_ventilation_inverts_the_law():
    sigma_v = (P_ATM - P_V) / Q85
    assert cav.sigma_from_ventilation(0.0, sigma_v, CD0, 0.01) == pytest.approx(sigma_v,
                                                                                rel=1e-12)
    previous = sigma_v
    for sigma in (0.025, 0.02, 0.015, 0.01):  # more gas, lower sigma, and back again
        c_q = cav.ventilation_coefficient(sigma, sigma_v, CD0, 0.01)
        assert cav.sigma_from_ventilation(c_q, sigma_v, CD0, 0.01) == pytest.approx(
            sigma, rel=1e-10)
        assert sigma < previous
        previous = sigma


@pytest.fixture(scope=shared("module"))
def models():
    """The fixed-sigma model and the two ambient ones, same vehicle and water."""
    base = load_model_config()
    out = {"paper": build_model(base)}
    for pressure in ("fixed", "ventilated"):
        env = base.environment.model_copy(update={"cavitation": base.environment.cavitation
                                                  .model_copy(update={
                                                      "model": "ambient",
                                                      "cavity_pressure": pressure})})
        out[{"fixed": "fixed_pc"}.get(pressure, pressure)] = build_model(base.model_copy(update={"environment": env}))
    return out


def level(speed, z=0.0):
    y = np.zeros(len(STATE))
    y[STATE.index("u")], y[STATE.index("z")], y[STATE.index("q0")] = speed, z, 1.0
    return y


def test_sigma_of_the_model_follows_depth_and_speed(models):
    """Fixed p_c: chosen so that the trim (85 m/s, 20 m) has sigma = 0.02; 25 m deeper and at
    120 m/s the model's sigma is the hand value."""
    m = models["fixed_pc"]
    p_c = P_ATM + RHO * G * 20.0 - 0.02 * Q85
    assert m.cavity_pressure == pytest.approx(p_c, rel=1e-12)
    u = np.zeros(m.n_controls)
    for z, speed in ((0.0, 85.0), (-25.0, 85.0), (0.0, 120.0)):
        expected = (P_ATM + RHO * G * (20.0 - z) - p_c) / (0.5 * RHO * speed**2)
        out = m.evaluate(level(speed, z), u)
        assert out["sigma"] == pytest.approx(expected, rel=1e-12)
        assert out["cavity_pressure"] == pytest.approx(p_c, rel=1e-12)


def test_ventilation_sets_sigma_and_the_cavitator_drag(models):
    """The trim's gas flow holds sigma = 0.02 at the reference; twice that flow lowers sigma
    to the root of the law, and the cavitator drag is C_D0 (1 + sigma) q A at zero incidence."""
    m = models["ventilated"]
    sigma_v = (P_ATM + RHO * G * 20.0 - P_V) / Q85
    flow = cav.ventilation_coefficient(0.02, sigma_v, CD0, 0.01) * 85.0 * D_N**2
    assert m.trim_ventilation == pytest.approx(flow, rel=1e-12)
    iv = m.control_index("ventilation")
    for q, sigma in ((flow, 0.02), (2 * flow, None)):
        u = np.zeros(m.n_controls)
        u[iv] = q
        out = m.evaluate(level(85.0), u)
        if sigma is None:  # solve the law by bisection here, independently of the closed form
            lo, hi = 1e-4, sigma_v
            for _ in range(200):
                mid = 0.5 * (lo + hi)
                c = 0.01 * math.pi / 4 * CD0 * (1 + mid) / mid * (sigma_v / mid - 1)
                lo, hi = (mid, hi) if c > q / (85.0 * D_N**2) else (lo, mid)
            sigma = lo
        assert out["sigma"] == pytest.approx(sigma, rel=1e-9)
        drag = -out["forces"][m.component_names.index("cavitator")][0]
        assert drag == pytest.approx(CD0 * (1 + sigma) * Q85 * math.pi * D_N**2 / 4, rel=1e-9)


def test_the_cavity_follows_sigma(models):
    """Deeper at the same cavity pressure or gas flow: sigma rises and the cavity shrinks, so
    the fins are more immersed; in the fixed-sigma model nothing changes."""
    for name in ("fixed_pc", "ventilated"):
        m = models[name]
        uu = np.zeros(m.n_controls)
        if m.trim_ventilation is not None:
            uu[m.control_index("ventilation")] = m.trim_ventilation
        a, b = (m.evaluate(level(85.0, z), uu) for z in (0.0, -5.0))
        assert b["sigma"] > a["sigma"]
        assert np.all(b["immersion"] > a["immersion"])
    base = models["paper"]
    u = np.zeros(base.n_controls)
    a, b = (base.evaluate(level(85.0, z), u) for z in (0.0, -5.0))
    np.testing.assert_array_equal(a["immersion"], b["immersion"])


def test_the_trim_is_the_fixed_sigma_trim(trim85, models):
    from supercav_cli import api

    cfg = load_model_config()
    for name in ("fixed_pc", "ventilated"):
        m = models[name]
        tr = api.trim(cfg, m)
        np.testing.assert_allclose(tr.state, trim85.state, atol=1e-9)
        np.testing.assert_allclose(tr.controls[:len(trim85.controls)], trim85.controls,
                                   rtol=1e-7, atol=1e-9)
        assert m.evaluate(tr.state, tr.controls)["sigma"] == pytest.approx(0.02, rel=1e-7)  # IPOPT bound relaxation


def test_an_ambient_sigma_plan_stays_submerged(trim85, models):
    """z <= depth - min_submergence (20 - 5 = 15 m above the trim, z up) bounds every
    maneuver with sigma from depth; the paper's sigma has no surface."""
    from supercav_cli import api

    cfg = load_model_config()
    mcfg, source = api.load_maneuver("dive")
    z = STATE.index("z")
    for name, expected in (("paper", np.inf), ("fixed_pc", 15.0), ("ventilated", 15.0)):
        model = models[name]
        tr = trim85 if name == "paper" else api.trim(cfg, model)
        ocp = api.build_maneuver(model, tr, mcfg, source).ocp
        assert ocp.state_upper[z] == expected, name
