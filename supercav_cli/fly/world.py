"""One sampled world of a scenario: what run k of a study flies in.

Run k's world depends only on (seed, k): its random numbers come from numpy's generator
seeded with the pair, drawn in a fixed order, so a study gives the same runs whatever the
number of workers or the order in which they finish.
"""

from dataclasses import dataclass, field

import numpy as np

from supercav_cli.config.scenario import Normal, TruthParameters, Uniform


@dataclass
class World:
    run: int
    parameters: dict  # TruthParameters.NAMES -> the drawn value
    current: np.ndarray  # (3,) m/s, inertial, the steady part
    current_walk: float  # m/s per sqrt(s)
    initial_error: np.ndarray  # (12,) fly/errors.py order
    sensor_bias: np.ndarray  # (12,)
    rng: np.random.Generator = field(repr=False, default=None)  # the run's noise from here on


def draw(value, rng):
    """A scenario number (config/scenario.py): fixed, normal (optionally truncated) or
    uniform."""
    if isinstance(value, Normal):
        sigma = value.three_sigma / 3.0
        x = rng.standard_normal()
        if value.truncate is not None:
            while abs(x) > value.truncate:  # rejection: the truncated normal
                x = rng.standard_normal()
        return value.normal + sigma * x
    if isinstance(value, Uniform):
        lo, hi = value.uniform
        return lo + (hi - lo) * rng.random()
    rng.random()  # keep the sequence of draws the same whether a number is fixed or not
    return float(value)


def error_vector(errors, rng, three_sigma=True):
    """A (12,) error drawn normally per axis from the group sizes of ``errors`` (position,
    attitude_deg, velocity, rate), in fly/errors.py order."""
    scale = np.repeat([errors.velocity, errors.rate, errors.position,
                       np.radians(errors.attitude_deg)], 3)
    return scale / (3.0 if three_sigma else 1.0) * rng.standard_normal(12)


def sample(scenario, seed, run):
    """The world of run ``run`` of a study with ``seed``."""
    rng = np.random.default_rng([int(seed), int(run)])
    params = {name: draw(getattr(scenario.parameters, name), rng)
              for name in TruthParameters.NAMES}
    c = scenario.current
    speed, direction = draw(c.speed, rng), np.radians(draw(c.direction_deg, rng))
    current = np.array([speed * np.cos(direction), speed * np.sin(direction),
                        draw(c.vertical, rng)])
    initial = error_vector(scenario.initial_errors, rng)
    bias = error_vector(scenario.sensors.bias, rng)
    return World(run, params, current, c.random_walk, initial, bias, rng)
