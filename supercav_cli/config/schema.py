"""Validated configuration models. SI units unless a field name ends in ``_deg``.

Every model forbids unknown keys, so a misspelt field is an error, not a silent default.
"""

import math
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Inertia(Strict):
    """Principal moments of inertia about the CG, kg m^2 (body axes are principal)."""

    xx: Positive
    yy: Positive
    zz: Positive


class Cavitator(Strict):
    diameter: Positive  # m, disk
    from_nose: NonNegative = 0.0  # m, aft of the nose


class FinTable(Strict):
    """Fin force coefficients on a grid; rows follow alpha_deg, columns follow immersion."""

    origin: str
    alpha_deg: list[Finite]
    immersion: list[Finite]
    axial: list[list[Finite]]
    normal: list[list[Finite]]
    side: list[list[Finite]] | None = None
    generator: dict | None = None  # parameters that produced a synthetic table (informational)

    @field_validator("alpha_deg", "immersion")
    @classmethod
    def _increasing(cls, grid):
        if len(grid) < 4:
            raise ValueError(f"needs at least 4 points for a cubic spline, got {len(grid)}")
        if any(b <= a for a, b in zip(grid, grid[1:])):
            raise ValueError("must be strictly increasing")
        return grid

    @field_validator("immersion")
    @classmethod
    def _unit_range(cls, grid):
        if grid[0] > 0 or grid[-1] < 1:
            raise ValueError("must cover the immersion range [0, 1]")
        return grid

    @model_validator(mode="after")
    def _shapes(self):
        want = (len(self.alpha_deg), len(self.immersion))
        for name in ("axial", "normal", "side"):
            values = getattr(self, name)
            if values is None:
                continue
            rows = len(values)
            cols = {len(r) for r in values}
            if rows != want[0] or cols != {want[1]}:
                raise ValueError(f"{name}: table must be {want[0]} rows (alpha_deg) x "
                                 f"{want[1]} columns (immersion)")
        return self


class LinearFinModel(Strict):
    normal_slope: Positive  # 1/rad, per unit immersion
    axial: NonNegative  # per unit immersion


class FinCoefficients(Strict):
    model: Literal["table", "linear"] = "table"
    table: str | FinTable | None = None  # a file path (resolved at load time) or inline
    linear: LinearFinModel | None = None
    # singular values of the spline coefficients below this (relative) are dropped: see
    # TableFinCoefficients; raise it (e.g. 1e-6) to speed up a noisy measured table
    rank_tolerance: Annotated[float, Field(gt=0, lt=1)] = 1e-10

    @model_validator(mode="after")
    def _has_data(self):
        if self.model == "table" and self.table is None:
            raise ValueError("model 'table' needs 'table' (a file or an inline table)")
        if self.model == "linear" and self.linear is None:
            raise ValueError("model 'linear' needs 'linear: {normal_slope, axial}'")
        return self


class Fin(Strict):
    name: str
    roll_deg: Finite  # span axis angle from b2 towards b3
    mixing: dict[str, Finite]  # control name -> gain, deflection = sum(gain * control)


class Fins(Strict):
    span: Positive  # m
    root_from_nose: Positive  # m, aft of the nose
    coefficients: FinCoefficients
    layout: list[Fin] = Field(min_length=1)


class Planing(Strict):
    enabled: bool = True
    viscous: bool = True
    activation_width: Positive = 1e-3  # m, half-width of the smooth onset at h_p = 0
    max_wetted_length: Positive = 1.0  # m, cap of the wetted length when aligned


class Actuator(Strict):
    """Position and rate limits: thrust in N and N/s, angles in deg and deg/s (suffix)."""

    min: Finite | None = None
    max: Finite | None = None
    rate: Positive | None = None
    min_deg: Finite | None = None
    max_deg: Finite | None = None
    rate_deg: Positive | None = None

    @model_validator(mode="after")
    def _one_unit(self):
        si = [self.min, self.max, self.rate]
        deg = [self.min_deg, self.max_deg, self.rate_deg]
        if any(v is not None for v in si) == any(v is not None for v in deg):
            raise ValueError("give either min/max/rate (SI) or min_deg/max_deg/rate_deg")
        lo, hi, _ = self.si()
        if lo is None or hi is None:
            raise ValueError("needs both a minimum and a maximum")
        if lo > hi:
            raise ValueError(f"minimum {lo:g} is above maximum {hi:g}")
        return self

    def si(self):
        """(min, max, rate) in SI units (N, N/s or rad, rad/s); rate None if unbounded."""
        if self.min_deg is not None or self.max_deg is not None or self.rate_deg is not None:
            conv = [None if v is None else math.radians(v)
                    for v in (self.min_deg, self.max_deg, self.rate_deg)]
            return tuple(conv)
        return self.min, self.max, self.rate


