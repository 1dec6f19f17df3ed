"""Validated configuration models. SI units unless a field name ends in ``_deg``.

Every model forbids unknown keys, so a misspelt field is an error, not a silent default.
"""

import math
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, field_validator, model_validator

# Numbers are strict: YAML gives real numbers, so a quoted "150" or a `yes` is a mistake, not
# something to convert (an int is accepted where a float is expected). NaN and inf are refused.
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False, strict=True)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False, strict=True)]
Finite = Annotated[float, Field(allow_inf_nan=False, strict=True)]


def Count(**limits):
    """A strict integer (no 2.0, "2" or true) with the given bounds (ge=, le=, gt=)."""
    return Annotated[int, Field(strict=True, **limits)]


def Range(lo=None, hi=None, lo_open=True, hi_open=False, why="", unit=None, doc=""):
    """A strict finite number within the range where the model or the maneuver makes sense;
    ``why`` says what goes wrong outside it. ``unit`` (e.g. "m", "kg m^2") and ``doc`` (what
    the number is) go into the JSON Schema's description, which an editor shows on hover; the
    unit also into an error message for a value that is not a number (config/loader.py)."""
    limits = {}
    if lo is not None:
        limits["gt" if lo_open else "ge"] = lo
    if hi is not None:
        limits["lt" if hi_open else "le"] = hi
    return Annotated[float, Field(allow_inf_nan=False, strict=True, **limits,
                                  **described(unit, doc, why))]


def described(unit=None, doc="", why=""):
    """The Field arguments that document a number: a description ("trim speed, m/s; bounded:
    supercavitating flight") and, for the error messages, the unit as the JSON Schema's extra
    keyword ``unit``."""
    text = ", ".join(part for part in (doc, unit) if part)
    if why:
        text = f"{text}; bounded: {why}" if text else f"bounded: {why}"
    out = {"description": text} if text else {}
    if unit:
        out["json_schema_extra"] = {"unit": unit}
    return out


class FieldError(ValueError):
    """A model-level check that blames one field: ``loc`` is relative to the model, so the
    loader can report the line of that field instead of the line of the model."""

    def __init__(self, loc, message):
        super().__init__(message)
        self.loc = tuple(loc)


def _ordered_pair(pair):
    lo, hi = pair
    if lo > hi:
        raise ValueError(f"min {lo:g} is above max {hi:g} (allowed: [min, max] with min <= max)")
    return pair


def _first_not_increasing(values):
    """Index of the first value that is not above its predecessor, or None."""
    return next((i for i in range(1, len(values)) if not values[i] > values[i - 1]), None)


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Inertia(Strict):
    """Principal moments of inertia about the CG, kg m^2 (body axes are principal)."""

    # a torpedo-sized body (the model's fin, cavity and planing terms are for one)
    xx: Range(0, 1e6, unit="kg m^2", doc="roll moment of inertia")
    yy: Range(0, 1e6, unit="kg m^2", doc="pitch moment of inertia")
    zz: Range(0, 1e6, unit="kg m^2", doc="yaw moment of inertia")


class Cavitator(Strict):
    # smaller than the hull: checked in Vehicle
    diameter: Range(0, 1, unit="m", doc="cavitator disk diameter")
    from_nose: Range(0, 20, lo_open=False, unit="m", doc="cavitator station aft of the nose") \
        = 0.0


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
            raise ValueError(f"needs at least 4 points for a cubic spline, got {len(grid)} "
                             f"(allowed: 4 or more strictly increasing values)")
        i = _first_not_increasing(grid)
        if i is not None:
            raise ValueError(f"must be strictly increasing, but item {i} ({grid[i]:g}) follows "
                             f"{grid[i - 1]:g}")
        return grid

    @field_validator("immersion")
    @classmethod
    def _unit_range(cls, grid):
        if grid[0] > 0 or grid[-1] < 1:
            raise ValueError(f"must cover the immersion range [0, 1], got [{grid[0]:g}, "
                             f"{grid[-1]:g}] (allowed: first <= 0, last >= 1)")
        return grid

    @model_validator(mode="after")
    def _shapes(self):
        want = (len(self.alpha_deg), len(self.immersion))
        for name in ("axial", "normal", "side"):
            values = getattr(self, name)
            if values is None:
                continue
            if len(values) != want[0]:
                raise FieldError((name,), f"has {len(values)} rows, allowed: {want[0]} rows "
                                 f"(one per alpha_deg value) of {want[1]} columns (immersion)")
            for i, row in enumerate(values):
                if len(row) != want[1]:
                    raise FieldError((name, i), f"row has {len(row)} values, allowed: "
                                     f"{want[1]} (one per immersion value)")
        return self


