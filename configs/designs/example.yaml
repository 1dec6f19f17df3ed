# The thrust limit and fin span that make a 50 m dive and a 90 deg turn fastest.
# yaml-language-server: $schema=../schemas/design.json
# Both legs fly from the vehicle's own trim at 85 m/s; the objective is their summed duration.
# Run: supercav design example.yaml   (a few minutes on two cores; docs/design.md)
description: thrust limit and fin span for the 50 m dive and the 90 deg turn
config: default.yaml          # the baseline model config (shipped name or a path)
# Each variable is a number of the model config by its dotted key, with its bounds (units
# of the config: N, m). min == max holds it. scale: a typical change (default max - min).
variables:
  - {key: vehicle.actuators.thrust.max, min: 30000.0, max: 34000.0, scale: 1000.0}   # N
  - {key: vehicle.fins.span, min: 0.20, max: 0.30, scale: 0.01}                      # m
# The legs: shipped maneuver files (or paths relative to this file), with numbers replaced
# by `set:` and a weight on each duration in the objective.
mission:
  - {maneuver: dive.yaml, set: {dive.depth: 50.0}, weight: 1.0}
  - {maneuver: turn.yaml, weight: 1.0}
objective:
  trim_thrust_weight: 0.0     # s per kN of cruise (trim) thrust added to the durations
constraints:
  min_cruise_margin: 0.3      # 1 - alpha_p / alpha_p_critical at trim
  min_fin_immersion: 0.22     # wetted fraction of the least immersed fin's span at trim
optimizer: {max_iterations: 20, tolerance: 1.0e-7, step: 1.0e-3}
# Both vehicles' plans flown in the shipped dispersed world with the LQR tracker (same seed:
# run k draws the same dispersions for both): a design that only wins in the nominal world
# is not a better design. Remove to skip (about a minute).
monte_carlo: {scenario: dispersed.yaml, runs: 20, controller: lqr, seed: 0}
