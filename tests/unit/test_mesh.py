"""Meshes and their ph refinement (Patterson, Hager & Rao 2015), numbers worked by hand."""

import math

import numpy as np
import pytest

from supercav_cli.problem.trajectory import Trajectory
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.schemes import SCHEMES


def test_geometric_mesh_steps_grow_by_the_ratio():
    mesh = Mesh.geometric(4, 2.0, 3)
    np.testing.assert_allclose(mesh.ds, np.array([1, 2, 4, 8]) / 15)
    assert list(mesh.degrees) == [3, 3, 3, 3]


def test_interval_below_tolerance_is_kept_and_nan_is_refined():
    mesh = Mesh.uniform(4, 3)
    assert mesh.refine([0.05, 0.01, 0.0, 0.09], 0.1, 3, 3) is mesh  # nothing to do
    refined = mesh.refine([0.05, np.nan, 0.0, 0.09], 0.1, 3, 3)
    assert refined.n == 5  # the NaN interval was split in two


def test_split_when_the_degree_may_not_grow():
    # e = 10 tol on degree 3: P = ceil(log(10) / log(3)) = 3 more points; 3 + 3 > max 3, so
    # the interval is split into max(ceil(6 / 3), 2) = 2 intervals of degree 3
    mesh = Mesh.uniform(2, 3)
    refined = mesh.refine([1.0, 0.01], 0.1, 3, 3)
    np.testing.assert_allclose(refined.nodes, [0.0, 0.25, 0.5, 1.0])
    assert list(refined.degrees) == [3, 3, 3]
    # e = 1000 tol: P = ceil(log(1000) / log(3)) = 7; split into ceil(10 / 3) = 4
    refined = mesh.refine([100.0, 0.01], 0.1, 3, 3)
    np.testing.assert_allclose(refined.nodes, [0.0, 0.125, 0.25, 0.375, 0.5, 1.0])


def test_degree_raised_when_allowed():
    # e = 5 tol on degree 3: P = ceil(log(5) / log(3)) = 2; 3 + 2 = 5 <= max 8: degree 5
    mesh = Mesh.uniform(3, 3)
    refined = mesh.refine([0.0, 0.5, 0.0], 0.1, 3, 8)
    np.testing.assert_allclose(refined.nodes, mesh.nodes)
    assert list(refined.degrees) == [3, 5, 3]
    assert math.ceil(math.log(5) / math.log(3)) == 2


def test_max_intervals_caps_the_refinement_worst_first():
    # interval 1 (e = 500 tol: P = 6, split in ceil(9 / 3) = 3) first, then interval 2
    # (e = 3 tol: P = 1, split in 2); the cap of 7 leaves no room for intervals 0 and 3
    mesh = Mesh.uniform(4, 3)
    refined = mesh.refine([0.2, 50.0, 0.3, 0.2], 0.1, 3, 3, max_intervals=7)
    np.testing.assert_allclose(refined.nodes, [0, 0.25, 1 / 3, 5 / 12, 0.5, 0.625, 0.75, 1])


def test_scheme_points_and_nodes():
    mesh = Mesh(np.array([0.0, 0.4, 1.0]), [2, 3])
    radau = SCHEMES["radau"](mesh)
    assert radau.n_points == 1 + 2 + 3
    np.testing.assert_allclose(radau.points[radau.node_points], mesh.nodes)
    np.testing.assert_allclose(radau.points[:3], [0.0, 0.4 / 3, 0.4])  # tau = 1/3, 1
    midpoint = SCHEMES["midpoint"](mesh)
    np.testing.assert_allclose(midpoint.points, mesh.nodes)


def test_trajectory_interpolates_each_interval_with_its_polynomial():
    mesh = Mesh(np.array([0.0, 0.5, 1.0]), [3, 3])
    scheme = SCHEMES["radau"](mesh)
    cubic = lambda s: 2 * s**3 - s + 0.5  # noqa: E731
    traj = Trajectory(2.0, scheme.points, cubic(scheme.points)[:, None], "linear",
                      mesh.nodes, np.zeros((3, 1)), mesh.nodes)
    s_new = np.linspace(0, 1, 17)
    np.testing.assert_allclose(traj.states_at(s_new)[:, 0], cubic(s_new), atol=1e-13)


def test_states_at_is_each_intervals_lagrange_product_exactly():
    """The batched interpolation gives, bit for bit, what each interval's own Lagrange matrix
    times its states gives (mixed degrees, points outside [0, 1], nodes, any order)."""
    from supercav_cli.problem.trajectory import lagrange_matrix, lagrange_rows

    rng = np.random.default_rng(7)
    mesh = Mesh(np.array([0.0, 0.1, 0.35, 0.5, 0.8, 1.0]), [1, 3, 5, 3, 2])
    scheme = SCHEMES["radau"](mesh)
    traj = Trajectory(2.0, scheme.points, rng.normal(size=(scheme.n_points, 4)), "linear",
                      mesh.nodes, np.zeros((6, 1)), mesh.nodes)
    s_new = np.concatenate([rng.uniform(-0.1, 1.1, 50), mesh.nodes, scheme.points[::-1]])
    got = traj.states_at(s_new)
    k_of = np.clip(np.searchsorted(mesh.nodes, s_new, side="right") - 1, 0, mesh.n - 1)
    slices = traj.interval_slices()
    for k in range(mesh.n):
        rows = np.nonzero(k_of == k)[0]
        idx = slices[k]
        want = lagrange_matrix(traj.s[idx], s_new[rows]) @ traj.states[idx]
        assert np.array_equal(got[rows], want)
    x = np.array([0.0, 0.2, 0.7, 1.0])
    assert np.array_equal(lagrange_rows(np.tile(x, (9, 1)), s_new[:9]),
                          lagrange_matrix(x, s_new[:9]))
    assert traj.states_at([]).shape == (0, 4)


@pytest.mark.parametrize("layout, expected", [("constant", [1.0, 1.0, 2.0, 3.0]),
                                              ("linear", [1.0, 1.5, 2.0, 3.0])])
def test_controls_act_as_their_layout_says(layout, expected):
    traj = Trajectory(1.0, np.array([0.0, 1.0]), np.zeros((2, 1)), layout,
                      np.array([0.0, 0.5, 1.0]), np.array([[1.0], [2.0], [3.0]]))
    np.testing.assert_allclose(traj.controls_at([0.0, 0.25, 0.5, 1.0])[:, 0], expected)