class LinearFinModel(Strict):
    normal_slope: Range(0, unit="1/rad", doc="normal force slope per unit immersion")
    axial: Range(0, lo_open=False, doc="axial force coefficient per unit immersion")


class FinCoefficients(Strict):
    model: Literal["table", "linear"] = "table"
    table: FinTable | None = None  # in YAML a file name (resolved by the loader) or inline
    linear: LinearFinModel | None = None
    # singular values of the spline coefficients below this (relative) are dropped: see
    # TableFinCoefficients; raise it (e.g. 1e-6) to speed up a noisy measured table
    rank_tolerance: Annotated[float, Field(gt=0, lt=1, strict=True)] = 1e-10

    @model_validator(mode="after")
    def _has_data(self):
        if self.model == "table" and self.table is None:
            raise FieldError(("table",), "required by model 'table' (allowed: a file name or "
                             "an inline table)")
        if self.model == "linear" and self.linear is None:
            raise FieldError(("linear",), "required by model 'linear' (allowed: a mapping "
                             "{normal_slope, axial})")
        return self


class Fin(Strict):
    name: str
    roll_deg: Range(unit="deg", doc="span axis angle from b2 towards b3")
    mixing: dict[str, Finite]  # control name -> gain, deflection = sum(gain * control)


class Fins(Strict):
    span: Range(0, 2, unit="m", doc="fin span")
    root_from_nose: Range(0, 20, unit="m", doc="fin root station aft of the nose")
    coefficients: FinCoefficients
    layout: list[Fin] = Field(min_length=1)

    @model_validator(mode="after")
    def _unique_names(self):
        seen = {}
        for i, fin in enumerate(self.layout):
            if fin.name in seen:
                raise FieldError(("layout", i, "name"), f"fin name '{fin.name}' is already used "
                                 f"by layout.{seen[fin.name]} (allowed: unique names)")
            seen[fin.name] = i
        return self


class Planing(Strict):
    enabled: bool = True
    viscous: bool = True
    activation_width: Range(0, unit="m", doc="half-width of the smooth onset at h_p = 0") \
        = 1e-3
    max_wetted_length: Range(0, unit="m", doc="cap of the wetted length when aligned") = 1.0
    # m; None: the transom offset as the spec writes it; a number: smoothed over it, taken
    # from the perpendicular vector (model/planing.py contact_geometry, docs/model-choices.md)
    offset_smoothing: Range(0, 1e-3, why="beyond 1 mm it moves h_p where contact happens",
                            unit="m", doc="smoothing of the transom offset") | None = None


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
            raise ValueError("give either min/max/rate (SI) or min_deg/max_deg/rate_deg, "
                             "not both and not neither")
        lo, hi, _ = self.si()
        if lo is None or hi is None:
            which = "min" if lo is None else "max"
            if deg[0] is not None or deg[1] is not None or deg[2] is not None:
                which += "_deg"
            raise FieldError((which,), "required: an actuator needs both a minimum and a maximum")
        if not lo < hi:
            lo_name, hi_name = ("min_deg", "max_deg") if self.min_deg is not None else ("min", "max")
            lo_v, hi_v = getattr(self, lo_name), getattr(self, hi_name)
            raise FieldError((lo_name,), f"{lo_name} {lo_v:g} is not below {hi_name} {hi_v:g} "
                             f"(allowed: min < max; hold a control with fixed_controls)")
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
    # a torpedo-sized body: the cavity, fin and planing models are for slender bodies of a
    # few metres (Table 1 of the paper: 4 m, 0.2 m, 150 kg)
    length: Range(0, 20, unit="m", doc="body length")
    diameter: Range(0, 2, unit="m", doc="hull (cylinder) diameter")
    mass: Range(0, 1e5, unit="kg")
    cg_from_nose: Range(0, 20, unit="m", doc="centre of gravity aft of the nose")
    inertia: Inertia
    thrust_from_nose: Range(0, 20, unit="m", doc="thrust point on the axis, aft of the nose")
    cavitator: Cavitator
    fins: Fins
    planing: Planing = Planing()
    actuators: dict[str, Actuator]

    @model_validator(mode="after")
    def _geometry(self):
        for name in ("cg_from_nose", "thrust_from_nose"):
            value = getattr(self, name)
            if not value <= self.length if name == "thrust_from_nose" else not value < self.length:
                raise FieldError((name,), f"{value:g} is not on the body (allowed: 0 < {name} "
                                 f"{'<=' if name == 'thrust_from_nose' else '<'} length = "
                                 f"{self.length:g})")
        if not self.cavitator.from_nose < self.length:
            raise FieldError(("cavitator", "from_nose"), f"{self.cavitator.from_nose:g} is not on "
                             f"the body (allowed: 0 <= from_nose < length = {self.length:g})")
        if not self.fins.root_from_nose <= self.length:
            raise FieldError(("fins", "root_from_nose"), f"{self.fins.root_from_nose:g} is behind "
                             f"the transom (allowed: 0 < root_from_nose <= length = "
                             f"{self.length:g})")
        if not self.diameter < self.length:
            raise FieldError(("diameter",), f"{self.diameter:g} is not below length "
                             f"{self.length:g} (allowed: a slender body, diameter < length)")
        mixing = [c for f in self.fins.layout for c in f.mixing]
        for i, fin in enumerate(self.fins.layout):
            for c in fin.mixing:
                if c in ("thrust", "cavitator"):
                    raise FieldError(("fins", "layout", i, "mixing", c), f"'{c}' is not a fin "
                                     f"control (allowed: names other than thrust and cavitator)")
        needed = ["thrust", "cavitator"] + [c for i, c in enumerate(mixing) if c not in mixing[:i]]
        for name in self.actuators:
            if name not in needed:
                import difflib

                hint = difflib.get_close_matches(name, needed, n=1)
                extra = f"did you mean '{hint[0]}'?" if hint else f"allowed: {', '.join(needed)}"
                raise FieldError(("actuators", name), f"unknown control '{name}' drives nothing "
                                 f"({extra}; fin controls are the names in fins.layout mixing)")
        missing = [c for c in needed if c not in self.actuators]
        if missing:
            raise FieldError(("actuators",), f"missing limits for control(s) "
                             f"{', '.join(missing)} (allowed: one entry per control: "
                             f"{', '.join(needed)})")
        return self


