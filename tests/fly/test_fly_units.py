"""Unit checks of the fly package against independent computations: the Wilson interval
against hand numbers, the matrix exponential and the discrete Riccati gains against scipy,
the error map and its inverse, the exact Jacobians against finite differences, the sampled
worlds' distributions and their independence of everything but (seed, run)."""

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from supercav_cli.config.scenario import Normal, Scenario, Uniform
from supercav_cli.fly import current, errors, lqr
from supercav_cli.fly.flight import compose_numeric, error_of, rotation
from supercav_cli.fly.study import wilson_interval
from supercav_cli.fly.world import draw, sample
from supercav_cli.model.rotation import rotation_matrix
from supercav_cli.model.states import STATE

ATT = STATE.slices("attitude")


def test_wilson_interval_against_hand_numbers():
    # p = 0.5, n = 100: centre 0.5, half width z sqrt(p q / n + z^2 / 4n^2) / (1 + z^2 / n)
    z = 1.959963984540054
    half = z * np.sqrt(0.25 / 100 + z**2 / 40000) / (1 + z**2 / 100)
    assert wilson_interval(50, 100) == pytest.approx((0.5 - half, 0.5 + half), abs=1e-12)
    # all successes: the upper end is 1, the lower n / (n + z^2)
    assert wilson_interval(200, 200) == pytest.approx((200 / (200 + z**2), 1.0), abs=1e-12)
    assert wilson_interval(0, 10) == pytest.approx((0.0, z**2 / (10 + z**2)), abs=1e-12)


def test_expm_and_discretization_match_scipy():
    rng = np.random.default_rng(3)
    for scale in (0.01, 1.0, 30.0):
        m = scale * rng.standard_normal((8, 8))
        assert np.allclose(lqr.expm(m), scipy.linalg.expm(m), rtol=1e-10, atol=1e-12)
    a, b, h = rng.standard_normal((4, 4)), rng.standard_normal((4, 2)), 0.05
    ad, bd = lqr.discretize(a, b, h)
    assert np.allclose(ad, scipy.linalg.expm(a * h), atol=1e-13)
    # Bd = integral_0^h expm(A s) ds B, by quadrature
    s = np.linspace(0, h, 2001)
    integral = np.trapezoid([scipy.linalg.expm(a * t) for t in s], s, axis=0)
    assert np.allclose(bd, integral @ b, atol=1e-8)


def test_time_invariant_riccati_converges_to_scipys_dare():
    rng = np.random.default_rng(5)
    a = np.eye(4) + 0.05 * rng.standard_normal((4, 4))
    b = 0.1 * rng.standard_normal((4, 2))
    q, r = np.diag([1.0, 2.0, 0.5, 1.0]), np.diag([0.3, 0.7])
    n = 2000
    gains, _ = lqr.riccati(np.repeat(a[None], n, 0), np.repeat(b[None], n, 0), q, r, q)
    p = scipy.linalg.solve_discrete_are(a, b, q, r)
    k = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    assert np.allclose(gains[0], k, rtol=1e-8, atol=1e-10)


def test_a_wrong_riccati_update_is_caught():
    """The test above would fail for a sign error in the gain (guard against a vacuous
    comparison: the two sides differ for a wrong formula)."""
    rng = np.random.default_rng(5)
    a = np.eye(4) + 0.05 * rng.standard_normal((4, 4))
    b = 0.1 * rng.standard_normal((4, 2))
    q, r = np.eye(4), np.eye(2)
    p = scipy.linalg.solve_discrete_are(a, b, q, r)
    right = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
    wrong = np.linalg.solve(r + b.T @ p @ b, b.T @ p)  # without A
    assert not np.allclose(right, wrong, rtol=1e-3)


def _random_state(rng):
    q = rng.standard_normal(4)
    q /= np.linalg.norm(q)
    return np.concatenate([rng.standard_normal(ATT.start), q])


