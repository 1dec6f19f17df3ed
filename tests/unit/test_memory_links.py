"""The delayed cavity's past, in the transcription's links (solve/memory.py) and in the
evaluation after a solve (model/memory.py), against values computed here: on a trajectory whose cavitator quantities are cubics in time (no rotation, so the
cavitator's inertial position is the CG's plus the lever arm and its velocity the body
velocity), the Radau interpolant is exact, so the link rows vanish exactly when every memory
unknown holds the cavitator's position, velocity and sigma at t - L_k / |v_N(t)| worked out
from the cubics, and before t = 0 the trim flight moved back along its velocity; the homotopy's
blend 0 is the quasi-steady problem; a map of the queries fits when its queries stay near their intervals;
the memory inputs of a history and a solved plan as a history are the same numbers."""

import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.model.memory import memory_inputs, trajectory_history
from supercav_cli.model.states import STATE
from supercav_cli.model.vehicle import MEMORY
from supercav_cli.solve.memory import HISTORY, MAP_SLACK, MEMORY_PREFIX, link_map, map_fits
from supercav_cli.solve.mesh import Mesh
from supercav_cli.solve.transcription import TranscribedProblem
from helpers.scopes import shared

T_FINAL = 0.6  # s: the first interval (0.12 s) holds queries before t = 0 (ages ~45 ms)
TIME_SCALE = 2.5  # s: the NLP's unknown of T is T / 2.5
NODES = np.array([0.0, 0.2, 0.45, 0.7, 1.0])
SIGMA = 0.02  # the default model's fixed cavitation number
# cubics in physical time t: the CG position (x, z) and the body velocity (u, w)
X = np.poly1d([-1.0, 2.0, 85.0, 3.0])
Z = np.poly1d([-0.3, 0.5, 0.0, 0.0])
U = np.poly1d([1.5, -3.0, 4.0, 85.0])
W = np.poly1d([0.7, 0.0, 0.2, 1.0])
N_CONTROLS = 5  # thrust, cavitator, elevator, rudder_2, rudder_4 (the default model)
M_SCALE = np.array(MEMORY.scales)
R_N, V_N = MEMORY.slices("r_N", "v_N")  # in the memory quantities


@pytest.fixture(scope=shared("module"))
def delayed_dive(delayed_model, trim85):
    mcfg, source = api.load_maneuver("dive")
    return api.build_maneuver(delayed_model, trim85, mcfg, source).ocp


def trajectory(points):
    """(N, ny) states at normalized points: level attitude, no rotation, the cubics above;
    the lateral states zero."""
    t = T_FINAL * np.asarray(points, float)
    y = np.zeros((len(t), len(STATE)))
    y[:, STATE.index("x")], y[:, STATE.index("z")] = X(t), Z(t)
    y[:, STATE.index("u")], y[:, STATE.index("w")] = U(t), W(t)
    y[:, STATE.index("q0")] = 1.0
    return y


def cavitator_at(t, x_n):
    """(r_N, v_N, sigma) of the cavitator (x_n ahead of the CG) at times t >= 0."""
    t = np.asarray(t, float)
    return np.column_stack([X(t) + x_n, 0 * t, Z(t), U(t), 0 * t, W(t), np.full(len(t), SIGMA)])


def expected_links(model, points):
    """(N, 14) the memory quantities each point's sections remember, from the cubics: the
    fins' and the transom's sections formed L_k / |v_N(t)| ago (L_k: the configured distances
    aft of the cavitator); before 0 the start's quantities with r_N moved back by v_N."""
    t = T_FINAL * np.asarray(points, float)
    x_n = model.geometry.r_cavitator[0]
    lengths = (x_n - model.fins[0].root[0], x_n - model.geometry.r_transom[0])
    speed = np.hypot(U(t), W(t))
    start = cavitator_at([0.0], x_n)[0]
    parts = []
    for length in lengths:
        t_q = t - length / speed
        m = cavitator_at(np.maximum(t_q, 0.0), x_n)
        before = t_q < 0
        m[before] = start
        m[before, R_N] += t_q[before, None] * start[V_N]
        parts.append(m)
    return np.hstack(parts), t - lengths[1] / speed


