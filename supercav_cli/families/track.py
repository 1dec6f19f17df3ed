"""Minimum-time intercept of a target on a straight line (paper Fig. 15-20).

The target starts ``distance`` away and runs away along its straight path at
``target_speed``; the vehicle starts at trim heading ``angle_deg`` off that path and must be
inside the target sphere (``target_radius``) at the final time: an inequality on the final
state and time; the rest of the final state, and the final controls, are free. The plan aims at
a sphere ``plan_margin`` smaller, so that its flight ends inside the target's sphere.
"""

from typing import ClassVar, Literal

import casadi as ca
import numpy as np
from pydantic import model_validator

from supercav_cli.config.schema import FieldError, ManeuverBase, Range, Strict
from supercav_cli.families.base import Family, Parameter
from supercav_cli.model.states import STATE
from supercav_cli.problem.acceptance import EndCondition
from supercav_cli.problem.maneuvers import Maneuver, base_problem, turn_duration_guess, \
    turn_guess
from supercav_cli.problem.ocp import Constraint

POS = STATE.slices("position")
# The intercept problem's parameters p, by name: the target's start position (m) and velocity
# (m/s) in the vehicle's frame, and the radius of the target sphere (m)
P_START, P_VELOCITY, P_RADIUS = slice(0, 3), slice(3, 6), 6
P_SIZE = 7


class TrackSection(Strict):
    angle_deg: Range(0, 180, why="a relative heading of up to half a circle") = 90.0
    # m; a target farther than 20 km is a cruise, not an intercept maneuver
    distance: Range(0, 20000, why="an intercept, not a cruise") = 1000.0
    # m/s; a target this fast cannot be caught by a vehicle at ~85 m/s (checked against the
    # trim speed when the vehicle is known)
    target_speed: Range(0, 100, lo_open=False, hi_open=True, why="a catchable target") = 12.0
    target_radius: Range(0, 100, why="a target sphere") = 2.0  # m (the paper: 4 m diameter)
    # m: the plan ends inside a sphere this much smaller, so that the flown end (a little off
    # the plan) is still inside the target's sphere
    plan_margin: Range(0, 100, lo_open=False) = 0.0

    @model_validator(mode="after")
    def _margin(self):
        if not self.plan_margin < self.target_radius:
            raise FieldError(("plan_margin",), f"{self.plan_margin:g} is not below "
                             f"target_radius {self.target_radius:g} (allowed: 0 <= "
                             f"plan_margin < target_radius)")
        if not self.target_radius < self.distance:
            raise FieldError(("target_radius",), f"{self.target_radius:g} m is not below "
                             f"the distance {self.distance:g} m (allowed: a target sphere "
                             f"that does not contain the start)")
        return self


class TrackManeuver(ManeuverBase):
    family: Literal["track"] = "track"
    primary_field: ClassVar[str] = "angle_deg"
    track: TrackSection


def target_path(section, angle_deg, times):
    """Target positions (N, 3) in the vehicle's frame: the vehicle starts at the origin
    heading along e1; the target starts ``distance`` away on the bearing -angle and runs away
    along that line (the geometry of paper Fig. 15, turned so that the trim is the same for
    every angle)."""
    a = np.radians(angle_deg)
    direction = np.array([np.cos(a), -np.sin(a), 0.0])
    return (section.distance + section.target_speed * np.asarray(times)[:, None]) * direction


