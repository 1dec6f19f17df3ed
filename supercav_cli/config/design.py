"""The design file of `supercav design` (docs/design.md): which numbers of the vehicle the
optimizer may change, which maneuvers the vehicle must fly, what is minimized and what a
design must keep.

    config: default.yaml                  # the baseline model config (shipped name or path)
    variables:
      - {key: vehicle.fins.span, min: 0.2, max: 0.3}          # m
      - {key: vehicle.actuators.thrust.max, min: 30000.0, max: 36000.0}   # N
    mission:
      - {maneuver: dive.yaml, set: {dive.depth: 20.0}, weight: 1.0}
    objective: {trim_thrust_weight: 0.0}  # s per kN of trim thrust, added to the durations
    constraints: {min_cruise_margin: 0.2}

A variable's key is a dotted path of the model config (as `supercav configs copy` writes it);
min == max holds it at that value.
"""

from typing import Literal

from pydantic import Field, model_validator

from supercav_cli.config.schema import Count, FieldError, Finite, NonNegative, Positive, Range, \
    Strict


class DesignVariable(Strict):
    """One number of the model config that the optimizer may change, in the file's units."""

    key: str = Field(description="dotted key of the model config, e.g. vehicle.fins.span")
    min: Finite
    max: Finite
    scale: Positive | None = Field(None, description="typical size of a change (default: "
                                   "max - min, or 1 % of |min| when min == max)")

    @model_validator(mode="after")
    def _ordered(self):
        if self.min > self.max:
            raise FieldError(("min",), f"min {self.min:g} is above max {self.max:g} (allowed: "
                                       f"min <= max; min == max holds the value)")
        return self

    def typical_step(self):
        if self.scale is not None:
            return self.scale
        return self.max - self.min if self.max > self.min else max(abs(self.min) * 0.01, 1e-9)

    @property
    def fixed(self):
        return self.min == self.max


class Leg(Strict):
    """One maneuver of the mission, flown by the design from its own trim."""

    maneuver: str = Field(description="maneuver file: a shipped name (dive.yaml) or a path, "
                          "relative to the design file")
    name: str | None = Field(None, pattern=r"^[A-Za-z][A-Za-z0-9_-]*$",
                             description="group name in the result (default: the family, "
                             "numbered when repeated)")
    set: dict[str, Finite] = Field({}, description="dotted maneuver-file keys replaced, e.g. "
                                   "{dive.depth: 20.0}")
    weight: Positive = Field(1.0, description="weight of the duration in the objective")


class Objective(Strict):
    """J = sum of weight * duration (s) over the mission + trim_thrust_weight * trim thrust
    (kN) at cruise."""

    trim_thrust_weight: NonNegative = Field(0.0, description="s per kN of trim thrust")


class DesignConstraints(Strict):
    """What every design must keep at its trim (unset: not asked)."""

    min_cruise_margin: Range(0, 1, lo_open=False, hi_open=True,
                             doc="1 - alpha_p / alpha_p_critical at trim") | None = None
    min_fin_immersion: Range(0, 1, lo_open=False, doc="wetted fraction of the span of the "
                             "least immersed fin at trim") | None = None
    min_cavity_clearance: Range(0, 1, lo_open=False, unit="m", doc="cavity radius at the "
                                "transom minus the hull radius, straight flight") | None = None
    max_trim_thrust: Positive | None = Field(None, description="N, thrust at trim")


class Optimizer(Strict):
    """The outer loop (design/optimize.py): SciPy's SLSQP over the scaled variables."""

    max_iterations: Count(ge=0, le=200) = Field(
        20, description="SLSQP iterations (0: evaluate and verify the start only)")
    tolerance: Range(0, 1e-1, doc="on the objective, relative to the baseline's") = 1e-5
    step: Range(0, 1e-1, doc="finite-difference step, a fraction of each variable's scale") \
        = 1e-3


class MonteCarlo(Strict):
    """Each leg's plan of both vehicles flown in a `supercav fly` scenario (docs/fly.md): a
    design that only wins in the nominal world is not a better design."""

    scenario: str = Field("dispersed.yaml", description="fly scenario: a shipped name or a "
                          "path relative to the design file")
    runs: Count(ge=1, le=10000) = Field(20, description="runs per leg and vehicle")
    # the fly controllers (config/scenario.CONTROLLERS, a sibling layer; tests/unit/test_design)
    controller: Literal["open-loop", "lqr", "lqr-water", "replan"] = "lqr"
    seed: Count(ge=0) = 0


class Design(Strict):
    description: str = ""
    config: str | None = Field(None, description="baseline model config (default: the "
                               "shipped default.yaml), relative to the design file")
    variables: list[DesignVariable] = Field(min_length=1)
    mission: list[Leg] = Field(min_length=1)
    objective: Objective = Objective()
    constraints: DesignConstraints = DesignConstraints()
    optimizer: Optimizer = Optimizer()
    monte_carlo: MonteCarlo | None = Field(None, description="fly both vehicles' plans in a "
                                           "scenario (unset: not flown)")

    @model_validator(mode="after")
    def _distinct(self):
        keys = [v.key for v in self.variables]
        for i, key in enumerate(keys):
            if key in keys[:i]:
                raise FieldError(("variables", i, "key"), f"'{key}' is named twice "
                                 f"(allowed: each key once)")
        names = self.leg_names()
        for i, name in enumerate(names):
            if name in names[:i]:
                raise FieldError(("mission", i, "name"), f"two legs are named '{name}' "
                                 f"(allowed: distinct names)")
        return self

    def leg_names(self):
        """Each leg's group name: its own, or its maneuver file's stem, numbered when the
        stem repeats (dive, dive_2)."""
        stems = [leg.name or leg.maneuver.rsplit("/", 1)[-1].removesuffix(".yaml")
                 for leg in self.mission]
        out = []
        for i, stem in enumerate(stems):
            n = stems[:i].count(stem)
            out.append(stem if n == 0 or self.mission[i].name else f"{stem}_{n + 1}")
        return out


__all__ = ["Count", "Design", "DesignConstraints", "DesignVariable", "Leg", "MonteCarlo",
           "Objective", "Optimizer"]
