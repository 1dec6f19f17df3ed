"""Minimum-time climb at constant heading: from trim to the same trim state ``height``
metres above the start. The family added after the paper's three, as one module (plus its
maneuver file configs/maneuvers/climb.yaml and tests/problem/test_climb.py): it reuses the
dive's vertical maneuver with the depth change reversed."""

from typing import ClassVar, Literal

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.schema import ManeuverBase, Range, Strict
from supercav_cli.families.base import Family, Parameter
from supercav_cli.families.dive import vertical_maneuver
from supercav_cli.model.states import STATE
from supercav_cli.problem.acceptance import EndCondition
from supercav_cli.problem.maneuvers import Maneuver

Z = STATE.index("z")


class ClimbSection(Strict):
    # m above the start; a fixed cavitation number makes sense within some tens of metres
    height: Range(0, 200, why="a fixed cavitation number over hundreds of metres") = 20.0
    planar: bool = True  # hold the lateral controls at trim: a climb in the vertical plane
    lateral_controls: list[str] = ["rudder_2", "rudder_4"]


class ClimbManeuver(ManeuverBase):
    family: Literal["climb"] = "climb"
    primary_field: ClassVar[str] = "height"
    climb: ClimbSection


class Climb(Family):
    name = "climb"
    title = "climb"
    description = "minimum-time climb at constant heading, ending trimmed"
    config = ClimbManeuver
    primary = Parameter("height", "climb.height", "m", "climb height", "--height",
                        "Height to climb above the start, m (0 < H <= 200).")
    view = "vertical"

    def build(self, model, trim, mcfg):
        ocp, set_height, adapt, first_guess = vertical_maneuver(
            model, trim, mcfg, (mcfg.climb, "climb"), lambda height: height)
        set_height(mcfg.climb.height)
        return Maneuver(ocp, set_height, adapt, first_guess)

    def check(self, mcfg, cfg, where):
        """With sigma from depth the surface is in the model (a bound on z): a climb must
        not end within cavitation.min_submergence of it."""
        cav = cfg.environment.cavitation
        if cav.highest_z is not None and mcfg.climb.height > cav.highest_z:
            raise ConfigError(
                f"{where('climb.height')}: climb.height: {mcfg.climb.height:g} m above the "
                f"trim at {cav.depth:g} m would leave less than environment.cavitation."
                f"min_submergence = {cav.min_submergence:g} m of water above the vehicle "
                f"(allowed: height <= {cav.highest_z:g} m)")

    def end_condition(self, mcfg, value, y0, state, t_final, tol):
        return EndCondition("final height error", abs(state[Z] - y0[Z] - value), tol.position,
                            "m")

    def summary(self, mcfg, value, solution, outputs, check):
        return {"final_height_error_m": float(abs(-outputs["depth"][-1] - value))}

    def summary_lines(self, summary):
        return [f"  final height error           {summary['final_height_error_m']:.3g} m"]
