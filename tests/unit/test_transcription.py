"""The transcription's bookkeeping (solve/transcription.py): how T, the states and the controls
sit in the decision vector, and how a solution is read back as a trajectory. Checked against
numbers made up here (polynomials in time, a scaled T), on the planar Radau dive, whose frozen
lateral states are eliminated from the unknowns."""

import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.config.schema import QuantityBound
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.transcription import TranscribedProblem
from helpers.scopes import shared

TIME_SCALE = 2.5  # s: the scaled unknown of T is T / 2.5


@pytest.fixture(scope=shared("module"))
def dive(model, trim85):
    mcfg, source = api.load_maneuver("dive")
    return api.build_maneuver(model, trim85, mcfg, source)


def problem(dive, controls, degree=3, scheme="radau"):
    return TranscribedProblem(dive.ocp, Mesh(np.array([0.0, 0.2, 0.45, 0.7, 1.0]), degree),
                              scheme, controls, time_scale=TIME_SCALE)


def made_up(tp, seed=3):
    """States: a cubic in s per state (frozen ones at their fixed value); controls: random."""
    rng = np.random.default_rng(seed)
    ocp = tp.ocp
    s = np.asarray(tp.points, float)
    coef = rng.normal(size=(ocp.n_states, 4))
    states = np.array([np.polyval(c, s) for c in coef]) * (1 + np.abs(ocp.state_scale))[:, None]
    states[tp.frozen] = np.asarray(ocp.initial_lower, float)[tp.frozen, None]
    controls = rng.normal(size=(ocp.n_controls, tp.layout.n_values)) * ocp.control_scale[:, None]
    return 2.7, states, controls


