"""The family modules (families/) built directly from the shipped maneuver files and the
85 m/s trim, without a solve: the boundary conditions each one sets, checked against values
worked out here (depth with e3 up, a left turn's end quaternion by hand, the intercept's
parameter vector), the end conditions on hand-made end states, and the options."""

import math

import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.config.errors import ConfigError
from supercav_cli.families import family
from supercav_cli.model.states import STATE

Z, Q0 = STATE.index("z"), STATE.index("q0")
QUAT = STATE.slices("attitude")


def built(name, model, trim85, **overrides):
    mcfg, _ = api.load_maneuver(name, None, {k: (v, k) for k, v in overrides.items()})
    return mcfg, family(name).build(model, trim85, mcfg)


def quat_mul(a, b):
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array([a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
                     a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0])


def test_a_dive_ends_depth_metres_lower_in_the_trim_state(model, trim85):
    _, man = built("dive", model, trim85, **{"dive.depth": 30.0})
    ocp, y0 = man.ocp, trim85.state
    # e3 up: 30 m below the start is z0 - 30
    assert ocp.terminal_lower[Z] == ocp.terminal_upper[Z] == pytest.approx(y0[Z] - 30.0)
    for name in ("u", "w", "q", "q2"):  # the trim's velocities, pitch rate and pitch
        i = STATE.index(name)
        assert ocp.terminal_lower[i] == ocp.terminal_upper[i] == y0[i]
    for name in ("x", "y"):  # free
        i = STATE.index(name)
        assert ocp.terminal_lower[i] == -np.inf and ocp.terminal_upper[i] == np.inf
    assert ocp.terminal_lower[Q0] == 0.0  # the same rotation, not its double cover
    assert sorted(ocp.frozen_states) == sorted(STATE.indices("v", "p", "r", "y", "q1", "q3"))
    man.set_parameter(45.0)  # a continuation step moves only the depth
    assert ocp.terminal_lower[Z] == ocp.terminal_upper[Z] == pytest.approx(y0[Z] - 45.0)


def test_a_climb_ends_height_metres_higher(model, trim85):
    _, man = built("climb", model, trim85, **{"climb.height": 12.0})
    assert man.ocp.terminal_lower[Z] == pytest.approx(trim85.state[Z] + 12.0)


def test_the_planar_dive_holds_the_rudders_at_trim(model, trim85):
    mcfg, man = built("dive", model, trim85)
    for name in ("rudder_2", "rudder_4"):
        i = model.control_index(name)
        held = trim85.controls[i]
        assert man.ocp.control_lower[i] == pytest.approx(held, abs=1e-15)
        assert man.ocp.control_upper[i] == pytest.approx(held, abs=1e-15)


def test_a_turn_ends_on_the_trim_attitude_turned_about_e3(model, trim85):
    heading = 60.0
    _, man = built("turn", model, trim85, **{"turn.heading_deg": heading})
    ocp = man.ocp
    # left turn = +psi about e3 (up): q_end = q_yaw(heading) * q_trim
    half = math.radians(heading) / 2
    q_end = quat_mul([math.cos(half), 0.0, 0.0, math.sin(half)], trim85.state[QUAT])
    k = int(np.argmax(np.abs(q_end)))  # the largest component is left free, sign-bounded
    for j in range(4):
        lo, hi = ocp.terminal_lower[Q0 + j], ocp.terminal_upper[Q0 + j]
        if j == k:
            assert (lo, hi) == ((0.0, np.inf) if q_end[k] > 0 else (-np.inf, 0.0))
        else:
            assert lo == hi == pytest.approx(q_end[j], abs=1e-12)
    for name in ("u", "v", "w", "p", "q", "r"):
        i = STATE.index(name)
        assert ocp.terminal_lower[i] == ocp.terminal_upper[i] == trim85.state[i]


def test_the_turn_end_condition_is_the_flown_heading_change(model, trim85, tol=None):
    mcfg, _ = built("turn", model, trim85)
    tol = mcfg.verification.tolerances()
    y0 = np.array(trim85.state, float)
    end = y0.copy()
    half = math.radians(90.3) / 2  # turned 90.3 deg: 0.3 deg off a 90 deg turn
    end[QUAT] = quat_mul([math.cos(half), 0.0, 0.0, math.sin(half)], y0[QUAT])
    cond = family("turn").end_condition(mcfg, 90.0, y0, end, 3.0, tol)
    assert cond.value == pytest.approx(0.3, abs=1e-9) and cond.unit == "deg"
    # a half circle turned 0.1 deg too far reads as yaw -179.9 deg: still 0.1 deg off
    half = math.radians(180.1) / 2
    end[QUAT] = quat_mul([math.cos(half), 0.0, 0.0, math.sin(half)], y0[QUAT])
    cond = family("turn").end_condition(mcfg, 180.0, y0, end, 6.0, tol)
    assert cond.value == pytest.approx(0.1, abs=1e-9)


def test_the_dive_end_condition_is_the_depth_error(model, trim85):
    mcfg, _ = built("dive", model, trim85)
    tol = mcfg.verification.tolerances()
    y0 = np.array(trim85.state, float)
    end = y0.copy()
    end[Z] = y0[Z] - 49.97  # 3 cm short of a 50 m dive
    cond = family("dive").end_condition(mcfg, 50.0, y0, end, 2.5, tol)
    assert cond.value == pytest.approx(0.03) and cond.limit == tol.position


def test_the_intercept_parameters_place_the_target(model, trim85):
    from supercav_cli.families import track

    mcfg, man = built("track", model, trim85)
    t = mcfg.track
    p = np.asarray(man.ocp.parameters, float)
    assert len(p) == track.P_SIZE
    speed = np.linalg.norm(p[track.P_VELOCITY])
    assert speed == pytest.approx(t.target_speed)
    start = p[track.P_START] - trim85.state[STATE.slices("position")]
    assert np.linalg.norm(start) == pytest.approx(t.distance)


def test_thrust_fixed_is_a_fraction_of_the_maximum(model, trim85):
    mcfg, _ = built("dive", model, trim85)
    fam = family("dive")
    t_max = model.control_upper[model.control_index("thrust")]
    out = fam.apply_option("thrust_fixed", 0.5, mcfg, model)
    assert out.fixed_controls["thrust"] == pytest.approx(0.5 * t_max)
    for bad in (0.0, 1.5):
        with pytest.raises(ConfigError, match="--thrust-fixed"):
            fam.apply_option("thrust_fixed", bad, mcfg, model)
