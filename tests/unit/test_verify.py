"""The CVODES flight (solve/verify.py) flies the dynamics as compiled code where it can: the
same flight to the last bit as the interpreted function, cached, and the interpreted function
whenever compiled code is off or cannot be had."""

import casadi as ca
import numpy as np

from supercav_cli.problem.trajectory import Trajectory
from supercav_cli.solve.verify import Simulator, compiled_dynamics, fly


def plan(model, trim):
    """From trim, the cavitator and the elevator ramp over 0.1 s, linear controls, on
    Radau-like points (three per interval, so the pieces have interior output points)."""
    nodes = np.linspace(0.0, 1.0, 11)
    tau = np.array([0.155051, 0.644949, 1.0])
    s = np.concatenate([[0.0], (nodes[:-1, None] + np.diff(nodes)[:, None] * tau).ravel()])
    u = np.tile(trim.controls, (len(nodes), 1))
    u[:, model.control_index("cavitator")] += np.radians(2.0) * nodes
    u[:, model.control_index("elevator")] -= np.radians(1.0) * nodes
    return Trajectory(0.1, s, np.tile(trim.state, (len(s), 1)), "linear", nodes, u, nodes)


def test_the_compiled_flight_is_the_interpreted_one_bit_for_bit(model, trim85, tmp_path,
                                                                monkeypatch):
    monkeypatch.setenv("SUPERCAV_CACHE", str(tmp_path))
    monkeypatch.delenv("SUPERCAV_COMPILE", raising=False)
    compiled = Simulator(model.dynamics, 1e-9)
    assert compiled.dynamics.is_a("External")
    p = plan(model, trim85)
    flown = fly(p, compiled)
    assert np.abs(flown - trim85.state).max() > 1e-3  # the ramp does move the vehicle
    assert np.array_equal(flown, fly(p, Simulator(model.dynamics, 1e-9, compiled=False)))
    assert len(list(tmp_path.glob("flight_*.so"))) == 1
    again = compiled_dynamics(model.dynamics)  # from the cache: no second library
    assert again.is_a("External") and len(list(tmp_path.glob("flight_*.so"))) == 1
    assert not [q for q in tmp_path.iterdir() if q.is_dir()]  # no build folder left behind


def test_the_interpreted_dynamics_fly_when_compiled_code_is_off(model, monkeypatch, tmp_path):
    monkeypatch.setenv("SUPERCAV_CACHE", str(tmp_path))
    monkeypatch.setenv("SUPERCAV_COMPILE", "0")
    assert Simulator(model.dynamics, 1e-9).dynamics is model.dynamics
    monkeypatch.delenv("SUPERCAV_COMPILE")
    monkeypatch.setenv("CC", "no-such-compiler-here")
    assert compiled_dynamics(model.dynamics) is model.dynamics
    x = ca.SX.sym("x", 2)
    small = ca.Function("small", [x, ca.SX.sym("u")], [-x])  # too small to be worth it
    monkeypatch.delenv("CC")
    assert compiled_dynamics(small) is small
    assert not list(tmp_path.glob("flight_*.so"))