def problem(ocp, states, memory=True):
    mesh = Mesh(NODES, 3)
    tp0 = TranscribedProblem(ocp, mesh, "radau", "linear", time_scale=TIME_SCALE,
                             memory=memory)
    if not memory:
        return tp0
    mapping = link_map(ocp.memory, tp0.scheme, T_FINAL, states, NODES)
    return TranscribedProblem(ocp, mesh, "radau", "linear", time_scale=TIME_SCALE,
                              memory_map=mapping)


def controls_for(tp):
    return np.tile(np.asarray(tp.ocp.control_lower + tp.ocp.control_upper, float)[:, None] / 2,
                   (1, tp.layout.n_values))


def link_rows(tp, x, p=None):
    g = np.array(tp.functions["g"](x, tp.params() if p is None else p).full()).ravel()
    return {name: g[rows] for name, rows in tp.group_slices().items()
            if name.startswith(MEMORY_PREFIX)}


def test_link_rows_vanish_at_the_delayed_values_worked_out_by_hand(delayed_dive, delayed_model):
    probe = problem(delayed_dive, None, memory=False)
    states = trajectory(probe.points)
    tp = problem(delayed_dive, states)
    assert tp.layout.n_links == 14
    expected, t_transom = expected_links(delayed_model, tp.points)
    assert np.any(t_transom < 0) and np.any(t_transom > 0)  # both kinds of rows are checked
    assert set(link_rows(tp, tp.pack(T_FINAL, states.T, controls_for(tp)))) == {
        f"{MEMORY_PREFIX}s{k}_{kind}" for k in (0, 1) for kind in ("h", "d3")}
    w_scaled = (expected / np.tile(M_SCALE, 2)).ravel()
    x = tp.pack(T_FINAL, states.T, controls_for(tp), links=w_scaled)
    for name, rows in link_rows(tp, x).items():
        np.testing.assert_allclose(rows, 0.0, atol=1e-10, err_msg=name)
    # the rows' times (for the diagnostics): each point's own, 7 rows per point and station
    for name, (times, states_of_rows) in tp.row_info.items():
        if name.startswith(MEMORY_PREFIX):
            assert set(np.round(times, 12)) <= set(np.round(tp.points, 12))
            assert len(times) % 7 == 0 and np.all(states_of_rows == -1)
            assert np.all(times.reshape(-1, len(MEMORY)) == times.reshape(-1, len(MEMORY))[:, :1])
    assert sum(len(t) for n, (t, _) in tp.row_info.items() if n.startswith(MEMORY_PREFIX)) == \
        14 * len(tp.points)
    # pack's own links (the default) are those values
    np.testing.assert_allclose(tp.pack(T_FINAL, states.T, controls_for(tp)), x, atol=1e-10)
    # one unknown moved by 0.01 (scaled) moves its own row by 0.01 and no other
    point, k, q = int(np.argmax(t_transom > 0.2)), 1, 0  # the transom's x, source interval
    moved = x.copy()
    moved[tp.layout.w(point)[7 * k + q]] += 0.01
    before, after = link_rows(tp, x), link_rows(tp, moved)
    changes = {n: after[n] - before[n] for n in before}
    assert sum(int(np.count_nonzero(np.abs(c) > 1e-12)) for c in changes.values()) == 1
    assert max(float(np.max(np.abs(c))) for c in changes.values()) == pytest.approx(0.01,
                                                                                    rel=1e-9)