class Vehicle(Strict):
    name: str
    length: Positive  # m
    diameter: Positive  # m, hull (cylinder)
    mass: Positive  # kg
    cg_from_nose: Positive  # m
    inertia: Inertia
    thrust_from_nose: Positive  # m, on the axis
    cavitator: Cavitator
    fins: Fins
    planing: Planing = Planing()
    actuators: dict[str, Actuator]

    @model_validator(mode="after")
    def _geometry(self):
        if not self.cg_from_nose < self.length:
            raise ValueError(f"cg_from_nose {self.cg_from_nose:g} must lie on the body "
                             f"(0 < cg_from_nose < length = {self.length:g})")
        if not self.fins.root_from_nose <= self.length:
            raise ValueError("fins.root_from_nose must not be behind the transom (length)")
        needed = {"thrust", "cavitator"} | {c for f in self.fins.layout for c in f.mixing}
        missing = sorted(needed - set(self.actuators))
        if missing:
            raise ValueError(f"actuators: missing limits for control(s) {', '.join(missing)}")
        unused = sorted(set(self.actuators) - needed)
        if unused:
            raise ValueError(f"actuators: {', '.join(unused)} drive nothing (known controls: "
                             f"{', '.join(sorted(needed))})")
        return self


class Environment(Strict):
    water_density: Positive  # kg/m^3
    gravity: Positive  # m/s^2
    kinematic_viscosity: Positive  # m^2/s
    cavitation_number: Annotated[float, Field(gt=0, lt=1)]  # sigma, fixed for all maneuvers
    cavitator_drag_coefficient: Positive  # C_D0 of the disk at sigma = 0


class IpoptOptions(Strict):
    tol: Positive = 1e-8
    max_iter: Annotated[int, Field(gt=0)] = 500
    max_wall_time: Positive = 300.0  # s
    print_level: Annotated[int, Field(ge=0, le=12)] = 0
    # adaptive: measured on the first dive step from the trim guess, 350 iterations instead
    # of 896 with IPOPT's default monotone strategy, same optimum
    mu_strategy: Literal["adaptive", "monotone"] = "adaptive"


class Trim(Strict):
    """Level steady flight at ``speed``; ``extra_condition`` makes the trim unique (spec 8)."""

    speed: Positive = 85.0  # m/s
    extra_condition: Literal["least_deflection", "least_thrust", "zero_pitch"] = "least_deflection"
    max_pitch_deg: Positive = 15.0
    solver: IpoptOptions = IpoptOptions(tol=1e-10)


class ModelConfig(Strict):
    vehicle: Vehicle
    environment: Environment
    trim: Trim = Trim()

    def control_names(self):
        """thrust, cavitator, then the fin-mixing controls in order of first appearance."""
        names = ["thrust", "cavitator"]
        for fin in self.vehicle.fins.layout:
            names += [c for c in fin.mixing if c not in names]
        return names

    def control_limits(self):
        """Arrays (lower, upper, rate) in SI units, ordered as control_names()."""
        lims = [self.vehicle.actuators[c].si() for c in self.control_names()]
        lo = np.array([v[0] for v in lims], float)
        hi = np.array([v[1] for v in lims], float)
        rate = np.array([np.inf if v[2] is None else v[2] for v in lims], float)
        return lo, hi, rate


# ============================================================================ maneuvers
class QuantityBound(Strict):
    """Bounds on a named quantity (a state, a control, or a derived one such as alpha_p or
    depth); angles may be given in degrees with min_deg/max_deg."""

    quantity: str
    min: Finite | None = None
    max: Finite | None = None
    min_deg: Finite | None = None
    max_deg: Finite | None = None

    @model_validator(mode="after")
    def _consistent(self):
        if (self.min is not None or self.max is not None) and (
                self.min_deg is not None or self.max_deg is not None):
            raise ValueError("give min/max or min_deg/max_deg, not both")
        lo, hi = self.si()
        if lo == -math.inf and hi == math.inf:
            raise ValueError("needs a min or a max")
        if lo > hi:
            raise ValueError(f"min {lo:g} is above max {hi:g}")
        return self

    def si(self):
        if self.min_deg is not None or self.max_deg is not None:
            lo = -math.inf if self.min_deg is None else math.radians(self.min_deg)
            hi = math.inf if self.max_deg is None else math.radians(self.max_deg)
            return lo, hi
        return (-math.inf if self.min is None else self.min,
                math.inf if self.max is None else self.max)


class EventBound(QuantityBound):
    s: Annotated[float, Field(ge=0, le=1)]  # normalized time t / T of the event


class Grid(Strict):
    intervals: Annotated[int, Field(ge=2, le=20000)] = 80
    spacing: Literal["uniform", "geometric"] = "uniform"
    ratio: Positive = 1.0  # geometric: each step is ratio x the previous one
    nodes: list[Finite] | None = None  # explicit normalized nodes 0 = s_0 < ... < s_n = 1

    @field_validator("nodes")
    @classmethod
    def _nodes(cls, nodes):
        if nodes is None:
            return nodes
        if len(nodes) < 3:
            raise ValueError("needs at least 3 nodes")
        if abs(nodes[0]) > 1e-12 or abs(nodes[-1] - 1) > 1e-12:
            raise ValueError("must start at 0 and end at 1")
        if any(b <= a for a, b in zip(nodes, nodes[1:])):
            raise ValueError("must be strictly increasing")
        return nodes


