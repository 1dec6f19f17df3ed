"""Minimum-time turn (paper Fig. 12-14): from trim to the trim state on a new heading.

The same body velocities, zero rates, the trim attitude turned by ``heading_deg`` about e3 (a
left turn); the position is free. The turn is 3-D (roll and pitch are free) unless
``horizontal``.
"""

import math
from typing import ClassVar, Literal

import casadi as ca
import numpy as np

from supercav_cli.config.schema import ManeuverBase, Range, Strict
from supercav_cli.families.base import Family, Parameter
from supercav_cli.model.rotation import euler_321, quaternion_from_euler_321
from supercav_cli.model.states import STATE
from supercav_cli.problem.acceptance import EndCondition
from supercav_cli.problem.maneuvers import (Maneuver, base_problem, turn_duration_guess,
                                            turn_guess)

QUAT = STATE.slices("attitude")
Q0 = STATE.index("q0")


class TurnSection(Strict):
    heading_deg: Range(0, 180, why="a left turn by up to half a circle") = 90.0
    # the optimal turns are 3-D; horizontal: true keeps the depth constant at every point
    horizontal: bool = False


class TurnManeuver(ManeuverBase):
    family: Literal["turn"] = "turn"
    primary_field: ClassVar[str] = "heading_deg"
    turn: TurnSection


def fix_attitude(ocp, q_end):
    """Fix three quaternion components at the end, bound the sign of the largest one.

    With |q| = 1 the fourth component follows; leaving out the largest one keeps the
    remaining three well conditioned (a 180 deg turn has q0 ~ 0)."""
    k = int(np.argmax(np.abs(q_end)))
    for j in range(4):
        if j == k:
            if q_end[k] > 0:
                ocp.terminal_lower[Q0 + k] = 0.0
            else:
                ocp.terminal_upper[Q0 + k] = 0.0
        else:
            ocp.terminal_lower[Q0 + j] = ocp.terminal_upper[Q0 + j] = q_end[j]


def yaw_of(q4):
    """The 3-2-1 Euler angle psi (rad) of a quaternion: the direction the body points in."""
    return float(euler_321(ca.DM(q4))[0])


class Turn(Family):
    name = "turn"
    title = "turn"
    description = "minimum-time heading change, ending trimmed"
    config = TurnManeuver
    primary = Parameter("heading", "turn.heading_deg", "deg", "heading change", "--heading",
                        "Heading change, deg, 0 < H <= 180 (a left turn).")

    def build(self, model, trim, mcfg):
        ocp = base_problem(model, trim, mcfg)
        body = STATE.slices("velocity").start, STATE.slices("rate").stop
        for i in range(*body):  # the trim's body velocities, zero rates
            ocp.terminal_lower[i] = ocp.terminal_upper[i] = trim.state[i]
        _, theta, phi = (float(a) for a in euler_321(ca.DM(trim.state[QUAT])))
        if mcfg.turn.horizontal:
            z = STATE.index("z")
            ocp.state_lower[z] = ocp.state_upper[z] = trim.state[z]

        def set_heading(heading_deg):
            q_end = np.array(quaternion_from_euler_321(trim.yaw + np.radians(heading_deg),
                                                       theta, phi).full()).ravel()
            ocp.terminal_lower[QUAT], ocp.terminal_upper[QUAT] = -np.inf, np.inf
            fix_attitude(ocp, q_end)

        def adapt(traj, old, new):
            # Two starts, the better optimum is kept: the previous turn stretched in time by
            # new/old, then as it is (with a bounded budget, see run.family_solver.EXTRA_START_MAX_ITER).
            # Turns are non-convex: in the 10..180 deg family each start alone fell once into
            # a local optimum 0.4-0.5 s slower than its neighbours (measured).
            stretch = new / old if old > 0 else 1.0
            return [traj.replace(t_final=traj.t_final * stretch), traj]

        def first_guess(nodes, heading_deg):
            return turn_guess(trim, nodes, turn_duration_guess(heading_deg), heading_deg)

        set_heading(mcfg.turn.heading_deg)
        return Maneuver(ocp, set_heading, adapt, first_guess)

    def end_condition(self, mcfg, value, y0, state, t_final, tol):
        turned = math.degrees(yaw_of(state[QUAT]) - yaw_of(y0[QUAT]))
        error = abs((turned - value + 180) % 360 - 180)
        return EndCondition("final heading error", error, tol.attitude_deg, "deg")

    def summary(self, mcfg, value, solution, outputs, check):
        turned = np.degrees(outputs["psi"][-1] - outputs["psi"][0])
        return {"final_heading_error_deg": float(abs((turned - value + 180) % 360 - 180)),
                "peak_roll_deg": float(np.degrees(np.abs(outputs["phi"]).max())),
                "peak_pitch_deg": float(np.degrees(np.abs(outputs["theta"]).max()))}

    def summary_lines(self, s):
        return [f"  final heading error          {s['final_heading_error_deg']:.3g} deg",
                f"  peak roll / pitch            {s['peak_roll_deg']:.2f} / "
                f"{s['peak_pitch_deg']:.2f} deg"]