def test_error_and_compose_are_inverse_and_small_rotations_read_as_rotation_vectors():
    rng = np.random.default_rng(7)
    x, y = ca.SX.sym("x", errors.N_ERROR), ca.SX.sym("y", len(STATE))
    yr = ca.SX.sym("yr", len(STATE))
    comp = ca.Function("c", [x, yr], [errors.compose(x, yr)])
    err = ca.Function("e", [y, yr], [errors.error(y, yr)])
    for _ in range(5):
        ref = _random_state(rng)
        dx = 0.1 * rng.standard_normal(errors.N_ERROR)
        y_ = np.array(comp(dx, ref).full()).ravel()
        assert np.linalg.norm(y_[ATT]) == pytest.approx(1.0, abs=1e-14)
        assert np.allclose(np.array(err(y_, ref).full()).ravel(), dx, atol=1e-12)
        assert np.allclose(error_of(y_, ref), dx, atol=1e-12)  # the numeric copies
        assert np.allclose(compose_numeric(dx, ref), y_, atol=1e-14)
    # a rotation by angle a about body axis b2: the attitude error is (0, a, 0)
    ref = _random_state(rng)
    angle = 1e-3
    dq = np.array([np.cos(angle / 2), 0, np.sin(angle / 2), 0])
    q = ref[ATT]
    prod = np.concatenate([[q[0] * dq[0] - q[1:] @ dq[1:]],
                           q[0] * dq[1:] + dq[0] * q[1:] + np.cross(q[1:], dq[1:])])
    y_ = np.concatenate([ref[:ATT.start], prod])
    assert np.allclose(error_of(y_, ref)[errors.ATT], [0, angle, 0], atol=1e-15)


def test_numeric_rotation_matches_the_model():
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = _random_state(rng)[ATT]
        assert np.allclose(rotation(q), np.array(ca.DM(rotation_matrix(ca.DM(q))).full()),
                           atol=1e-14)


def test_linearization_matches_finite_differences(model, trim85):
    """A, B of the error dynamics at a trim point against central differences of the model's
    own dynamics flown through compose/error (an independent route to the same Jacobian)."""
    tr = trim85
    y0, u0 = np.asarray(tr.state, float), np.asarray(tr.controls, float)
    a, b = lqr.linearize(model.dynamics, lambda t: (y0, u0), [0.0])
    x, yr = ca.SX.sym("x", errors.N_ERROR), ca.SX.sym("yr", len(STATE))
    comp = ca.Function("c", [x, yr], [errors.compose(x, yr)])
    f = lambda y, u: np.array(model.dynamics(y, u).full()).ravel()  # noqa: E731

    def xdot(dx, du):
        # d/dt error(y(t), y_ref(t)) by a small time step of both, from y = compose(dx)
        h = 1e-6
        y = np.array(comp(dx, y0).full()).ravel()
        y1, r1 = y + h * f(y, u0 + du), y0 + h * f(y0, u0)
        y1[ATT] /= np.linalg.norm(y1[ATT])
        r1[ATT] /= np.linalg.norm(r1[ATT])
        return (error_of(y1, r1) - error_of(y, y0)) / h

    eps = 1e-5
    fd_a = np.column_stack([(xdot(eps * e, 0) - xdot(-eps * e, 0)) / (2 * eps)
                            for e in np.eye(12)])
    scales = np.maximum(np.abs(u0), 1.0) * 1e-4
    fd_b = np.column_stack([(xdot(np.zeros(12), s * e) - xdot(np.zeros(12), -s * e)) / (2 * s)
                            for s, e in zip(scales, np.eye(len(u0)))])
    assert np.allclose(a[0], fd_a, rtol=2e-3, atol=2e-3 * np.abs(a[0]).max())
    assert np.allclose(b[0], fd_b, rtol=2e-3, atol=2e-3 * np.abs(b[0]).max())


def test_trim_lqr_gains_equal_scipys_discrete_are(model, trim85):
    """At a steady trim (A, B constant along straight level flight), the first gain of a long
    horizon equals the DARE gain of the same discretization (scipy)."""
    tr = trim85
    y0, u0 = np.asarray(tr.state, float), np.asarray(tr.controls, float)
    speed = y0[STATE.index("u")]

    def reference(t):  # the trim flown straight ahead: only x moves
        y = y0.copy()
        y[STATE.index("x")] += speed * t
        return y, u0

    ranges = 0.25 * (model.control_upper - model.control_lower)
    q, r = lqr.bryson((0.5, 1.0, 0.5, 0.2), ranges)
    g = lqr.plan_gains(model.dynamics, reference, 40.0, 50.0, q, r, q)
    assert np.allclose(g.a[0], g.a[-1], atol=1e-9 * np.abs(g.a).max())  # constant
    ad, bd = lqr.discretize(g.a[0], g.b[0], 1 / 50)
    p = scipy.linalg.solve_discrete_are(ad, bd, q, r)
    k = np.linalg.solve(r + bd.T @ p @ bd, bd.T @ p @ ad)
    assert np.allclose(g.gains[0], k, rtol=1e-5, atol=1e-7 * np.abs(k).max())
    # and it stabilizes the trim: every closed-loop eigenvalue inside the unit circle
    assert np.abs(np.linalg.eigvals(ad - bd @ g.gains[0])).max() < 1


