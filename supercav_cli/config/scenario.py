"""The scenario of `supercav fly`: the world a stored plan is flown in (docs/fly.md).

Every number of the truth model is either fixed (a bare number) or drawn once per run from a
stated distribution:

    mass_scale: 1.02                                   # fixed
    mass_scale: {normal: 1.0, three_sigma: 0.03}       # mean 1, 3-sigma 0.03
    mass_scale: {normal: 1.0, three_sigma: 0.03, truncate: 3.0}   # cut at +-3 sigma
    mass_scale: {uniform: [0.97, 1.03]}

Scales multiply the model config's value (1: the plan's own model); offsets add to it (0).
"""

from typing import Annotated, ClassVar, Literal, Union

from pydantic import Discriminator, Field, Tag, model_validator

from supercav_cli.config.schema import Count, FieldError, Finite, NonNegative, Range, Strict


class Normal(Strict):
    normal: Finite  # the mean
    three_sigma: NonNegative
    truncate: Range(0, 10, doc="cut at this many sigmas (none: not truncated)") | None = None


class Uniform(Strict):
    uniform: tuple[Finite, Finite]  # [low, high]

    @model_validator(mode="after")
    def _ordered(self):
        lo, hi = self.uniform
        if lo > hi:
            raise FieldError(("uniform",), f"low {lo:g} is above high {hi:g} (allowed: "
                                           f"[low, high] with low <= high)")
        return self


def _kind(value):
    """Which form of a draw a value is: a mapping names its distribution by its key (the
    tags are no keys of the data, so that an error names the field's own path)."""
    if isinstance(value, dict):
        return "uniform draw" if "uniform" in value else "normal draw"
    return {Normal: "normal draw", Uniform: "uniform draw"}.get(type(value), "fixed value")


Draw = Annotated[Union[Annotated[Finite, Tag("fixed value")],
                       Annotated[Normal, Tag("normal draw")],
                       Annotated[Uniform, Tag("uniform draw")]], Discriminator(_kind)]


def mean(draw):
    """The nominal value of a draw (the fixed value, the normal's mean, the uniform's
    midpoint)."""
    if isinstance(draw, Normal):
        return draw.normal
    if isinstance(draw, Uniform):
        return 0.5 * sum(draw.uniform)
    return float(draw)


class TruthParameters(Strict):
    """The truth model's numbers against the plan's model config."""

    fin_force_scale: Draw = 1.0  # x every fin force coefficient (table or linear)
    cavitator_drag_scale: Draw = 1.0  # x C_D0 of the cavitator
    mass_scale: Draw = 1.0  # x the vehicle's mass
    inertia_scale: Draw = 1.0  # x each principal moment of inertia
    cg_shift: Draw = Field(0.0, description="the CG moved aft (+) or forward (-) of the model "
                           "config's, m")
    sigma_scale: Draw = 1.0  # x the cavitation number (the cavity pressure off)
    thrust_efficiency: Draw = 1.0  # x the commanded thrust

    NAMES: ClassVar[tuple] = ("fin_force_scale", "cavitator_drag_scale", "mass_scale", "inertia_scale",
             "cg_shift", "sigma_scale", "thrust_efficiency")


class Physics(Strict):
    """Truth-model physics the plan may not have used. ``sigma``: ``as_plan``, or
    ``ambient``: sigma from depth and speed with a fixed cavity pressure (the trim at the
    configured sigma; environment.cavitation's depth, pressures and band) for a plan made with
    sigma fixed. ``cavity``, ``gas``: see below."""

    sigma: Literal["as_plan", "ambient"] = "as_plan"
    # the cavity: as_plan (a plan made with the delayed cavity flies in it, the others in the
    # quasi-steady one), or delayed (Logvinovich's delayed cavity whatever the plan used: a
    # delay-differential flight by RK4 in 0.5 ms steps, fly/delayed.py)
    cavity: Literal["as_plan", "delayed"] = "as_plan"
    # the ventilated cavity's gas: as_plan (sigma follows the gas flow at once) or inventory
    # (sigma a state of the gas balance, model/gas.py: the gas takes time to fill the cavity);
    # inventory needs a plan with a ventilated cavity
    gas: Literal["as_plan", "inventory"] = "as_plan"
    # with gas: inventory, the gas the vehicle carries (kg; unset: its mass stays constant):
    # the vehicle's mass falls by the gas blown, the flow stops when the supply is used up
    gas_supply: Range(0, 1000, unit="kg", doc="gas carried at the start") | None = None