class FinalTime(Strict):
    min: Positive = 0.1  # s
    max: Positive = 60.0  # s
    guess: Positive = 1.0  # s, used with the trim guess

    @model_validator(mode="after")
    def _order(self):
        if self.min > self.max:
            raise ValueError(f"min {self.min:g} is above max {self.max:g}")
        return self


class Cost(Strict):
    """J = time_weight * T^2 + rate_weight * integral of the normalized control rates squared."""

    time_weight: NonNegative = 1.0
    rate_weight: NonNegative = 0.01  # the paper's alpha = 1/100


class Continuation(Strict):
    first_step: Positive  # size of the first step from trim (m for dives, deg for turns)
    step: Positive  # size of the following steps
    min_step: Positive  # give up when a failed step has been halved below this

    @model_validator(mode="after")
    def _order(self):
        if self.min_step > min(self.first_step, self.step):
            raise ValueError("min_step must not exceed first_step and step")
        return self


class NoContact(Strict):
    """Keep the afterbody off the cavity wall (off by default, as in the paper).

    clearance: transom immersion h_p <= -margin (m); with margin >= planing.activation_width
               the planing force is exactly zero along the whole trajectory.
    angle:     alpha_p <= alpha_p_critical - margin_deg.
    """

    enabled: bool = False
    kind: Literal["clearance", "angle"] = "clearance"
    margin: NonNegative = 0.002  # m, for kind 'clearance'
    margin_deg: NonNegative = 0.0  # for kind 'angle'


class DiveTarget(Strict):
    depth: Positive = 50.0  # m below the start
    # planar: hold the lateral controls at trim, so the dive stays in the vertical plane as in
    # the paper. Unconstrained, continuation can find rolled-over 3-D dives (see dive.yaml).
    planar: bool = True
    lateral_controls: list[str] = ["rudder_2", "rudder_4"]


class TurnTarget(Strict):
    heading_deg: Annotated[float, Field(gt=0, le=180)] = 90.0  # heading change, left turn
    # the optimal turns are 3-D; horizontal: true keeps the depth constant at every node
    horizontal: bool = False


class TrackTarget(Strict):
    """A target on a straight line: it starts ``distance`` ahead of the vehicle on its own path
    and runs away along it at ``target_speed``; the vehicle starts at trim heading
    ``angle_deg`` off the target's path (paper Fig. 15); it must be inside the target sphere
    at the final time."""

    angle_deg: Annotated[float, Field(gt=0, le=180)] = 90.0
    distance: Positive = 1000.0  # m
    target_speed: NonNegative = 12.0  # m/s
    target_radius: Positive = 2.0  # m (the paper's sphere of 4 m diameter)


class Verification(Strict):
    tol: Positive = 1e-9  # relative and absolute tolerance of the CVODES re-integration


class CompiledCode(Strict):
    """C code generation of the transcription's block functions, cached on disk (see
    solve/compiled.py): ~1 s of gcc once per model and block kind, then a 5-10x faster
    Hessian. Skipped when no C compiler is found or SUPERCAV_COMPILE=0."""

    enabled: bool = True
    flags: tuple[str, ...] = ("-O0",)  # -O1 evaluates ~1.5x faster but compiles ~8x longer


class Maneuver(Strict):
    family: Literal["dive", "turn", "track"]
    description: str = ""
    grid: Grid = Grid()
    transcription: Literal["midpoint", "trapezoidal"] = "midpoint"
    final_time: FinalTime = FinalTime()
    cost: Cost = Cost()
    actuators: dict[str, Actuator] = {}  # override the vehicle's limits for this maneuver
    fixed_controls: dict[str, Finite] = {}  # SI values held constant over the maneuver
    state_bounds: dict[str, tuple[Finite, Finite]] = {}  # path bounds on states (SI)
    path: list[QuantityBound] = []
    events: list[EventBound] = []
    integrals: list[QuantityBound] = []
    terminal: list[QuantityBound] = []
    no_contact: NoContact = NoContact()
    dive: DiveTarget | None = None
    turn: TurnTarget | None = None
    track: TrackTarget | None = None
    continuation: Continuation
    solver: IpoptOptions = IpoptOptions(tol=1e-8, max_iter=1000)
    compiled_code: CompiledCode = CompiledCode()
    verification: Verification = Verification()

    def target(self):
        """The family parameter's target value: depth (m) or heading change (deg)."""
        return {"dive": lambda: self.dive.depth, "turn": lambda: self.turn.heading_deg,
                "track": lambda: self.track.angle_deg}[self.family]()

    @model_validator(mode="after")
    def _family_section(self):
        if getattr(self, self.family) is None:
            raise ValueError(f"family '{self.family}' needs a '{self.family}' section")
        for name, (lo, hi) in self.state_bounds.items():
            if lo > hi:
                raise ValueError(f"state_bounds.{name}: min {lo:g} is above max {hi:g}")
        return self