def test_augmented_lag_and_dead_time_reduce_to_the_plain_step():
    rng = np.random.default_rng(2)
    a, b, h = 0.3 * rng.standard_normal((5, 5)), rng.standard_normal((5, 2)), 0.01
    ad, bd = lqr.discretize(a, b, h)
    # a very fast lag: the actuator follows at once, the step is the plain one's
    ad_l, bd_l = lqr.augmented(a, b, h, time_constant=1e-7)
    assert np.allclose(ad_l[:5, :5], ad, atol=1e-6) and np.allclose(bd_l[:5], bd, atol=1e-4)
    # one sample of dead time: the correction acts a step later, through Bd
    ad_d, bd_d = lqr.augmented(a, b, h, delay=1)
    assert np.allclose(ad_d[:5, 5:], bd) and np.allclose(bd_d[5:], np.eye(2))
    assert np.allclose(bd_d[:5], 0)


# ----------------------------------------------------------------------------- current filter
def _yaw(psi):
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _about(axis, angle):
    """The rotation matrix and quaternion of ``angle`` about the unit ``axis`` (Rodrigues)."""
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    r = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    return r, np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * np.asarray(axis)])


def test_the_current_and_the_bias_enter_the_filter_as_hand_derived():
    """Over one sample h, with the kinematics r' = R v_rel + w and v_rel' = b only: the
    current moves the position by w h, the bias the velocity by b h and the position by
    R b h^2 / 2; the measured velocity over ground is v_rel + R^T w (body axes)."""
    h, r = 0.01, _yaw(np.radians(30))
    a = np.zeros((errors.N_ERROR, errors.N_ERROR))
    a[errors.POS, errors.VEL] = r
    f, g = current.transition(a, np.zeros((errors.N_ERROR, 2)), h)
    cur, bias = current.CURRENT, current.BIAS
    assert np.allclose(f[errors.POS, cur], h * np.eye(3), atol=1e-15)
    assert np.allclose(f[errors.VEL, bias], h * np.eye(3), atol=1e-15)
    assert np.allclose(f[errors.POS, bias], r * h**2 / 2, atol=1e-15)
    assert np.allclose(f[errors.POS, errors.VEL], r * h, atol=1e-15)
    assert np.array_equal(f[current.N_ERROR:, current.N_ERROR:], np.eye(6))
    assert not f[current.N_ERROR:, :current.N_ERROR].any() and not g.any()
    # the measurement: a quaternion of 30 deg yaw, a water-relative velocity and a current
    q = np.array([np.cos(np.radians(15)), 0.0, 0.0, np.sin(np.radians(15))])
    s = np.zeros(current.N_FILTER)
    v_rel, w = np.array([80.0, 1.0, -2.0]), np.array([0.3, -0.2, 0.05])
    s[errors.VEL], s[cur] = v_rel, w
    z = current.measurement(q) @ s
    assert np.allclose(z[errors.VEL], r.T @ (r @ v_rel + w), atol=1e-12)


def test_the_filter_finds_a_constant_current_beside_a_body_acceleration_bias():
    """A linear vehicle (damped velocities and rates, the position from R v_rel + w) turning
    90 deg about a tilted axis, with a constant current w and a constant body-axis acceleration b, flown
    by the exact matrix exponential of the continuous system (scipy, not fly/lqr's) under
    random held inputs. The filter, fed the noise-free measured errors, recovers w to 1 mm/s
    however different b is: the turn separates a current (fixed in the water) from a bias
    (fixed in the body). (Along an axis that the body does not turn about the two are one.)"""
    rng = np.random.default_rng(5)
    n, nu, steps, h = errors.N_ERROR, 2, 300, 0.01
    b_in = rng.standard_normal((n, nu))
    w_true, b_true = np.array([0.25, -0.15, 0.04]), np.array([1.5, -0.8, 0.6])
    axis = np.array([0.0, 1.0, 1.0]) / np.sqrt(2)
    a_list, q_list, r_list = [], [], []
    for k in range(steps):
        r_k, q_k = _about(axis, np.radians(90) * k / steps)
        a = np.zeros((n, n))
        a[errors.VEL, errors.VEL] = -2.0 * np.eye(3)
        a[errors.RATE, errors.RATE] = -np.eye(3)
        a[errors.ATT, errors.RATE] = np.eye(3)
        a[errors.POS, errors.VEL] = r_k
        a_list.append(a)
        q_list.append(q_k)
        r_list.append(r_k)
    sc = Scenario()
    p0, q, r = current.noise_variances(sc.current_filter, sc.sensors, sc.initial_errors, 0.0)
    gains = current.filter_gains(np.array(a_list), np.tile(b_in, (steps, 1, 1)),
                                 np.array(q_list), np.full(steps, h), p0, q, r)
    estimate = current.CurrentEstimate(gains)
    x = np.zeros(n)  # the start as the prior says (Scenario's initial errors are zero)
    u = np.zeros(nu)
    for k in range(steps):
        z = x.copy()
        z[errors.VEL] += r_list[k].T @ w_true
        w_hat = estimate.update(k, z, u)
        u = 0.1 * rng.standard_normal(nu)  # held over the next sample
        big = np.zeros((n + nu + 6, n + nu + 6))  # (x, u, w, b)' = [A B E; 0]
        big[:n, :n], big[:n, n:n + nu] = a_list[k], b_in
        big[errors.POS, n + nu:n + nu + 3] = np.eye(3)
        big[errors.VEL, n + nu + 3:] = np.eye(3)
        x = (scipy.linalg.expm(big * h) @ np.concatenate([x, u, w_true, b_true]))[:n]
    assert np.allclose(w_hat, w_true, atol=1e-3), w_hat
    prior = np.sqrt(np.diag(p0)[current.CURRENT])
    assert np.all(gains.sigma[-1] < 0.1 * prior)


