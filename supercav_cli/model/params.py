"""The physical parameters the model is built from: plain frozen dataclasses in SI units.

The config layer (config/physics.py) fills them from the validated YAML; the model knows
nothing about files or validation. Stations are measured aft of the nose, in metres.
"""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FinParams:
    name: str
    roll: float  # rad, angle of the span axis from b2 towards b3
    mixing: tuple  # ((control name, gain), ...): deflection = sum(gain * control)


@dataclass(frozen=True)
class FinTableParams:
    """Coefficients on a grid: rows over alpha (rad), columns over the immersion."""

    alpha: np.ndarray
    immersion: np.ndarray
    axial: np.ndarray
    side: np.ndarray
    normal: np.ndarray
    rank_tolerance: float = 1e-10


@dataclass(frozen=True)
class LinearFinParams:
    normal_slope: float  # 1/rad, per unit immersion
    axial: float  # per unit immersion


@dataclass(frozen=True)
class PlaningParams:
    enabled: bool = True
    viscous: bool = True
    activation_width: float = 1e-3  # m
    max_wetted_length: float = 1.0  # m
    offset_smoothing: float | None = None  # m; None: the spec's offset


@dataclass(frozen=True)
class ActuatorParams:
    """Per control, in the order of ``names``: bounds and rate bounds (inf: unbounded)."""

    names: tuple
    lower: np.ndarray
    upper: np.ndarray
    rate: np.ndarray


@dataclass(frozen=True)
class VehicleParams:
    length: float  # m
    diameter: float  # m, hull
    mass: float  # kg
    cg_from_nose: float  # m
    inertia: tuple  # (Ixx, Iyy, Izz), kg m^2 about the CG, principal
    thrust_from_nose: float  # m
    cavitator_diameter: float  # m
    cavitator_from_nose: float  # m
    fin_span: float  # m
    fin_root_from_nose: float  # m
    fins: tuple  # FinParams
    fin_coefficients: object  # FinTableParams or LinearFinParams
    planing: PlaningParams
    actuators: ActuatorParams


@dataclass(frozen=True)
class CavitationParams:
    """sigma from depth, speed and cavity pressure (model/cavitation.py). The cavity pressure
    is ``fixed`` (set so that the trim flies at the configured sigma) or ``ventilated`` (the
    control 'ventilation' feeds the cavity, the leakage law sets sigma)."""

    cavity_pressure: str  # "fixed" or "ventilated"
    depth: float  # m, depth of the reference point at z = 0 (the trimmed flight)
    atmospheric_pressure: float  # Pa
    vapour_pressure: float  # Pa
    reference_speed: float  # m/s, the trim speed at which sigma = the configured sigma
    sigma_min: float
    sigma_max: float
    leakage_coefficient: float = 0.01  # gamma of the leakage law (ventilated only)
    min_submergence: float = 5.0  # m of water kept above the CG (a bound on z)

    @property
    def highest_z(self):
        """The highest CG position z (up, 0 at ``depth``) a plan may reach."""
        return self.depth - self.min_submergence


@dataclass(frozen=True)
class EnvironmentParams:
    water_density: float  # kg/m^3
    gravity: float  # m/s^2
    kinematic_viscosity: float  # m^2/s
    cavitation_number: float  # sigma (at the trim, when ``cavitation`` is set)
    cavitator_drag_coefficient: float  # C_D0 of the disk at sigma = 0
    cavitation: CavitationParams = None  # None: sigma fixed everywhere (the paper's model)
    memory: str = "quasi_steady"  # or "delayed": the cavity sections remember (model/memory.py)
    buoyancy: str = "none"  # or "impulse": each section rises with its age (model/cavity.py)


@dataclass(frozen=True)
class ModelParams:
    vehicle: VehicleParams
    environment: EnvironmentParams