class Ventilation(Strict):
    """The control 'ventilation' (cavity_pressure: ventilated): the gas volume flow Q blown
    into the cavity, m^3/s at cavity pressure, with its bounds and rate bound, and the
    leakage law's gamma (model/cavitation.py; recalled from Semenenko 2001, not checked
    against the primary text: docs/cavity-physics.md)."""

    min: Range(0, lo_open=False, unit="m^3/s", doc="least gas flow") = 0.0
    max: Range(0, 100, unit="m^3/s", doc="largest gas flow") = 3.0
    rate: Range(0, unit="m^3/s per s", doc="bound on the change of the gas flow") = 10.0
    leakage_coefficient: Range(0, 0.1, doc="gamma of the leakage law (0.01-0.02 in the "
                               "literature)") = 0.01

    @model_validator(mode="after")
    def _ordered(self):
        if not self.min < self.max:
            raise FieldError(("min",), f"min {self.min:g} is not below max {self.max:g} "
                             f"(allowed: 0 <= min < max)")
        return self


class Cavitation(Strict):
    """How sigma is set along a maneuver and whether the cavity remembers (issue 14;
    docs/cavity-physics.md).

    fixed:   sigma = cavitation_number everywhere (the paper's model).
    ambient: sigma = (p_atm + rho g depth - p_c) / (rho V^2 / 2) with the depth of the
             reference point (``depth`` at the start, z = 0) and the cavitator's speed; p_c is
             ``fixed`` (chosen so that the trim flies at cavitation_number) or ``ventilated``
             (the control 'ventilation'; the trim flies at cavitation_number with the flow
             the leakage law asks for). A path constraint keeps sigma in [sigma_min,
             sigma_max], where the vehicle is supercavitating and the laws hold.
    """

    model: Literal["fixed", "ambient"] = "fixed"
    cavity_pressure: Literal["fixed", "ventilated"] = "fixed"
    # the cavity's memory: quasi_steady (the paper's: the axis follows the cavitator's present
    # velocity) or delayed (each section stays where, and as, it was formed; needs the radau
    # transcription for the maneuver's own solves)
    memory: Literal["quasi_steady", "delayed"] = "quasi_steady"
    # the cavity's buoyancy: none (the paper's) or impulse (each section rises with its age,
    # Logvinovich's impulse estimate: about 7 mm at the transom at 85 m/s, sigma 0.02;
    # docs/cavity-physics.md section 5), with any sigma model
    buoyancy: Literal["none", "impulse"] = "none"
    depth: Range(0, 1000, lo_open=False, unit="m", doc="depth of the trimmed flight") = 20.0
    # m of water that an ambient-sigma plan keeps above the CG (a bound on z): nearer the
    # surface the cavity would be vented by the atmosphere, which no law here describes (a
    # choice: ~20 cavity diameters, where the free surface's effect on the cavity is small)
    min_submergence: Range(0, 1000, lo_open=False, unit="m",
                           doc="water kept above the CG by an ambient-sigma plan") = 5.0
    atmospheric_pressure: Range(5e4, 2e5, unit="Pa") = 101325.0
    vapour_pressure: Range(0, 2e4, lo_open=False, unit="Pa", doc="2339 Pa: water at 20 C") \
        = 2339.0
    sigma_min: Range(0, 0.1, doc="least cavitation number along the plan") = 0.01
    sigma_max: Range(0, 0.1, doc="largest cavitation number along the plan") = 0.025
    ventilation: Ventilation = Ventilation()

    @model_validator(mode="after")
    def _ordered(self):
        if not self.sigma_min < self.sigma_max:
            raise FieldError(("sigma_min",), f"sigma_min {self.sigma_min:g} is not below "
                             f"sigma_max {self.sigma_max:g} (allowed: sigma_min < sigma_max)")
        if self.model == "ambient" and not self.min_submergence < self.depth:
            raise FieldError(("min_submergence",), f"{self.min_submergence:g} m is not less "
                             f"than the trim's depth {self.depth:g} m (allowed: "
                             f"0 <= min_submergence < depth)")
        if not self.vapour_pressure < self.atmospheric_pressure:
            raise FieldError(("vapour_pressure",), f"{self.vapour_pressure:g} Pa is not below "
                             f"the atmospheric pressure {self.atmospheric_pressure:g} Pa")
        return self

    @property
    def ventilated(self):
        return self.model == "ambient" and self.cavity_pressure == "ventilated"

    @property
    def highest_z(self):
        """The highest CG position z (up, 0 at ``depth``) a plan may reach with sigma from
        depth (None with a fixed sigma: the surface is not in the model)."""
        return self.depth - self.min_submergence if self.model == "ambient" else None


