"""Unit checks of the fly package against independent computations: the Wilson interval
against hand numbers, the matrix exponential and the discrete Riccati gains against scipy,
the error map and its inverse, the exact Jacobians against finite differences, the sampled
worlds' distributions and their independence of everything but (seed, run)."""

import casadi as ca
import numpy as np
import pytest
import scipy.linalg

from supercav_cli.config.scenario import Normal, Scenario, Uniform
from supercav_cli.fly import errors, lqr
from supercav_cli.fly.flight import error_of, rotation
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
        assert np.allclose(error_of(y_, ref), dx, atol=1e-12)  # the numeric copy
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
