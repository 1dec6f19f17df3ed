"""What a maneuver family declares: one module of this package per family.

A family is a ``Family`` subclass with a ``name``. It declares its parameters (name, maneuver
file key, unit, label, command-line option), its config class (the maneuver file of the
family: ``ManeuverBase`` plus ``family: Literal[name]`` and its own section), its problem
builder with first guesses and continuation adaptation, the end condition a flight of its plan
must meet, its summary figures and extra outputs, and how its figures show a trajectory.
The command line, sweeps, result files, readers, figures and the report ask the registry
(``supercav_cli.families.FAMILIES``); a new family is one new module here, its shipped
maneuver file (configs/maneuvers/<name>.yaml) and its tests.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Parameter:
    """A number of the maneuver file that the command line may set and a sweep may vary."""

    name: str  # e.g. "depth"; the sweep file's ``parameter``
    key: str  # dotted key in the maneuver file, e.g. "dive.depth"
    unit: str  # of the value as written in the file: SI, or deg for a *_deg key
    label: str  # words for axes and tables, e.g. "dive depth"
    option: str = None  # command-line option, e.g. "--depth" (None: none)
    help: str = ""

    def axis_label(self):
        return f"{self.label} [{self.unit}]" if self.unit not in ("", "1") else \
            f"{self.label} [-]"


# parameters every family has: the cost weights (NLP parameters, swept without a rebuild)
COMMON_PARAMETERS = (
    Parameter("alpha", "cost.rate_weight", "1", "rate weight alpha", "--alpha",
              "Weight of the control-rate term (paper alpha)."),
    Parameter("time_weight", "cost.time_weight", "1", "time weight", None,
              "Weight of T^2 in the cost."),
)


@dataclass(frozen=True)
class Option:
    """A command-line option of a family that is not a plain maneuver-file number, applied
    by ``Family.apply_option`` (e.g. the dive's --thrust-fixed fraction)."""

    name: str  # the function argument, e.g. "thrust_fixed"
    flag: str  # e.g. "--thrust-fixed"
    help: str


class Family:
    name = ""
    title = ""  # e.g. "target intercept"
    description = ""
    config = None  # the family's maneuver-file class (config.schema.ManeuverBase subclass)
    primary = None  # Parameter: the family's own parameter (continuation runs over it)
    parameters = ()  # further Parameters of the family's section
    options = ()  # further command-line Options
    view = "3d"  # how a trajectory is drawn: "vertical" (depth vs distance) or "3d"

    # ------------------------------------------------------------ parameters
    def all_parameters(self):
        return (self.primary,) + tuple(self.parameters) + COMMON_PARAMETERS

    def parameter(self, name):
        for p in self.all_parameters():
            if p.name == name or p.key == name:
                return p
        return None

    def sweep_parameter(self, name):
        """The Parameter a sweep varies: a declared one by name or key, or any other dotted
        key of the maneuver file (its unit: deg for a *_deg key, else as the file has it)."""
        p = self.parameter(name)
        if p is None and "." in name and all(part.isidentifier() for part in name.split(".")):
            p = Parameter(name, name, "deg" if name.endswith("_deg") else "", name)
        return p

    # ------------------------------------------------------------ the problem
    def build(self, model, trim, mcfg):
        """The problem.maneuvers.Maneuver of this family for a maneuver config."""
        raise NotImplementedError

    def end_condition(self, mcfg, value, y0, state, t_final, tolerances):
        """The acceptance.EndCondition of a flight ending in ``state`` at ``t_final`` from
        ``y0``, for the family parameter ``value``."""
        raise NotImplementedError

    # whether the end condition may be met at any moment of a flight (an intercept hits its
    # target whenever it reaches it) rather than at the plan's final time (fly/study.py)
    end_at_any_time = False

    def shift_parameters(self, parameters, elapsed):
        """The maneuver problem's parameters p for a start ``elapsed`` seconds later (a
        re-plan from the middle of a maneuver, solve/replan.py): by default they stay."""
        return parameters

    def check(self, mcfg, cfg, where):
        """Checks of a maneuver config against the model config that its schema cannot make
        alone (ConfigError naming where the value was set: ``where(dotted key)`` gives the
        file line, the option or the sweep value)."""

    def diagnostic_labels(self, mcfg):
        """{constraint group: (label, unit[, describe])} of the family's own constraints, for
        the diagnostics of a failed solve (solve/diagnostics.py)."""
        return {}

    def apply_option(self, name, value, mcfg, model):
        """mcfg with the family option ``name`` applied (ConfigError naming the flag)."""
        raise NotImplementedError

    # ------------------------------------------------------------ results
    def summary(self, mcfg, value, solution, outputs, check):
        """Family figures of a solved case for the summary (JSON-serializable)."""
        return {}

    def summary_lines(self, summary):
        """The lines of those figures in the printed summary."""
        return []

    def extra_outputs(self, mcfg, value, times):
        """{name: (values at the times, unit)} written to /outputs (e.g. a target's path)."""
        return {}