class Environment(Strict):
    water_density: Range(500, 2000, unit="kg/m^3", doc="water density (1000 fresh, 1025 sea)")
    gravity: Range(1, 30, unit="m/s^2")
    kinematic_viscosity: Range(0, 1e-3, unit="m^2/s", doc="kinematic viscosity (water ~1e-6)")
    # sigma, fixed. The Garabedian / Munzer-Reichardt cavity holds for small sigma (slender
    # cavities, sigma << 1); above 0.1 the cavity is not slender. Whether the cavity encloses
    # the body at this sigma depends on the vehicle: checked in config/loader.py (the Table 1
    # vehicle is covered only for sigma below about 0.0286).
    cavitation_number: Range(0, 0.1, why="a slender supercavity",
                             doc="cavitation number sigma of the trim")
    cavitator_drag_coefficient: Range(0, 2, doc="C_D0 of the cavitator at sigma = 0 (0.82 for "
                                      "a disk)")
    cavitation: Cavitation = Cavitation()

    @model_validator(mode="after")
    def _trim_sigma_in_range(self):
        c = self.cavitation
        if c.model == "ambient" and not c.sigma_min <= self.cavitation_number <= c.sigma_max:
            raise FieldError(("cavitation", "sigma_max" if self.cavitation_number > c.sigma_max
                              else "sigma_min"),
                             f"the trim's cavitation_number {self.cavitation_number:g} lies "
                             f"outside [sigma_min, sigma_max] = [{c.sigma_min:g}, "
                             f"{c.sigma_max:g}] (allowed: a range that contains it)")
        return self


class FinalSolve(Strict):
    """IPOPT settings of the solves that start from a neighbouring solution."""

    nlp_scaling: Literal["gradient-based", "none"] = "none"
    mu_max: Positive = 1e-3