class Current(Strict):
    """A uniform current of the water (inertial frame, z up), steady plus a random walk."""

    speed: Draw = Field(0.0, description="horizontal current, m/s")
    direction_deg: Draw = Field(0.0, description="the direction it flows to, from e1 towards "
                                "e2, deg")
    vertical: Draw = Field(0.0, description="upward current, m/s")
    random_walk: Range(0, 10, lo_open=False, unit="m/s per sqrt(s)", doc="each axis") = 0.0


class InitialErrors(Strict):
    """3-sigma errors of the initial state, each axis drawn normally."""

    position: Range(0, 100, lo_open=False, unit="m") = 0.0
    attitude_deg: Range(0, 30, lo_open=False, unit="deg") = 0.0
    velocity: Range(0, 20, lo_open=False, unit="m/s", doc="body axes") = 0.0
    rate: Range(0, 5, lo_open=False, unit="rad/s") = 0.0


class Actuators(Strict):
    """Between a command and the fin, cavitator and thrust: a first-order lag, a dead time,
    and the model config's position and rate limits as hard saturation."""

    time_constant: Range(0, 1, lo_open=False, unit="s",
                         doc="first-order lag (0: the command is the position)") = 0.0
    dead_time: Range(0, 1, lo_open=False, unit="s",
                     doc="rounded up to controller samples") = 0.0
    saturation: bool = True  # position limits (and rate limits, with a lag)
    # lead: the feedforward commands the plan's controls ahead of the lag, u + time_constant
    # u' (the lag's inverse: the plan's controls are known ahead), so that a lagged actuator
    # takes the plan's positions, as the trackers' model of the lag assumes (fly/lqr.py);
    # false: it commands the plan's controls, which the actuator then follows late.
    # Measured in dispersed.yaml, 100 runs of the 90 deg margin turn: the LQR meets 91
    # instead of 76, lqr-water's worst heading error 0.15 instead of 0.99 deg (docs/fly.md)
    lead: bool = True


class SensorErrors(Strict):
    position: Range(0, 100, lo_open=False, unit="m") = 0.0
    attitude_deg: Range(0, 30, lo_open=False, unit="deg") = 0.0
    velocity: Range(0, 20, lo_open=False, unit="m/s") = 0.0
    rate: Range(0, 5, lo_open=False, unit="rad/s") = 0.0


class Sensors(Strict):
    """The measured state: the true one plus white noise (1 sigma, every sample) and a bias
    (3 sigma, drawn per run), read at the controller's rate."""

    rate_hz: Range(1, 10000, lo_open=False, unit="Hz", doc="sample rate") = 100.0
    noise: SensorErrors = SensorErrors()
    bias: SensorErrors = SensorErrors()


class LqrWeights(Strict):
    """Bryson's rule: the largest acceptable tracking error and control correction."""

    position: Range(0, 1e3, unit="m") = 0.5
    attitude_deg: Range(0, 90, unit="deg") = 1.0
    # m/s: loose, so that the velocity over ground that a current offsets is not fought
    # with sideslip against the water (which tilts the cavity onto the transom)
    velocity: Range(0, 100, unit="m/s") = 2.0
    rate: Range(0, 100, unit="rad/s") = 0.2
    control_fraction: Range(0, 10, doc="fraction of each control's range") = 0.25
    final_factor: Range(0, 1e6, lo_open=False, doc="factor on Q at the final time") = 10.0


