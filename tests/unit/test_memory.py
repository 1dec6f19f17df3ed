"""The delayed cavity (issue 14, model/memory.py) against geometry derived by hand here: a
straight flight (with sideslip) gives the quasi-steady cavity exactly; a steady turn puts the
transom off the cavitator's past path by sqrt(rho^2 + L^2) - rho; a sideslip step reaches the
transom's section only after the advection delay L / V."""

import math

import numpy as np
import pytest

from supercav_cli.model.memory import delayed_cavity
from supercav_cli.model.states import STATE
from helpers.scopes import shared

V, L, HULL_R = 85.0, 4.0, 0.1  # m/s; cavitator to transom, m; hull radius, m
POS, VEL, RATE, ATT = STATE.slices("position", "velocity", "rate", "attitude")


def spec_radius(xi, sigma=0.02, cd0=0.82, d_n=0.07):
    """Munzer-Reichardt radius from the spec's formulas, written out again here."""
    cd = cd0 * (1 + sigma)
    d_max, l_c = d_n * math.sqrt(cd / sigma), d_n * math.sqrt(cd * math.log(1 / sigma)) / sigma
    return d_max / 2 * (1 - (2 * xi / l_c - 1) ** 2) ** (1 / 2.4)


def states_of(times, heading, position_cg, v_body, rate_r=0.0):
    n = len(times)
    y = np.zeros((n, len(STATE)))
    y[:, POS], y[:, VEL] = position_cg, v_body
    y[:, STATE.index("r")] = rate_r
    y[:, STATE.index("q0")], y[:, STATE.index("q3")] = np.cos(heading / 2), np.sin(heading / 2)
    return y


def level_flight(v_body, u):
    """Straight level flight along x from the origin at the body velocity ``v_body``, no
    rotation, controls ``u``, at any time (negative ones included)."""

    def history(t):
        t = np.asarray(t, float)
        return states_of(t, 0.0, np.outer(t, v_body), v_body), np.tile(u, (len(t), 1))

    return history


def turn_history(model, rate):
    """A steady turn at yaw rate ``rate``: the cavitator on a circle of radius V / rate through
    the origin, heading +x at t = 0, the body axis along its velocity (v_N = v + omega x r_N =
    V b1); controls zero. (times) -> (states, controls), any time."""
    rho_t = V / rate
    r_nb = model.geometry.r_cavitator  # (2, 0, 0): the cavitator 2 m ahead of the CG
    u = np.zeros(model.n_controls)

    def history(t):
        t = np.asarray(t, float)
        psi = rate * t
        b1 = np.column_stack([np.cos(psi), np.sin(psi), 0 * psi])
        r_n = np.column_stack([rho_t * np.sin(psi), rho_t * (1 - np.cos(psi)), 0 * psi])
        v_body = np.array([V, -rate * r_nb[0], 0.0])
        return states_of(t, psi, r_n - r_nb[0] * b1, v_body, rate), np.tile(u, (len(t), 1))

    return history


def test_straight_flight_with_sideslip_is_the_quasi_steady_cavity(model):
    beta = math.radians(1.0)  # the body axis 1 deg off the flight path, no rotation
    v_body = np.array([V * math.cos(beta), V * math.sin(beta), 0.0])
    u = np.zeros(model.n_controls)

    history = level_flight(v_body, u)

    times = np.linspace(0.0, 0.5, 7)
    res = delayed_cavity(model, times, history)
    # the transom 4 m behind, 4 sin(1 deg) = 0.069810 m off the path, at xi = 4 cos(1 deg)
    np.testing.assert_allclose(res.offset, L * math.sin(beta), rtol=1e-9)
    np.testing.assert_allclose(res.age, L * math.cos(beta) / V, rtol=1e-9)
    np.testing.assert_allclose(res.h_p, res.quasi_steady_h_p, atol=1e-12)
    qs = model.breakdown.map(len(times))(y=history(times)[0].T, u=np.tile(u, (len(times), 1)).T)
    np.testing.assert_allclose(res.immersion.T, np.array(qs["immersion"].full()), atol=1e-12)
    h = HULL_R - (spec_radius(L * math.cos(beta)) - L * math.sin(beta)) * math.cos(beta)
    np.testing.assert_allclose(res.h_p, h, rtol=1e-9)