class IpoptOptions(Strict):
    tol: Range(0, 1e-2) = 1e-8
    max_iter: Count(gt=0, le=100_000) = 500
    max_wall_time: Range(0, 86_400, unit="s", doc="wall-time budget of a solve") = 300.0
    # s of CPU time of the process (all its threads: with OpenBLAS's threads the delayed
    # intercept counted 1.45 CPU s per wall s on a quiet machine), IPOPT's max_cpu_time; None:
    # no CPU budget. For batch jobs on a shared machine, where a wall-time budget depends on
    # the load (OPENBLAS_NUM_THREADS=1 makes it count the work alone; docs/solver.md)
    max_cpu_time: Range(0, 86_400, unit="s", doc="CPU-time budget of a solve") | None = None
    print_level: Count(ge=0, le=12) = 0
    # adaptive: measured on the first dive step from the trim guess, 350 iterations instead
    # of 896 with IPOPT's default monotone strategy, same optimum
    mu_strategy: Literal["adaptive", "monotone"] = "adaptive"
    # MUMPS pivot threshold; see solve/ipopt.py for the measurement behind the default
    mumps_pivtol: Annotated[float, Field(gt=0, lt=1)] = 1e-8
    # IPOPT's own scaling of the objective and rows by their gradients, on top of the
    # transcription's (every variable and row divided by its scale)
    nlp_scaling: Literal["gradient-based", "none"] = "gradient-based"
    # largest barrier parameter of IPOPT's adaptive strategy; None: IPOPT's own rule (1000 x
    # the initial complementarity; setting any value replaces that rule)
    mu_max: Positive | None = None
    # what changes in the solves with the maneuver's transcription that start from the
    # continuation's solution (when continuation.transcription is set); see solve/ipopt.py
    final: FinalSolve = FinalSolve()
    # delayed cavity: iterations of IPOPT's limited-memory (L-BFGS) Hessian before the exact
    # one, from the quasi-steady optimum (on a refined mesh: from the coarser mesh's delayed
    # optimum) (0: the exact Hessian only). The fins' force is strongly concave in the
    # position of their delayed section, so the exact Hessian needs heavy regularization far
    # from the optimum; L-BFGS does not (run/strategies.py; measured: docs/cavity-physics.md 3.1)
    quasi_newton_first: Count(ge=0, le=100_000) = 300

    def ipopt(self):
        """The options that go to IPOPT (solve/ipopt.py ipopt_options)."""
        return self.model_dump(exclude={"final", "quasi_newton_first"})

    def for_final_solve(self):
        """The options of a solve from a neighbouring solution: ``final`` applied."""
        return {**self.ipopt(), **self.final.model_dump()}


class Trim(Strict):
    """Level steady flight at ``speed``; ``extra_condition`` makes the trim unique (spec 8)."""

    # m/s: the supercavitating speed range of the model (and the shipped maneuvers' bound
    # on u); slower, a vehicle of this size cannot keep a supercavity, faster the
    # incompressible model and the fin data leave their range
    speed: Range(40, 200, lo_open=False, why="supercavitating flight", unit="m/s",
                 doc="trim speed") = 85.0
    extra_condition: Literal["least_deflection", "least_thrust", "zero_pitch"] = "least_deflection"
    max_pitch_deg: Range(0, 90, hi_open=True, unit="deg", doc="largest trim pitch") = 15.0
    # forbid: a trim must keep the transom off the cavity wall (the maneuvers start from it and
    # their no-contact constraint holds from t = 0); allow: a planing trim is accepted
    planing: Literal["forbid", "allow"] = "forbid"
    solver: IpoptOptions = IpoptOptions(tol=1e-10)


class ModelConfig(Strict):
    vehicle: Vehicle
    environment: Environment
    trim: Trim = Trim()

    def control_names(self):
        """thrust, cavitator, then the fin-mixing controls in order of first appearance, then
        'ventilation' when the cavity is ventilated."""
        names = ["thrust", "cavitator"]
        for fin in self.vehicle.fins.layout:
            names += [c for c in fin.mixing if c not in names]
        if self.environment.cavitation.ventilated:
            names.append("ventilation")
        return names

    def control_limits(self):
        """Arrays (lower, upper, rate) in SI units, ordered as control_names()."""
        vent = self.environment.cavitation.ventilation
        lims = [(vent.min, vent.max, vent.rate) if c == "ventilation"
                else self.vehicle.actuators[c].si() for c in self.control_names()]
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
            raise ValueError("needs a min or a max (allowed keys: min, max, min_deg, max_deg)")
        if lo > hi:
            name = "min_deg" if self.min_deg is not None or self.max_deg is not None else "min"
            raise FieldError((name,), f"{name} {getattr(self, name):g} is above "
                             f"{name.replace('min', 'max')} "
                             f"{getattr(self, name.replace('min', 'max')):g} "
                             f"(allowed: min <= max)")
        return self

    def si(self):
        if self.min_deg is not None or self.max_deg is not None:
            lo = -math.inf if self.min_deg is None else math.radians(self.min_deg)
            hi = math.inf if self.max_deg is None else math.radians(self.max_deg)
            return lo, hi
        return (-math.inf if self.min is None else self.min,
                math.inf if self.max is None else self.max)


