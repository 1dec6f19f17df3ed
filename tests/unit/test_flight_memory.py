"""The delay-differential flight (solve/flight_memory.py) of the delayed cavity: without a
memory it is the CVODES flight; its steps converge; a step of the cavitator angle reaches the
tail's cavity section only after the advection delay (docs/cavity-physics.md, section 3)."""

import casadi as ca
import numpy as np

from supercav_cli.model.vehicle import MEMORY
from supercav_cli.problem.trajectory import Trajectory
from supercav_cli.solve.flight_memory import MemorySimulator
from supercav_cli.solve.verify import Simulator, fly

T_FINAL, T_STEP, STEP = 0.3, 0.05, np.radians(2.0)
V_N = MEMORY.slices("v_N")  # the cavitator's velocity in the memory quantities


def plan(model, trim, step=STEP):
    """From trim, the cavitator ramps by ``step`` over 2 ms at T_STEP (linear controls), on
    points every 10 ms: a plan whose states are only the trim (the flight is what matters)."""
    knots = np.array([0.0, T_STEP / T_FINAL, (T_STEP + 0.002) / T_FINAL, 1.0])
    s = np.union1d(np.linspace(0.0, 1.0, 31), knots)  # the mesh nodes are points
    u = np.tile(trim.controls, (4, 1))
    u[2:, model.control_index("cavitator")] += step
    return Trajectory(T_FINAL, s, np.tile(trim.state, (len(s), 1)), "linear", knots, u,
                      np.array([0.0, knots[1], knots[2], 1.0]))


def memory_simulator(model, trim, dynamics=None, **kw):
    mem = model.memory
    return MemorySimulator(dynamics or mem.dynamics, mem.delays, mem.quantities, trim.controls,
                           **kw)


def test_without_memory_it_is_the_cvodes_flight(delayed_model, trim85):
    m = delayed_model
    y, u = ca.SX.sym("y", m.n_states), ca.SX.sym("u", m.n_controls)
    ms = [ca.SX.sym(f"m{k}", 7) for k in range(2)]
    plain = ca.Function("plain", [y, u, *ms], [m.dynamics(y, u)])  # ignores the past
    p = plan(m, trim85)
    rk4 = memory_simulator(m, trim85, plain).fly(p)
    cvodes = fly(p, Simulator(m.dynamics, 1e-10))
    assert np.abs(rk4 - trim85.state).max() > 1e-2  # the step does move the vehicle
    np.testing.assert_allclose(rk4, cvodes, atol=1e-7)


def test_the_delayed_flight_converges_with_its_step(delayed_model, trim85):
    p = plan(delayed_model, trim85)
    coarse = memory_simulator(delayed_model, trim85, max_step=1e-3).fly(p)
    fine = memory_simulator(delayed_model, trim85, max_step=2.5e-4).fly(p)
    assert np.abs(coarse - fine).max() < 1e-6


def test_a_cavitator_step_reaches_the_tail_section_after_the_delay(delayed_model, trim85):
    """What the transom's section remembers at t is the cavitator at t - L/V: identical to the
    trim flight's until T_STEP + L/V, different after; the quasi-steady axis (the cavitator's
    present velocity) turns at once."""
    m = delayed_model
    sim = memory_simulator(m, trim85)
    p = plan(m, trim85)
    flown = sim.fly(p)
    still = memory_simulator(m, trim85).fly(plan(m, trim85, step=0.0))
    times = np.asarray(p.s) * T_FINAL
    tau = m.memory_lengths()[1] / 85.0  # 47 ms for the transom
    rec = ([], [], [], 0.0)  # the flight again in one march, to read its past at any time
    sim._march(p, trim85.state, 0.0, T_FINAL, rec, trim85.state)

    def tail_memory(t):
        y = sim._past(t, rec, p, trim85.state)[0]
        age = float(m.memory.delays(y)[1])
        past = sim._past(t - age, rec, p, trim85.state)
        return np.array(m.memory.quantities(*past).full()).ravel()

    for t in (T_STEP + 0.3 * tau, T_STEP + 0.9 * tau):  # the section was formed before the step
        rel = tail_memory(t)
        y_still = still[np.argmin(np.abs(times - t))]
        assert np.allclose(rel[V_N], np.array(m.memory.quantities(
            y_still, trim85.controls).full()).ravel()[V_N], atol=1e-6)
    later = tail_memory(T_STEP + tau + 0.05)
    v_trim = np.array(m.memory.quantities(trim85.state, trim85.controls).full()).ravel()[V_N]
    assert np.abs(later[V_N] - v_trim).max() > 1e-3
    # the quasi-steady axis: the present cavitator velocity has turned 10 ms after the step
    k = np.argmin(np.abs(times - (T_STEP + 0.01)))
    now = np.array(m.memory.quantities(flown[k], p.controls_at([times[k] / T_FINAL])[0])
                   .full()).ravel()[V_N]
    assert np.abs(now - v_trim).max() > 1e-3