class CurrentFilter(Strict):
    """The ``lqr-water`` controller's Kalman filter of the current (fly/current.py): the
    current's prior (1 sigma, before the first measurement) and the model's errors, as white
    accelerations of the velocity and the rates, that the filter does not take for current."""

    current: Range(0, 10, unit="m/s", doc="1 sigma, each horizontal axis") = 0.3
    vertical: Range(0, 10, unit="m/s", doc="1 sigma, upward") = 0.05
    # a constant body-axis acceleration the model does not have (thrust, drag, mass errors),
    # estimated beside the current so that it is not taken for current
    acceleration_bias: Range(0, 1e3, lo_open=False, unit="m/s^2",
                             doc="1 sigma, each body axis") = 3.0
    acceleration: Range(0, 1e3, unit="m/s^2 per sqrt(Hz)", doc="on each velocity component") = 1.0
    angular_acceleration: Range(0, 1e3, unit="rad/s^2 per sqrt(Hz)",
                                doc="on each rate") = 1.0


class Replanning(Strict):
    """The ``replan`` controller: the maneuver solved again from the measured state at
    ``rate_hz`` (shrinking horizon, the same end condition), on ``intervals`` intervals of the
    plan's scheme, the LQR tracking the newest plan in between. A new plan is used only once
    its measured solve time (or ``latency``, whichever is longer) has passed in simulated
    time; a failed or late solve keeps the previous plan."""

    rate_hz: Range(0, 1000, unit="Hz", doc="re-plan rate") = 10.0
    intervals: Count(ge=3, le=400) = 20
    latency: Range(0, 10, lo_open=False, unit="s") = 0.0
    max_iter: Count(ge=1, le=1000) = 30
    tolerance: Range(0, 1e-2, doc="IPOPT's tol for a re-plan (the plan's own: 1e-8)") = 1e-6
    stop_before_end: Range(0, 100, lo_open=False, unit="s",
                           doc="no re-plan this close to the end") = 0.3


class Success(Strict):
    """The end condition of a run, judged on its flight in the truth model (the intercept's
    target sphere is the plan's own, track.target_radius)."""

    position: Range(0, 1e3, unit="m", doc="final depth (dive, climb) within this") = 1.0
    attitude_deg: Range(0, 180, unit="deg", doc="final heading (turn) within this") = 2.0
    # an intercept may hit its target a little late: it is flown on for this fraction of the
    # plan's duration, the last commands held, and succeeds if it is inside the target
    # sphere at any moment (dive, climb, turn: judged at the plan's final time)
    overrun: Range(0, 1, lo_open=False, doc="fraction of the plan's duration") = 0.1


class Integration(Strict):
    """How the truth model is integrated between breakpoints: CVODES (adaptive BDF, as
    `verify` flies a plan) or the classical Runge-Kutta method with fixed substeps (far
    cheaper per run; tests/fly compares the two)."""

    method: Literal["cvodes", "rk4"] = "cvodes"
    tolerance: Range(0, 1e-3, doc="cvodes: relative and absolute tolerance") = 1e-9
    step: Range(0, 0.1, unit="s", doc="rk4: the longest substep") = 1e-3


class Scenario(Strict):
    description: str = ""
    parameters: TruthParameters = TruthParameters()
    physics: Physics = Physics()
    current: Current = Current()
    initial_errors: InitialErrors = InitialErrors()
    actuators: Actuators = Actuators()
    sensors: Sensors = Sensors()
    lqr: LqrWeights = LqrWeights()
    current_filter: CurrentFilter = CurrentFilter()
    replan: Replanning = Replanning()
    success: Success = Success()
    integration: Integration = Integration()
    runs: Count(ge=1, le=100000) = 1  # default of --runs


CONTROLLERS = ("open-loop", "lqr", "lqr-water", "replan")