class EventBound(QuantityBound):
    s: Annotated[float, Field(ge=0, le=1, strict=True,
                              description="normalized time t / T of the event")]


class Grid(Strict):
    # at least 3 (2 Radau intervals came out infeasible for the 50 m dive, 3 refined into a
    # plan that flies, measured); at most 1000 (the NLP of 20000 did not finish a step in 2
    # minutes; the mesh refinement adds intervals where they are needed)
    intervals: Count(ge=3, le=1000) = 80
    spacing: Literal["uniform", "geometric"] = "uniform"
    # geometric: each step is ratio x the previous one (beyond [0.5, 2] the last interval
    # is hundreds of times the first)
    ratio: Range(0.5, 2, lo_open=False) = 1.0
    nodes: list[Finite] | None = None  # explicit normalized nodes 0 = s_0 < ... < s_n = 1

    @field_validator("nodes")
    @classmethod
    def _nodes(cls, nodes):
        if nodes is None:
            return nodes
        if len(nodes) < 3:
            raise ValueError(f"needs at least 3 nodes, got {len(nodes)} (allowed: "
                             f"0 = s_0 < s_1 < ... < s_n = 1, n >= 2)")
        if abs(nodes[0]) > 1e-12 or abs(nodes[-1] - 1) > 1e-12:
            raise ValueError(f"must start at 0 and end at 1, got {nodes[0]:g} .. {nodes[-1]:g}")
        i = _first_not_increasing(nodes)
        if i is not None:
            raise ValueError(f"must be strictly increasing, but item {i} ({nodes[i]:g}) follows "
                             f"{nodes[i - 1]:g}")
        return nodes

    @model_validator(mode="after")
    def _geometric(self):
        if self.spacing == "uniform" and self.ratio != 1.0:
            raise FieldError(("ratio",), f"{self.ratio:g} has no effect with uniform spacing "
                             f"(allowed: spacing: geometric, or no ratio)")
        if self.nodes is not None and "intervals" in self.model_fields_set \
                and self.intervals != len(self.nodes) - 1:
            raise FieldError(("intervals",), f"{self.intervals} does not match the "
                             f"{len(self.nodes)} nodes given (allowed: len(nodes) - 1, or "
                             f"leave intervals out)")
        return self


class FinalTime(Strict):
    # s; the maneuvers last seconds (the 180 deg intercept 18 s), at most ten minutes
    min: Range(0, 600, unit="s", doc="shortest final time") = 0.1
    max: Range(0, 600, unit="s", doc="longest final time") = 60.0
    guess: Range(0, 600, unit="s", doc="final time of the trim guess") = 1.0

    @model_validator(mode="after")
    def _order(self):
        if self.min > self.max:
            raise FieldError(("min",), f"{self.min:g} is above max {self.max:g} "
                             f"(allowed: min <= max)")
        if not self.min <= self.guess <= self.max:
            raise FieldError(("guess",), f"{self.guess:g} is outside [min, max] = "
                             f"[{self.min:g}, {self.max:g}]")
        return self


class Cost(Strict):
    """J = time_weight * T^2 + rate_weight * integral of the normalized control rates squared
    (+ ventilation_weight * integral of Q / Q_max when the cavity is ventilated)."""

    # weights of T^2 and of the rate integral; beyond 1e6 the other term no longer counts
    time_weight: Range(0, 1e6, lo_open=False) = 1.0
    rate_weight: Range(0, 1e6, lo_open=False) = 0.01  # the paper's alpha = 1/100
    # weight of the ventilation gas, integral of Q / Q_max dt (a ventilated cavity only): a
    # choice. Measured on the 10 m dive: 0.1 leaves the gas nearly free and IPOPT wanders
    # (not converged in 1000 iterations, 35 s); 1.0 converges in 38 iterations (0.7 s)
    ventilation_weight: Range(0, 1e6, lo_open=False) = 1.0