@pytest.mark.parametrize("rate", [0.5, 1.0])
def test_a_steady_turn_puts_the_transom_off_the_past_path(model, rate):
    """Cavitator on a circle of radius rho = V / r, body axis along its velocity: the quasi-
    steady cavity is centred on the transom (offset 0), the delayed one is sqrt(rho^2 + L^2)
    - rho away, its section formed atan(L / rho) of heading earlier, at that angle alpha_p."""
    rho_t = V / rate
    history = turn_history(model, rate)
    times = np.array([0.0, 0.3, 1.0])
    res = delayed_cavity(model, times, history)
    phi = math.atan(L / rho_t)
    offset = math.hypot(rho_t, L) - rho_t  # 0.0470523 m at 0.5 rad/s, 0.0940656 at 1.0
    np.testing.assert_allclose(res.offset, offset, rtol=1e-8)
    np.testing.assert_allclose(res.age, rho_t * phi / V, rtol=1e-8)
    np.testing.assert_allclose(res.alpha_p, phi, rtol=1e-7)
    np.testing.assert_allclose(res.quasi_steady_offset, 0.0, atol=1e-9)
    h = HULL_R - (spec_radius(rho_t * phi) - offset) * math.cos(phi)
    np.testing.assert_allclose(res.h_p, h, rtol=1e-7)
    assert np.all(res.h_p > res.quasi_steady_h_p)  # memory brings the wall closer


def test_a_sideslip_step_reaches_the_transom_after_the_delay(model):
    """Straight flight along x; at t0 the body starts to slide sideways at w (no rotation).
    Until t0 + L/V the transom's section is one formed before t0, on the old line: the
    transom is w (t - t0) off it; afterwards the section is on the new path, and the offset
    is the quasi-steady L sin(beta). The quasi-steady cavity jumps at t0."""
    t0, w = 0.1, 2.0
    tau = L / V
    u = np.zeros(model.n_controls)

    def history(t):
        t = np.asarray(t, float)
        side = np.where(t > t0, w * (t - t0), 0.0)
        cg = np.column_stack([V * t, side, 0 * t])
        v_body = np.column_stack([np.full_like(t, V), np.where(t > t0, w, 0.0), 0 * t])
        return states_of(t, 0.0, cg, v_body), np.tile(u, (len(t), 1))

    before = t0 + np.array([0.25, 0.5, 0.75]) * tau
    res = delayed_cavity(model, before, history)
    np.testing.assert_allclose(res.offset, w * (before - t0), rtol=1e-6)
    beta = math.atan2(w, V)
    np.testing.assert_allclose(res.quasi_steady_offset, L * math.sin(beta), rtol=1e-9)
    after = t0 + np.array([1.5, 3.0]) * tau
    res = delayed_cavity(model, after, history)
    np.testing.assert_allclose(res.offset, L * math.sin(beta), rtol=1e-6)
    np.testing.assert_allclose(res.h_p, res.quasi_steady_h_p, atol=1e-9)


# ---------------------------------------------------------------- the model's delayed cavity
def _memory_inputs(m, history, t):
    """(y, u, then the memory quantities per station) at time t, the delays from y(t)."""
    y, u = (a[0] for a in history(np.array([t])))
    ages = np.array(m.memory.delays(y).full()).ravel()
    args = [y, u]
    for age in ages:
        y_d, u_d = (a[0] for a in history(np.array([t - age])))
        args.append(m.memory.quantities(y_d, u_d))
    return args, ages


def test_delayed_model_in_straight_flight_is_the_quasi_steady_model(delayed_model):
    """Sideslip, roll and pitch, no rotation rate: the past path is one straight line, so the
    delayed dynamics, contact and immersions equal the quasi-steady ones."""
    m = delayed_model
    beta = math.radians(1.5)
    y0 = np.zeros(len(STATE))
    y0[VEL] = [V * math.cos(beta), 0.0, -V * math.sin(beta)]
    y0[ATT] = [math.cos(0.1), math.sin(0.1), 0.02, 0.0]
    y0[ATT] /= np.linalg.norm(y0[ATT])
    u = np.array(m.control_lower + 0.3 * (m.control_upper - m.control_lower))
    from supercav_cli.model.memory import straight_history

    history = straight_history(y0, u)
    args, ages = _memory_inputs(m, history, 0.0)
    np.testing.assert_allclose(ages, np.array(m.memory_lengths()) / V, rtol=1e-12)
    np.testing.assert_allclose(np.array(m.memory.dynamics(*args).full()),
                               np.array(m.dynamics(y0, u).full()), rtol=1e-9, atol=1e-9)
    qs = m.evaluate(y0, u)
    a, h = (float(v) for v in m.memory.contact(*args))
    assert h == pytest.approx(float(qs["h_p"]), abs=1e-12)
    assert a == pytest.approx(float(qs["alpha_p"]), abs=1e-12)
    np.testing.assert_allclose(np.array(m.memory.immersion(*args).full()).ravel(),
                               qs["immersion"], atol=1e-12)