@pytest.mark.parametrize("layout", ["linear", "constant"])
def test_pack_and_unpack_are_inverse_with_scales_and_frozen_states(dive, layout):
    tp = problem(dive, layout)
    assert tp.eliminated and tp.frozen  # the planar dive: lateral states are parameters
    t_final, states, controls = made_up(tp)
    x = tp.pack(t_final, states, controls)
    assert x.shape == (tp.layout.size,)
    # T is stored scaled, once per interval (time copies), at the front
    np.testing.assert_allclose(x[:tp.layout.n_time], t_final / TIME_SCALE, rtol=1e-15)
    t2, y2, u2 = tp.unpack(x)
    assert t2 == pytest.approx(t_final, rel=1e-15)
    np.testing.assert_allclose(y2, states.T, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(u2, controls.T, rtol=1e-14, atol=1e-14)
    assert y2.shape == (tp.layout.n_points, tp.ocp.n_states)
    assert u2.shape == (tp.layout.n_values, tp.ocp.n_controls)
    # the final time is the last interval's copy (the one whose interval ends at T)
    x[tp.layout.n_time - 1] = 3.0 / TIME_SCALE
    assert tp.unpack(x)[0] == pytest.approx(3.0, rel=1e-15)


def test_unpack_reads_physical_units(dive):
    tp = problem(dive, "linear")
    x = np.ones(tp.layout.size)
    t_final, y, u = tp.unpack(x)
    assert t_final == TIME_SCALE
    local = [i for i in range(tp.ocp.n_states) if i not in tp.frozen]
    np.testing.assert_allclose(y[:, local], np.tile(tp.ocp.state_scale[local], (len(y), 1)))
    np.testing.assert_allclose(y[:, tp.frozen], np.tile(
        np.asarray(tp.ocp.initial_lower, float)[tp.frozen], (len(y), 1)))
    np.testing.assert_allclose(u, np.tile(tp.ocp.control_scale, (len(u), 1)))


def test_trajectory_keeps_the_scheme_polynomials_and_control_layout(dive):
    tp = problem(dive, "linear")
    t_final, states, controls = made_up(tp)
    traj = tp.trajectory(t_final, states.T, controls.T)
    np.testing.assert_array_equal(traj.nodes, tp.nodes)
    assert traj.control_layout == "linear"
    # between the points: the interval's cubic, which reproduces the made-up cubics exactly
    s_new = np.array([0.05, 0.33, 0.6, 0.91])
    local = [i for i in range(tp.ocp.n_states) if i not in tp.frozen]
    rng = np.random.default_rng(3)
    coef = rng.normal(size=(tp.ocp.n_states, 4))
    exact = np.array([np.polyval(c, s_new) for c in coef]).T * (1 + np.abs(tp.ocp.state_scale))
    np.testing.assert_allclose(traj.states_at(s_new)[:, local], exact[:, local], rtol=1e-10,
                               atol=1e-10)
    # linear controls between the nodes
    expected = np.array([np.interp(s_new, tp.nodes, c) for c in controls])
    np.testing.assert_allclose(traj.controls_at(s_new), expected.T, rtol=1e-14)
    np.testing.assert_allclose(traj.control_s, np.asarray(tp.control_knots, float))


def test_one_step_schemes_act_with_the_interval_starting_at_a_node(dive):
    """Midpoint/trapezoidal: node k sees the control of interval k, the last node the last
    interval's (a node is where an interval starts; Radau's end node is its last stage)."""
    tp = problem(dive, "constant", 1, "midpoint")
    controls = np.arange(tp.ocp.n_controls * tp.mesh.n, dtype=float).reshape(
        tp.ocp.n_controls, tp.mesh.n)
    at = tp.controls_at_points(controls.T)
    k = np.minimum(np.arange(tp.mesh.n + 1), tp.mesh.n - 1)
    np.testing.assert_array_equal(at, controls.T[k])


@pytest.mark.parametrize("layout", ["linear", "constant"])
def test_controls_at_points_and_the_first_guess_sample_the_layout(dive, layout):
    tp = problem(dive, layout)
    t_final, states, controls = made_up(tp)
    at_points = tp.controls_at_points(controls.T)
    s = np.asarray(tp.points, float)
    if layout == "linear":
        expected = np.array([np.interp(s, tp.nodes, c) for c in controls]).T
    else:  # the value of the interval that holds the point (its end node: the interval's)
        k = np.clip(np.searchsorted(tp.nodes, s, side="left") - 1, 0, tp.mesh.n - 1)
        expected = controls.T[k]
    np.testing.assert_allclose(at_points, expected, rtol=1e-14, atol=1e-14)
    # a first guess from a trajectory whose controls are linear in time: linear controls are
    # sampled at the nodes, constant ones at the middle of each interval
    linear = problem(dive, "linear")  # the same points: the same mesh and degree
    u_lin = np.array([np.linspace(1.0, 2.0, linear.layout.n_values) * (i + 1)
                      for i in range(tp.ocp.n_controls)])
    source = linear.trajectory(t_final, states.T, u_lin.T)
    t_guess, y_guess, u_guess = tp.guess_from(source)
    assert t_guess == t_final
    at = tp.nodes if layout == "linear" else 0.5 * (tp.nodes[:-1] + tp.nodes[1:])
    np.testing.assert_allclose(u_guess, np.array([np.interp(at, linear.nodes, c)
                                                  for c in u_lin]).T, rtol=1e-14)
    np.testing.assert_allclose(y_guess, source.states_at(tp.points), rtol=1e-14)


INTEGRALS = {"integrals": (QuantityBound(quantity="thrust", max=6e4),
                           QuantityBound(quantity="depth", max=1e3))}


@pytest.fixture(scope=shared("module"))
def dive_integrals(model, trim85):
    mcfg, source = api.load_maneuver("dive")
    return api.build_maneuver(model, trim85, mcfg.model_copy(update=INTEGRALS), source)


@pytest.mark.parametrize("scheme,degree,layout", [("midpoint", 1, "constant"),
                                                  ("trapezoidal", 1, "constant"),
                                                  ("radau", 3, "linear"),
                                                  ("radau", 3, "constant")])
def test_integral_rows_are_the_quadrature_of_the_plan(dive_integrals, scheme, degree, layout):
    """The integral constraints' rows against the integrals done here: int thrust dt of the
    piecewise-linear or -constant thrust (exact in every scheme), int depth dt of cubic states
    (Radau degree 3 is exact up to degree 4; the one-step rules take h (z_k + z_k+1) / 2)."""
    import casadi as ca

    tp = problem(dive_integrals, layout, degree, scheme)
    t_final, states, controls = made_up(tp)
    g = ca.Function("g", [tp.nlp["x"], tp.nlp["p"]], [tp.nlp["g"]])
    val = np.array(g(tp.pack(t_final, states, controls), tp.params()).full()).ravel()
    rows = tp.group_slices()
    names = [c.name for c in tp.ocp.integrals]
    assert len(names) == 2 and all(rows[n].stop - rows[n].start == 1 for n in names)
    _, _, lbg, ubg = tp.bounds()
    thrust = controls[tp.ocp.control_names.index("thrust")]
    nodes, h = tp.nodes, np.diff(tp.nodes) * t_final
    if layout == "linear":
        exact_thrust = np.sum(h * 0.5 * (thrust[:-1] + thrust[1:]))
    else:
        exact_thrust = np.sum(h * thrust)
    z = tp.ocp.state_names.index("z")
    if scheme == "radau":
        rng = np.random.default_rng(3)
        coef = rng.normal(size=(tp.ocp.n_states, 4))[z] * (1 + abs(tp.ocp.state_scale[z]))
        antiderivative = np.polyint(coef)
        exact_depth = -t_final * (np.polyval(antiderivative, 1.0) - np.polyval(antiderivative, 0))
    else:
        zn = states[z][np.searchsorted(tp.points, nodes)]
        exact_depth = -np.sum(h * 0.5 * (zn[:-1] + zn[1:]))
    thrust_row, depth_row = (rows[n].start for n in names)
    assert val[thrust_row] == pytest.approx(exact_thrust, rel=1e-12)
    assert val[depth_row] == pytest.approx(exact_depth, rel=1e-10)
    assert ubg[thrust_row] == 6e4 and ubg[depth_row] == 1e3 and lbg[thrust_row] == -np.inf


def test_constraint_groups_tile_the_rows(dive_integrals):
    tp = problem(dive_integrals, "linear")
    rows = tp.group_slices()
    starts = sorted((s.start, s.stop) for s in rows.values())
    assert starts[0][0] == 0 and starts[-1][1] == tp.nlp["g"].numel()
    assert all(a[1] == b[0] for a, b in zip(starts, starts[1:]))  # contiguous, no overlap
    with pytest.raises(KeyError, match="no_such_row"):
        tp._constraint("no_such_row")


@pytest.mark.parametrize("scheme,degree,layout,eliminate", [
    ("midpoint", 1, "constant", False), ("midpoint", 1, "constant", True),
    ("trapezoidal", 1, "constant", True), ("radau", 3, "linear", True)])
def test_defect_rows_are_the_scheme_written_out(dive, model, scheme, degree, layout,
                                                eliminate):
    """The dynamics rows at made-up values against the rule written here with the model's
    derivative: midpoint y_k+1 - y_k - h z((y_k + y_k+1) / 2, u_k), trapezoidal
    y_k+1 - y_k - h (z(y_k, u_k) + z(y_k+1, u_k)) / 2, each row divided by its state's scale;
    the frozen (lateral) states have no rows whether they are unknowns or parameters."""
    import casadi as ca

    tp = TranscribedProblem(dive.ocp, Mesh(np.array([0.0, 0.2, 0.45, 0.7, 1.0]), degree),
                            scheme, layout, time_scale=TIME_SCALE, eliminate_frozen=eliminate)
    assert tp.eliminated == eliminate
    t_final, states, controls = made_up(tp)
    states = 0.05 * states + dive.ocp.initial_lower[:, None]  # near trim: a finite derivative
    g = ca.Function("g", [tp.nlp["x"], tp.nlp["p"]], [tp.nlp["g"]])
    val = np.array(g(tp.pack(t_final, states, controls), tp.params()).full()).ravel()
    rows = val[tp.group_slices()["dynamics"]]
    active = [i for i in range(tp.ocp.n_states) if i not in tp.frozen]
    scale = tp.ocp.state_scale[active]
    times, which = tp.row_info["dynamics"]
    f = lambda y, u: np.array(model.dynamics(y, u).full()).ravel()  # noqa: E731
    if scheme == "radau":
        # Radau IIA, 3 stages: c = (4 -+ sqrt 6) / 10, 1; the interval's polynomial through
        # (0, c) differentiated at c (Lagrange basis written out here), linear controls
        assert len(rows) == 3 * tp.mesh.n * len(active)
        np.testing.assert_array_equal(which, np.tile(active, 3 * tp.mesh.n))
        tau = np.array([0.0, (4 - 6**0.5) / 10, (4 + 6**0.5) / 10, 1.0])
        d = np.zeros((3, 4))
        for j in range(4):
            others = np.delete(tau, j)
            basis = np.poly(others) / np.prod(tau[j] - others)
            d[:, j] = np.polyval(np.polyder(basis), tau[1:])
        expected = []
        for k in range(tp.mesh.n):
            y = states[:, 3 * k:3 * k + 4]
            h = t_final * tp.ds[k]
            for i in range(3):
                u = controls[:, k] + tau[i + 1] * (controls[:, k + 1] - controls[:, k])
                expected.append(((y @ d[i] - h * f(y[:, i + 1], u))[active]) / scale)
        np.testing.assert_allclose(rows, np.concatenate(expected), rtol=1e-9, atol=1e-9)
        assert set(np.round(times, 12)) == set(np.round(tp.points[1:], 12))
        return
    expected = []
    for k in range(tp.mesh.n):
        ya, yb, u, h = states[:, k], states[:, k + 1], controls[:, k], t_final * tp.ds[k]
        slope = f(0.5 * (ya + yb), u) if scheme == "midpoint" else 0.5 * (f(ya, u) + f(yb, u))
        expected.append(((yb - ya - h * slope)[active]) / scale)
    np.testing.assert_allclose(rows, np.concatenate(expected), rtol=1e-9, atol=1e-9)
    mids = 0.5 * (tp.nodes[:-1] + tp.nodes[1:])
    np.testing.assert_allclose(times, np.repeat(mids, len(active)))
    np.testing.assert_array_equal(which, np.tile(active, tp.mesh.n))


@pytest.mark.parametrize("layout,eliminate", [("linear", True), ("constant", False)])
def test_variable_bounds_are_the_problem_s(dive, layout, eliminate):
    """lbx/ubx read back: the start point is the initial state, frozen states keep their
    initial value at every point, the end point meets the terminal bounds, T its range, the
    controls their limits; continuous actuators start at the value held before t = 0."""
    ocp = dive.ocp
    tp = TranscribedProblem(ocp, Mesh.uniform(5, 3 if layout == "linear" else 1),
                            "radau" if layout == "linear" else "midpoint", layout,
                            time_scale=TIME_SCALE, eliminate_frozen=eliminate)
    lbx, ubx, lbg, ubg = tp.bounds()
    (t_lo, ylo, ulo), (t_hi, yhi, uhi) = tp.unpack(lbx), tp.unpack(ubx)
    assert (t_lo, t_hi) == pytest.approx(tuple(ocp.final_time), rel=1e-15)
    np.testing.assert_allclose(ylo[0], np.maximum(ocp.state_lower, ocp.initial_lower))
    np.testing.assert_allclose(yhi[0], np.minimum(ocp.state_upper, ocp.initial_upper))
    moving = [i for i in range(ocp.n_states) if i not in tp.frozen]
    np.testing.assert_allclose(ylo[-1][moving], np.maximum(ocp.state_lower,
                                                           ocp.terminal_lower)[moving])
    np.testing.assert_allclose(yhi[-1][moving], np.minimum(ocp.state_upper,
                                                           ocp.terminal_upper)[moving])
    inner = slice(1, -1)
    np.testing.assert_allclose(ylo[inner][:, moving], np.tile(ocp.state_lower[moving],
                                                              (len(ylo) - 2, 1)))
    for i in tp.frozen:  # at every point, also where they are unknowns
        np.testing.assert_allclose(ylo[:, i], ocp.initial_lower[i])
        np.testing.assert_allclose(yhi[:, i], ocp.initial_upper[i])
    body = slice(1, -1)
    np.testing.assert_allclose(ulo[body], np.tile(ocp.control_lower, (len(ulo) - 2, 1)))
    np.testing.assert_allclose(uhi[body], np.tile(ocp.control_upper, (len(uhi) - 2, 1)))
    if layout == "linear":
        np.testing.assert_allclose(ulo[0], np.clip(ocp.control_before, ocp.control_lower,
                                                   ocp.control_upper))
        np.testing.assert_allclose(uhi[0], ulo[0])
    else:  # the held value only enters the rate rows
        np.testing.assert_allclose(ulo[0], ocp.control_lower)
        np.testing.assert_allclose(uhi[0], ocp.control_upper)
    rows = tp.group_slices()
    for con in ocp.path:  # path rows: the constraint's own bounds at every point
        sl = rows[con.name]
        reps = (sl.stop - sl.start) // np.size(con.lower)
        np.testing.assert_array_equal(lbg[sl], np.tile(con.lower, reps))
        np.testing.assert_array_equal(ubg[sl], np.tile(con.upper, reps))
    assert ocp.path and all(np.all(lbg[rows[n]] == 0) and np.all(ubg[rows[n]] == 0)
                            for n in tp.defect_groups)


def test_a_held_control_outside_the_limits_starts_at_the_nearest_limit(dive):
    """Continuous actuators start where they were held, clipped to the maneuver's limits (a
    maneuver file may tighten a limit below the trim value)."""
    import dataclasses

    ocp = dive.ocp
    held = ocp.control_lower - 1.0
    held[0] = ocp.control_upper[0] + 5.0  # thrust above its upper limit
    tp = TranscribedProblem(dataclasses.replace(ocp, control_before=held), Mesh.uniform(4, 3),
                            "radau", "linear", time_scale=TIME_SCALE)
    lbx, ubx, _, _ = tp.bounds()
    first_lo, first_hi = tp.unpack(lbx)[2][0], tp.unpack(ubx)[2][0]
    expected = np.concatenate([[ocp.control_upper[0]], ocp.control_lower[1:]])
    np.testing.assert_array_equal(first_lo, expected)
    np.testing.assert_array_equal(first_hi, expected)


def test_integral_rows_on_a_mesh_of_mixed_degrees(dive_integrals):
    """Intervals are grouped by degree (one block per group); a group of one interval (the
    degree-2 one here) integrates with its own points too."""
    import casadi as ca

    tp = TranscribedProblem(dive_integrals.ocp, Mesh(np.array([0.0, 0.3, 0.5, 0.8, 1.0]),
                                                     [3, 3, 2, 3]),
                            "radau", "linear", time_scale=TIME_SCALE)
    t_final, states, controls = made_up(tp)
    g = ca.Function("g", [tp.nlp["x"], tp.nlp["p"]], [tp.nlp["g"]])
    val = np.array(g(tp.pack(t_final, states, controls), tp.params()).full()).ravel()
    thrust = controls[tp.ocp.control_names.index("thrust")]
    h = np.diff(tp.nodes) * t_final
    row = tp.group_slices()[tp.ocp.integrals[0].name].start
    assert val[row] == pytest.approx(np.sum(h * 0.5 * (thrust[:-1] + thrust[1:])), rel=1e-12)


# ---------------------------------------------------------------- survivors of the mutation run
def test_each_interval_reads_its_own_copy_of_T(dive):
    """With one T per interval (linked by rows T_k+1 - T_k = 0), interval k's defects depend on
    copy k only; giving the copies distinct values shows up in the link rows exactly."""
    tp = problem(dive, "linear")
    lay = tp.layout
    assert lay.n_time == tp.mesh.n
    t_final, states, controls = made_up(tp)
    x = tp.pack(t_final, states, controls)
    copies = np.array([2.0, 2.4, 2.9, 3.1]) / TIME_SCALE
    x[:lay.n_time] = copies
    g = np.array(tp.functions["g"](x, tp.params()).full()).ravel()
    np.testing.assert_allclose(g[tp.group_slices()["time_link"]], np.diff(copies), rtol=1e-14)
    jac = tp.functions["jac_g"](x, tp.params())[1].sparse()
    rows = tp.group_slices()["dynamics"]
    per_interval = (rows.stop - rows.start) // tp.mesh.n
    for k in range(tp.mesh.n):
        block = jac[rows.start + k * per_interval:rows.start + (k + 1) * per_interval,
                    :lay.n_time].toarray()
        reads = np.nonzero(np.abs(block).sum(axis=0))[0]
        assert list(reads) == [k], (k, reads)
    # one shared T when asked
    single = TranscribedProblem(dive.ocp, tp.mesh, "radau", "linear", time_scale=TIME_SCALE,
                                time_copies=False)
    assert single.layout.n_time == 1 and "time_link" not in single.group_slices()


def test_the_cost_weights_are_parameters_read_at_every_solve(dive):
    """J = w_T T^2 + w_R (rate integral): the weights sit after the problem's parameters, so
    a new alpha changes the objective without rebuilding."""
    tp = problem(dive, "linear")
    x = tp.pack(*made_up(tp))
    p = tp.params()
    n = tp.n_user_params
    assert p[n] == dive.ocp.time_weight and p[n + 1] == dive.ocp.rate_weight
    t2, rates = (float(v) for v in tp.cost_terms(x, p)[:2])
    assert t2 == pytest.approx(2.7**2, rel=1e-12)
    for w_t, w_r in ((1.0, 0.01), (3.0, 0.0), (0.5, 7.0)):
        q = p.copy()
        q[n], q[n + 1] = w_t, w_r
        f = float(tp.functions["f"](x, q))
        assert f == pytest.approx(w_t * t2 + w_r * rates, rel=1e-12)


def test_a_plain_array_of_nodes_is_a_degree_one_mesh_and_midpoint_is_the_default(dive):
    nodes = np.array([0.0, 0.3, 0.6, 1.0])
    tp = TranscribedProblem(dive.ocp, nodes)
    assert tp.scheme_name == "midpoint" and type(tp.scheme).__name__ == "Midpoint"
    np.testing.assert_array_equal(tp.mesh.nodes, nodes)
    np.testing.assert_array_equal(tp.mesh.degrees, 1)
    assert tp.layout.n_points == len(nodes)


def test_a_held_control_has_no_rate_rows_and_no_rate_cost(dive, model, trim85):
    """fixed_controls: the thrust held at 16 kN has no rate rows, and its (huge) change from
    the trim value before t = 0 does not enter the rate cost."""
    mcfg, source = api.load_maneuver("dive")
    held = mcfg.model_copy(update={"fixed_controls": {"thrust": 16000.0}})
    man = api.build_maneuver(model, trim85, held, source)
    tp = TranscribedProblem(man.ocp, Mesh(np.array([0.0, 0.5, 1.0]), 3), "radau", "linear",
                            time_scale=TIME_SCALE)
    i = model.control_index("thrust")
    assert i not in tp.rated
    rows = tp.row_info["rate_upper"][1]
    assert i not in set(rows)
    t_final, states, controls = made_up(tp)
    controls[i] = 16000.0
    x = tp.pack(t_final, states, controls)
    base = float(tp.cost_terms(x, tp.params())[1])
    controls[i] = 33000.0  # a held value changed everywhere: still no rate cost from it
    x2 = tp.pack(t_final, states, controls)
    assert float(tp.cost_terms(x2, tp.params())[1]) == pytest.approx(base, rel=1e-12)


def test_a_delayed_cavity_transcribed_without_its_memory_is_the_quasi_steady_problem(
        dive, delayed_model, trim85):
    """``memory=False`` (the quasi-steady start of a delayed solve, api.FamilySolver): no
    link unknowns or rows, and the same rows, row for row, as the paper's model gives at a
    made-up point (the delayed model's own dynamics are the quasi-steady ones)."""
    mcfg, source = api.load_maneuver("dive")
    delayed = api.build_maneuver(delayed_model, trim85, mcfg, source).ocp
    assert delayed.memory is not None
    mesh = Mesh(np.array([0.0, 0.2, 0.45, 0.7, 1.0]), 3)
    with_memory = TranscribedProblem(delayed, mesh, "radau", "linear", time_scale=TIME_SCALE)
    without = TranscribedProblem(delayed, mesh, "radau", "linear", time_scale=TIME_SCALE,
                                 memory=False)
    paper = problem(dive, "linear")
    assert with_memory.layout.n_links == 14 and without.layout.n_links == 0
    assert without.memory_map is None
    assert not any(name.startswith("memory_") for name in without.group_slices())
    t_final, states, controls = made_up(paper)
    x = paper.pack(t_final, states, controls)
    assert np.array_equal(without.pack(t_final, states, controls), x)
    g_paper = np.array(paper.functions["g"](x, paper.params()).full()).ravel()
    g_without = np.array(without.functions["g"](x, without.params()).full()).ravel()
    np.testing.assert_allclose(g_without, g_paper, rtol=1e-13, atol=1e-13)