class NoContact(Strict):
    """Keep the afterbody off the cavity wall (off by default, as in the paper).

    clearance: transom immersion h_p <= -margin (m); with margin >= planing.activation_width
               the planing force is exactly zero along the whole trajectory.
    angle:     alpha_p <= alpha_p_critical - margin_deg.
    """

    enabled: bool = False
    kind: Literal["clearance", "angle"] = "clearance"
    margin: Range(0, lo_open=False, unit="m", doc="clearance kept, kind 'clearance'") = 0.002
    margin_deg: Range(0, lo_open=False, unit="deg", doc="angle kept, kind 'angle'") = 0.0


class Verification(Strict):
    """The plan is flown with its stored controls (CVODES at ``tol``) and must stay within
    these distances of the planned trajectory at every state point (README: "Plans that
    fly"); a converged plan that does not is not a result (exit code 5)."""

    tol: Annotated[float, Field(gt=0, le=1e-3, strict=True)] = 1e-9  # integrator tolerance
    position: Range(0, 100, unit="m", doc="flown position error allowed") = 0.05
    attitude_deg: Range(0, 90, unit="deg", doc="rotation between flown and planned "
                        "attitude allowed") = 0.2
    velocity: Range(0, 50, unit="m/s", doc="body velocity error allowed") = 0.05
    rate: Range(0, 50, unit="rad/s", doc="body rate error allowed") = 0.05
    # how far the flight's sigma may leave [sigma_min, sigma_max] (a plan may ride the band's
    # edge: its flight then leaves it by the flight's own error, ~1e-6 on the ventilated dive)
    sigma: Range(0, 0.1, lo_open=False) = 5e-4

    def tolerances(self):
        from supercav_cli.problem.acceptance import Tolerances

        return Tolerances(position=self.position, attitude_deg=self.attitude_deg,
                          velocity=self.velocity, rate=self.rate)


DEFAULT_DEGREE = 3  # Radau collocation points per interval (see docs/solver.md)


class Transcription(Strict):
    """The scheme that transcribes the dynamics (solve/schemes/): radau (Legendre-Gauss-Radau
    collocation, L-stable; the default), or the paper's midpoint rule, or trapezoidal.
    ``degree``: Radau collocation points per interval (one number, or one per interval).
    ``controls``: linear (continuous actuator positions, rate constant per interval; Radau's
    default) or constant per interval (the only choice of the one-step schemes)."""

    scheme: str = "radau"
    degree: Count(ge=1, le=12) | list[Count(ge=1, le=12)] | None = None  # radau default 3
    controls: Literal["linear", "constant"] | None = None

    @model_validator(mode="before")
    @classmethod
    def _shorthand(cls, data):
        return {"scheme": data} if isinstance(data, str) else data

    @model_validator(mode="after")
    def _scheme(self):
        from supercav_cli.solve.schemes import SCHEMES

        if self.scheme not in SCHEMES:
            import difflib

            hint = difflib.get_close_matches(self.scheme, list(SCHEMES), n=1)
            raise FieldError(("scheme",), f"unknown scheme '{self.scheme}' ("
                             f"{f'did you mean {hint[0]!r}?; ' if hint else ''}allowed: "
                             f"{', '.join(SCHEMES)})")
        cls = SCHEMES[self.scheme]
        if not cls.uses_degrees and self.degree not in (None, 1):
            raise FieldError(("degree",), f"the {self.scheme} rule has no degree (allowed: "
                             f"leave it out, or use scheme: radau)")
        if self.controls is not None and self.controls not in cls.control_layouts:
            raise FieldError(("controls",), f"'{self.controls}' is not available with "
                             f"{self.scheme} (allowed: {', '.join(cls.control_layouts)})")
        return self

    @property
    def control_layout(self):
        from supercav_cli.solve.schemes import SCHEMES

        return self.controls or SCHEMES[self.scheme].control_layouts[0]

    def degrees(self, intervals):
        """The degree of every interval (1 for the one-step schemes)."""
        from supercav_cli.solve.schemes import SCHEMES

        if not SCHEMES[self.scheme].uses_degrees:
            return [1] * intervals
        if isinstance(self.degree, list):
            return list(self.degree)
        return [self.degree or DEFAULT_DEGREE] * intervals

    def label(self):
        from supercav_cli.solve.schemes import SCHEMES

        if not SCHEMES[self.scheme].uses_degrees:
            return self.scheme
        degree = self.degree or DEFAULT_DEGREE
        if isinstance(degree, list):
            degree = f"{min(degree)}-{max(degree)}"
        return f"{self.scheme} degree {degree}, {self.control_layout} controls"