@pytest.mark.parametrize("rate", [0.5, 1.0])
def test_delayed_model_in_a_steady_turn_against_hand_geometry(delayed_model, rate):
    """The transom against the section formed L/V earlier, worked out here in the turn's own
    plane: P = (-rho sin phi, rho (1 - cos phi)), direction d = (cos phi, -sin phi), phi =
    L / rho; offset |(T - P) x d| of the transom T = (-L, 0); virtual cavitator L d ahead of P;
    alpha_p = phi."""
    m = delayed_model
    rho_t = V / rate
    u = np.zeros(m.n_controls)
    history = turn_history(m, rate)
    args, _ = _memory_inputs(m, history, 0.0)
    phi = L / rho_t
    p = np.array([-rho_t * math.sin(phi), rho_t * (1 - math.cos(phi))])
    d = np.array([math.cos(phi), -math.sin(phi)])
    rel = np.array([-L, 0.0]) - p
    offset = abs(rel[0] * d[1] - rel[1] * d[0])
    xi = L - rel @ d
    h = HULL_R - (spec_radius(xi) - offset) * math.cos(phi)
    alpha_p, h_p = (float(v) for v in m.memory.contact(*args))
    assert alpha_p == pytest.approx(phi, rel=1e-7)
    assert h_p == pytest.approx(h, rel=1e-7)
    assert offset == pytest.approx(L**2 / (2 * rho_t), rel=2e-3)  # 47 mm, 94 mm
    quasi = float(m.evaluate(args[0], u)["h_p"])
    assert h_p > quasi + 0.9 * offset * math.cos(phi) - 1e-3  # memory: the wall comes closer


@pytest.mark.parametrize("rate", [0.5, 1.0])
def test_the_fins_see_the_section_formed_at_the_fins_in_a_steady_turn(model, delayed_model,
                                                                      rate):
    """Two computations of the fins' delayed section: the closest point of the past path to
    the fin plane (model/memory.py) and the model's delay L_fins / |v_N| with its virtual
    cavitator (the transcription's) agree to 1e-5; the transom's older section would move the
    immersions by 4e-3 or more. The turn to starboard moves the cavity towards the port fin."""
    history = turn_history(model, rate)
    res = delayed_cavity(model, np.array([0.0, 0.3]), history)
    np.testing.assert_array_equal(res.time, [0.0, 0.3])
    one = delayed_cavity(model, np.array([0.3]), history)  # a single time: the same numbers
    np.testing.assert_allclose(one.immersion[0], res.immersion[1], atol=1e-12)
    args, ages = _memory_inputs(delayed_model, history, 0.0)
    x_n = model.geometry.r_cavitator[0]
    np.testing.assert_allclose(ages, [(x_n - model.fins[0].root[0]) / V, L / V], rtol=1e-12)
    own = np.array(delayed_model.memory.immersion(*args).full()).ravel()
    transom = np.array(delayed_model.memory.immersion(args[0], args[1], args[3],
                                                      args[3]).full()).ravel()
    for row in res.immersion:  # a steady turn: the same at every time
        np.testing.assert_allclose(row, own, atol=1e-5)
        assert np.max(np.abs(row - transom)) > 4e-3
    qs = np.array(model.evaluate(args[0], args[1])["immersion"]).ravel()
    assert np.allclose(qs, qs[0], atol=1e-12)  # quasi-steady: centred, all fins alike
    assert res.immersion[0][0] < qs[0] < res.immersion[0][2]
    assert res.immersion[0][1] == pytest.approx(res.immersion[0][3], abs=1e-12)


@pytest.fixture(scope=shared("module"))
def ambient_delayed_model(model_config):
    """Sigma from depth with a fixed cavity pressure (chosen for the trim), delayed cavity."""
    from supercav_cli.config.physics import build_model

    env = model_config.environment
    env = env.model_copy(update={"cavitation": env.cavitation.model_copy(
        update={"memory": "delayed", "model": "ambient", "cavity_pressure": "fixed"})})
    return build_model(model_config.model_copy(update={"environment": env}))