def test_the_quasi_steady_past_misses_the_delayed_values_by_the_motion_since(delayed_dive,
                                                                             delayed_model):
    """Unknowns holding the cavitator's present quantities instead of the past ones leave the
    link rows at the motion over the delay: about v_N a / 100 in the position rows."""
    probe = problem(delayed_dive, None, memory=False)
    states = trajectory(probe.points)
    tp = problem(delayed_dive, states)
    t = T_FINAL * np.asarray(tp.points, float)
    now = cavitator_at(t, delayed_model.geometry.r_cavitator[0])
    x = tp.pack(T_FINAL, states.T, controls_for(tp),
                links=(np.hstack([now, now]) / np.tile(M_SCALE, 2)).ravel())
    transom = np.concatenate([r for n, r in link_rows(tp, x).items() if "_s1_" in n])
    x_rows = np.abs(transom.reshape(-1, len(MEMORY))[:, MEMORY.index("x_N")])
    delay = (delayed_model.geometry.r_cavitator[0] - delayed_model.geometry.r_transom[0]) / 85.0
    assert x_rows.min() > 0.8 * 85.0 * delay / 100 and x_rows.max() < 1.2 * 88.0 * delay / 100


def test_blend_zero_is_the_quasi_steady_problem_whatever_the_links(delayed_dive,
                                                                   delayed_model):
    """The homotopy's start (Memory.blend = 0): the dynamics see the straight-flight past of
    the present state, for which the delayed cavity is the quasi-steady one, so the defects
    are the quasi-steady problem's for any memory unknowns; at blend 1 they are not."""
    probe = problem(delayed_dive, None, memory=False)
    states = trajectory(probe.points)
    tp = problem(delayed_dive, states)
    rng = np.random.default_rng(5)
    x = tp.pack(T_FINAL, states.T, controls_for(tp))
    x[tp.layout.link_start:] *= 1 + 0.05 * rng.normal(size=x.size - tp.layout.link_start)
    p = tp.params()
    assert tp.blend_index is not None and p[tp.blend_index] == 1.0
    p0 = p.copy()
    p0[tp.blend_index] = 0.0
    rows = tp.group_slices()["dynamics"]
    g0 = np.array(tp.functions["g"](x, p0).full()).ravel()[rows]
    g1 = np.array(tp.functions["g"](x, p).full()).ravel()[rows]
    x_qs = probe.pack(T_FINAL, states.T, controls_for(probe))
    g_qs = np.array(probe.functions["g"](x_qs, probe.params()).full()).ravel()[
        probe.group_slices()["dynamics"]]
    np.testing.assert_allclose(g0, g_qs, rtol=1e-10, atol=1e-10)
    assert np.max(np.abs(g1 - g_qs)) > 1e-3
    # unknowns that hold the straight-flight past (r_N - v_N a_k, v_N, sigma, from the cubics
    # here) give the quasi-steady defects at any blend
    t = T_FINAL * np.asarray(tp.points, float)
    x_n = delayed_model.geometry.r_cavitator[0]
    now = cavitator_at(t, x_n)
    speed = np.hypot(U(t), W(t))
    straight = []
    for length in (x_n - delayed_model.fins[0].root[0],
                   x_n - delayed_model.geometry.r_transom[0]):
        m = now.copy()
        m[:, R_N] -= now[:, V_N] * (length / speed)[:, None]
        straight.append(m)
    x[tp.layout.link_start:] = (np.hstack(straight) / np.tile(M_SCALE, 2)).ravel()
    for blend in (0.5, 1.0):
        pb = p.copy()
        pb[tp.blend_index] = blend
        g = np.array(tp.functions["g"](x, pb).full()).ravel()[rows]
        np.testing.assert_allclose(g, g_qs, rtol=1e-9, atol=1e-9, err_msg=f"blend {blend}")