class MeshRefinement(Strict):
    """Re-solve on refined meshes until the plan flies (solve/refine.py). Each interval is
    flown alone from its planned start; one whose error is above ``tolerance`` times the
    verification tolerances gets a higher degree (up to max_degree) or is split into
    intervals of min_degree."""

    max_refinements: Count(ge=0, le=20) = 5  # 0: never refine
    tolerance: Annotated[float, Field(gt=0, le=1, strict=True)] = 0.1
    min_degree: Count(ge=1, le=12) = 3
    max_degree: Count(ge=1, le=12) = 3  # equal to min_degree: split only (h refinement)
    max_intervals: Count(ge=3, le=2000) = 400

    @model_validator(mode="after")
    def _degrees(self):
        if self.max_degree < self.min_degree:
            raise FieldError(("max_degree",), f"{self.max_degree} is below min_degree "
                             f"{self.min_degree} (allowed: max_degree >= min_degree)")
        return self


class Continuation(Strict):
    first_step: Positive  # size of the first step from trim (m for dives, deg for turns)
    step: Positive  # size of the following steps
    min_step: Positive  # give up when a failed step has been halved below this
    # The steps may be solved with a cheaper transcription (e.g. the midpoint rule on fewer
    # intervals); the target value is then solved with the maneuver's own transcription from
    # that solution. None: the steps use the maneuver's transcription and grid.
    transcription: Transcription | None = None
    intervals: Count(ge=3, le=1000) | None = None  # default: grid.intervals

    @model_validator(mode="after")
    def _order(self):
        if self.min_step > min(self.first_step, self.step):
            raise FieldError(("min_step",), f"{self.min_step:g} exceeds first_step or step "
                             f"(allowed: min_step <= min(first_step, step) = "
                             f"{min(self.first_step, self.step):g})")
        return self


class CompiledCode(Strict):
    """C code generation of the transcription's block functions, cached on disk (see
    solve/compiled.py): ~1 s of gcc once per model and block kind, then a 5-10x faster
    Hessian. Skipped when no C compiler is found or SUPERCAV_COMPILE=0."""

    enabled: bool = True
    flags: tuple[str, ...] = ("-O0",)  # -O1 evaluates ~1.5x faster but compiles ~8x longer


class ManeuverBase(Strict):
    """What every maneuver file has; a family (supercav_cli/families/) adds ``family`` (a
    Literal of its name) and its own section, e.g. ``dive: {depth: 50}``."""

    description: str = ""
    grid: Grid = Grid()
    transcription: Transcription = Transcription()
    final_time: FinalTime = FinalTime()
    cost: Cost = Cost()
    actuators: dict[str, Actuator] = {}  # override the vehicle's limits for this maneuver
    fixed_controls: dict[str, Finite] = {}  # SI values held constant over the maneuver
    # path bounds on states (SI), [min, max]
    state_bounds: dict[str, Annotated[tuple[Finite, Finite], AfterValidator(_ordered_pair)]] = {}
    path: list[QuantityBound] = []
    events: list[EventBound] = []
    integrals: list[QuantityBound] = []
    terminal: list[QuantityBound] = []
    no_contact: NoContact = NoContact()
    continuation: Continuation
    solver: IpoptOptions = IpoptOptions(tol=1e-8, max_iter=1000)
    compiled_code: CompiledCode = CompiledCode()
    verification: Verification = Verification()
    mesh: MeshRefinement = MeshRefinement()

    primary_field: ClassVar[str] = ""  # the field of the family's section it continues over

    @property
    def section(self):
        """The family's own section (its target)."""
        return getattr(self, self.family)

    def section_value(self):
        """The value of the family's own parameter (the depth of a dive, ...)."""
        return getattr(self.section, self.primary_field)

    @model_validator(mode="after")
    def _degrees_match_the_grid(self):
        degree = self.transcription.degree
        if isinstance(degree, list) and self.grid.nodes is None \
                and len(degree) != self.grid.intervals:
            raise FieldError(("transcription", "degree"), f"{len(degree)} degrees for "
                             f"{self.grid.intervals} intervals (allowed: one degree, or one "
                             f"per interval of grid)")
        return self