def test_a_straight_climb_sizes_the_section_with_the_sigma_of_its_formation(
        ambient_delayed_model):
    """Climbing straight at 3 deg (level body, w = -V sin(gamma) up): with the cavity
    pressure fixed for the trim at 85 m/s, sigma = 0.02 - 2 g z / V^2. The transom's section
    formed L cos(gamma) / V ago, lower by V sin(gamma) of that: its radius is the one at that
    deeper sigma, not at the present one (the quasi-steady cavity's)."""
    m, gamma, g = ambient_delayed_model, math.radians(3.0), 9.81
    v_body = np.array([V * math.cos(gamma), 0.0, V * math.sin(gamma)])
    u = np.zeros(m.n_controls)

    history = level_flight(v_body, u)

    times = np.array([0.3, 0.6])
    res = delayed_cavity(m, times, history)
    age = L * math.cos(gamma) / V
    np.testing.assert_allclose(res.age, age, rtol=1e-9)
    z_then = V * math.sin(gamma) * (times - age)
    sigma_then = 0.02 - 2 * g * z_then / V**2
    h = [HULL_R - (spec_radius(L * math.cos(gamma), s) - L * math.sin(gamma)) * math.cos(gamma)
         for s in sigma_then]
    np.testing.assert_allclose(res.h_p, h, rtol=1e-8)
    sigma_now = 0.02 - 2 * g * V * math.sin(gamma) * times / V**2
    h_now = [HULL_R - (spec_radius(L * math.cos(gamma), s) - L * math.sin(gamma)) *
             math.cos(gamma) for s in sigma_now]
    np.testing.assert_allclose(res.quasi_steady_h_p, h_now, rtol=1e-8)
    assert np.all(np.abs(res.h_p - res.quasi_steady_h_p) > 1e-5)


def test_the_offset_smoothing_reaches_the_delayed_cavity_and_keeps_its_straight_limit(
        model_config):
    """planing.offset_smoothing = 1e-4 m (100 times the default's floor, so that it shows):
    in straight flight at 1 deg of sideslip the delayed cavity is still the quasi-steady one
    exactly, and both are the hand value with the offset sqrt(b^2 + eps^2), 7e-8 m off the
    unsmoothed one."""
    from supercav_cli.config.physics import build_model

    eps, beta = 1e-4, math.radians(1.0)
    veh = model_config.vehicle
    veh = veh.model_copy(update={"planing": veh.planing.model_copy(
        update={"offset_smoothing": eps})})
    m = build_model(model_config.model_copy(update={"vehicle": veh}))
    v_body = np.array([V * math.cos(beta), V * math.sin(beta), 0.0])
    u = np.zeros(m.n_controls)

    history = level_flight(v_body, u)

    res = delayed_cavity(m, np.linspace(0.0, 0.5, 4), history)
    np.testing.assert_allclose(res.h_p, res.quasi_steady_h_p, atol=1e-12)
    b, xi = L * math.sin(beta), L * math.cos(beta)
    h = HULL_R - (spec_radius(xi) - math.hypot(b, eps)) * math.cos(beta)
    np.testing.assert_allclose(res.h_p, h, rtol=1e-9)
    unsmoothed = HULL_R - (spec_radius(xi) - b) * math.cos(beta)
    assert abs(h - unsmoothed) > 5e-8


def test_a_section_older_than_the_search_window_is_refused(model):
    history = turn_history(model, 0.5)
    with pytest.raises(ValueError, match="^the station's section is older than max_age: raise it$"):
        delayed_cavity(model, np.array([0.0]), history, max_age=0.5 * L / V)


def test_a_ventilated_straight_flight_is_the_quasi_steady_cavity_at_its_gas_flow(model_config):
    """Level straight flight with sideslip and a steady gas flow: sigma (and so the cavity)
    is the same at every time, so the delayed transom contact equals the quasi-steady one,
    and both depend on the flow (more gas: a lower sigma, a larger cavity, less immersion)."""
    from supercav_cli.config.physics import build_model

    env = model_config.environment
    env = env.model_copy(update={"cavitation": env.cavitation.model_copy(
        update={"memory": "delayed", "model": "ambient", "cavity_pressure": "ventilated"})})
    m = build_model(model_config.model_copy(update={"environment": env}))
    beta = math.radians(1.0)
    v_body = np.array([V * math.cos(beta), V * math.sin(beta), 0.0])

    def flight(flow):
        u = np.zeros(m.n_controls)
        u[m.control_index("ventilation")] = flow

        history = level_flight(v_body, u)

        return delayed_cavity(m, np.array([0.2, 0.4]), history)

    low, high = flight(0.2), flight(1.0)
    for res in (low, high):
        np.testing.assert_allclose(res.h_p, res.quasi_steady_h_p, atol=1e-12)
    assert np.all(high.h_p < low.h_p - 1e-4)