class Track(Family):
    name = "track"
    title = "target intercept"
    description = "minimum-time intercept of a target moving on a straight line"
    config = TrackManeuver
    primary = Parameter("angle", "track.angle_deg", "deg", "initial relative heading",
                        "--angle", "Initial heading off the target's path, deg, 0 < A <= 180.")
    parameters = (
        Parameter("distance", "track.distance", "m", "initial distance to the target",
                  "--distance", "Initial distance to the target, m."),
        Parameter("target_speed", "track.target_speed", "m/s", "target speed",
                  "--target-speed", "Target speed, m/s."),
        Parameter("target_radius", "track.target_radius", "m", "target radius",
                  "--target-radius", "Radius of the target sphere, m."))

    def build(self, model, trim, mcfg):
        """The problem's parameters p: P_START, P_VELOCITY and P_RADIUS of the target."""
        ocp = base_problem(model, trim, mcfg)
        # the final controls are free too: the intercept does not end in a trim
        ocp.terminal_control_lower = ocp.control_lower.copy()
        ocp.terminal_control_upper = ocp.control_upper.copy()
        y, u = ca.MX.sym("y", model.n_states), ca.MX.sym("u", model.n_controls)
        t, p = ca.MX.sym("T"), ca.MX.sym("p", P_SIZE)
        miss = y[POS] - (p[P_START] + p[P_VELOCITY] * t)
        fn = ca.Function("intercept", [y, u, t, p], [ca.sumsqr(miss) / p[P_RADIUS]**2])
        intercept = Constraint("intercept", fn, np.array([-np.inf]), np.array([1.0]))
        ocp.terminal.append(intercept)
        section = mcfg.track

        def set_angle(angle_deg):
            start = target_path(section, angle_deg, [0.0])[0]
            velocity = target_path(section, angle_deg, [1.0])[0] - start
            parameters = np.empty(P_SIZE)
            parameters[P_START], parameters[P_VELOCITY] = start, velocity
            parameters[P_RADIUS] = section.target_radius
            ocp.parameters = parameters

        def set_stage(final):
            # the plan that is flown aims at a sphere smaller by plan_margin, so that a flown
            # end a little off the plan is still inside the target's sphere (the end condition
            # checked on the flight); the continuation steps aim at the sphere itself
            radius = section.target_radius
            inner = (radius - section.plan_margin) / radius if final else 1.0
            intercept.upper = np.array([inner**2])

        def adapt(traj, old, new):
            # as for turns: the previous intercept stretched in time by the ratio of the
            # first guesses' durations, then as it is (bounded budget). Measured: from the
            # unstretched 80 deg intercept, the 90 deg step drove T to 36 s and ran into the
            # wall-time limit.
            stretch = guess_duration(new) / guess_duration(old) if old > 0 else 1.0
            return [traj.replace(t_final=traj.t_final * stretch), traj]

        def first_guess(nodes, angle_deg):
            # turn right towards the target's start (its bearing is -angle), then fly
            # straight; the duration is the one whose end point is closest to the target then
            direct = section.distance / trim.speed
            best = None
            for t_final in np.linspace(0.8 * direct,
                                       2.0 * direct + turn_duration_guess(angle_deg), 60):
                fraction = min(1.0, turn_duration_guess(angle_deg) / t_final)
                guess = turn_guess(trim, nodes, t_final, -angle_deg, fraction)
                miss = np.linalg.norm(guess.states[-1, POS] - trim.state[POS]
                                      - target_path(section, angle_deg, [t_final])[0])
                if best is None or miss < best[0]:
                    best = (miss, guess)
            return best[1]

        def guess_duration(angle_deg):
            return first_guess(np.linspace(0.0, 1.0, 41), angle_deg).t_final  # coarse will do

        set_angle(section.angle_deg)
        set_stage(True)
        man = Maneuver(ocp, set_angle, adapt, first_guess)
        man.set_stage = set_stage
        return man

    end_at_any_time = True

    def shift_parameters(self, parameters, elapsed):
        """The target has run on: its start moves by its velocity times the time elapsed."""
        p = np.array(parameters, float)
        p[P_START] = p[P_START] + p[P_VELOCITY] * elapsed
        return p

    def diagnostic_labels(self, mcfg):
        radius = mcfg.track.target_radius
        planned = radius - mcfg.track.plan_margin
        return {"intercept": ("intercept", "m", lambda value: (
            f"target missed: miss distance at the final time "
            f"{radius * np.sqrt(max(value, 0.0)):.3g} m, planned radius {planned:g} m "
            f"(target radius {radius:g} m)"))}

    def end_condition(self, mcfg, value, y0, state, t_final, tol):
        target = target_path(mcfg.track, value, [t_final])[0]
        miss = float(np.linalg.norm(state[POS] - y0[POS] - target))
        return EndCondition("miss distance", miss, mcfg.track.target_radius, "m")

    def summary(self, mcfg, value, solution, outputs, check):
        tgt = target_path(mcfg.track, value, solution.time)
        out = {"miss_distance_m": float(np.linalg.norm(solution.states[-1, POS] - tgt[-1])),
               "target_radius_m": float(mcfg.track.target_radius)}
        if check is not None and check.end is not None:
            out["flown_miss_distance_m"] = float(check.end.value)
        return out

    def summary_lines(self, s):
        return [f"  miss distance at T           {s['miss_distance_m']:.3f} m "
                f"(target radius {s['target_radius_m']:g} m)"]

    def extra_outputs(self, mcfg, value, times):
        tgt = target_path(mcfg.track, value, times)
        return {f"target_{a}": (tgt[:, i], "m") for i, a in enumerate("xyz")}