def test_a_map_fits_when_its_queries_stay_within_the_slack_of_their_intervals(delayed_dive,
                                                                             delayed_model):
    """map_fits against the rule worked out here from the queries s_p - L_k / (|v_N| T):
    every query read from one interval early or late, or moved into or out of the history,
    fits exactly when its local time stays in [-MAP_SLACK, 1 + MAP_SLACK] (the history:
    below MAP_SLACK of the first interval)."""
    probe = problem(delayed_dive, None, memory=False)
    states = trajectory(probe.points)
    memory, scheme = delayed_dive.memory, probe.scheme
    own = link_map(memory, scheme, T_FINAL, states, NODES)
    assert map_fits(own, memory, scheme, T_FINAL, states, NODES)
    x_n = delayed_model.geometry.r_cavitator[0]
    lengths = np.array([x_n - delayed_model.fins[0].root[0],
                        x_n - delayed_model.geometry.r_transom[0]])
    t = T_FINAL * np.asarray(probe.points, float)
    s_query = np.asarray(probe.points, float)[:, None] - \
        lengths[None, :] / np.hypot(U(t), W(t))[:, None] / T_FINAL
    ds = np.diff(NODES)
    outcomes = set()
    for p in range(len(t)):
        for k in (0, 1):
            for shift in (-1, 1):
                m = own[p, k]
                new = (0 if shift > 0 else None) if m == HISTORY else \
                    (HISTORY if m == 0 and shift < 0 else m + shift)
                if new is None or new == len(ds):
                    continue
                mapping = own.copy()
                mapping[p, k] = new
                if new == HISTORY:
                    expected = s_query[p, k] / ds[0] <= MAP_SLACK
                else:
                    tau = (s_query[p, k] - NODES[new]) / ds[new]
                    expected = -MAP_SLACK <= tau <= 1 + MAP_SLACK
                got = map_fits(mapping, memory, scheme, T_FINAL, states, NODES)
                assert got == expected, (p, k, m, new)
                outcomes.add((new == HISTORY, m == HISTORY, got))
    assert {o[2] for o in outcomes} == {True, False}
    assert any(o[0] for o in outcomes) and any(o[1] for o in outcomes)


# --------------------------------------------------- the same past, evaluated after a solve
def cubic_history(t):
    """The cubics above at any t >= 0 and, before 0, the start flown straight along its
    velocity (level attitude: inertial = body velocity); controls: 0.3 (then 0 before 0)."""
    t = np.asarray(t, float)
    y = trajectory(np.maximum(t, 0.0) / T_FINAL)
    start = trajectory(np.zeros(1))[0]
    before = t < 0
    y[before] = start
    y[before, STATE.index("x")] += t[before] * start[STATE.index("u")]
    y[before, STATE.index("z")] += t[before] * start[STATE.index("w")]
    return y, np.where(before[:, None], 0.0, 0.3) * np.ones((len(t), N_CONTROLS))


def test_memory_inputs_are_the_cavitator_quantities_one_delay_earlier(delayed_model):
    points = np.linspace(0.0, 1.0, 9)
    expected, t_transom = expected_links(delayed_model, points)
    assert np.any(t_transom < 0)
    got = memory_inputs(delayed_model, T_FINAL * points, cubic_history)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-9)


def test_a_solved_trajectory_as_a_history(delayed_dive):
    """trajectory_history: the plan's own interpolants on [0, T] (exact for the cubics), its
    end after T, and before 0 the given start flown straight with the controls before."""
    tp = problem(delayed_dive, None, memory=False)
    states = trajectory(tp.points)
    controls = controls_for(tp)
    plan = tp.trajectory(*tp.unpack(tp.pack(T_FINAL, states.T, controls)))
    start = states[0]
    before_controls = np.arange(tp.ocp.n_controls, dtype=float)
    history = trajectory_history(plan, start, before_controls)
    times = np.array([-0.05, -0.01, 0.0, 0.13, 0.37, T_FINAL, T_FINAL + 0.2])
    y, u = history(times)
    inside = (times >= 0) & (times <= T_FINAL)
    np.testing.assert_allclose(y[inside], trajectory(times[inside] / T_FINAL), atol=1e-9)
    np.testing.assert_allclose(y[-1], trajectory([1.0])[0], atol=1e-9)
    np.testing.assert_allclose(u[times >= 0], np.tile(controls[:, 0], (5, 1)), atol=1e-12)
    np.testing.assert_array_equal(u[times < 0], np.tile(before_controls, (2, 1)))
    for k in np.flatnonzero(times < 0):
        moved = start.copy()
        moved[STATE.index("x")] += times[k] * start[STATE.index("u")]
        moved[STATE.index("z")] += times[k] * start[STATE.index("w")]
        np.testing.assert_allclose(y[k], moved, atol=1e-12)