def test_the_filter_s_current_variance_grows_with_each_sample_s_own_length():
    """Without information from the sensors (R huge), the current's variance is its prior
    plus the random walk's rate times the time elapsed: over samples of 10, 2.5 and 10 ms
    (a plan's last sample is shorter than the controller's period) it grows by q h_k each."""
    n, nu, rw = errors.N_ERROR, 2, 0.05  # m/s per sqrt(s)
    sc = Scenario()
    p0, q, _ = current.noise_variances(sc.current_filter, sc.sensors, sc.initial_errors, rw)
    steps = np.array([0.01, 0.0025, 0.01, 0.01])
    gains = current.filter_gains(np.zeros((4, n, n)), np.zeros((4, n, nu)),
                                 np.tile([1.0, 0.0, 0.0, 0.0], (4, 1)), steps, p0,
                                 q, 1e16 * np.eye(n))
    prior = np.diag(p0)[current.CURRENT]
    elapsed = np.concatenate([[0.0], np.cumsum(steps[:-1])])
    np.testing.assert_allclose(gains.sigma**2, prior + rw**2 * elapsed[:, None], rtol=1e-9)


# ----------------------------------------------------------------------------- worlds
def test_draws_have_the_stated_distributions():
    rng = np.random.default_rng(0)
    normal = Normal(normal=2.0, three_sigma=0.3)
    x = np.array([draw(normal, rng) for _ in range(20000)])
    assert x.mean() == pytest.approx(2.0, abs=0.005) and x.std() == pytest.approx(0.1, rel=0.03)
    cut = Normal(normal=0.0, three_sigma=3.0, truncate=1.0)
    x = np.array([draw(cut, rng) for _ in range(5000)])
    assert np.abs(x).max() <= 1.0 and x.std() < 0.6  # the truncated normal's 0.54 sigma
    x = np.array([draw(Uniform(uniform=(1.0, 3.0)), rng) for _ in range(20000)])
    assert x.min() >= 1 and x.max() <= 3 and x.mean() == pytest.approx(2.0, abs=0.02)
    assert draw(1.5, rng) == 1.5


def test_a_run_s_world_depends_only_on_seed_and_run():
    sc = Scenario.model_validate({"parameters": {"mass_scale": {"normal": 1, "three_sigma": 0.1}},
                                  "current": {"speed": {"uniform": [0, 1]}},
                                  "initial_errors": {"position": 1.0}})
    a, b = sample(sc, 4, 17), sample(sc, 4, 17)
    assert a.parameters == b.parameters and np.array_equal(a.initial_error, b.initial_error)
    assert np.array_equal(a.current, b.current)
    assert sample(sc, 4, 18).parameters != a.parameters
    assert sample(sc, 5, 17).parameters != a.parameters


def test_fly_and_rerun_refuse_a_bad_output_name_before_any_work(plan_file, tmp_path,
                                                                  monkeypatch):
    """The result-file rule of every command (tests/cli/test_output_names.py): .h5, and a
    folder that exists unless it is the default outputs/."""
    from typer.testing import CliRunner

    from helpers.cli import forbid_solves
    from supercav_cli.cli import app

    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    for command in ("fly", "rerun"):
        res = CliRunner().invoke(app, [command, str(plan_file), "-o", "a/b.h5"])
        assert res.exit_code == 4 and "the folder a does not exist" in res.stderr, res.stderr
        res = CliRunner().invoke(app, [command, str(plan_file), "-o", "fly.json"])
        assert res.exit_code == 2 and "not an HDF5 file name" in res.stderr, res.stderr
    assert list(tmp_path.iterdir()) == []
