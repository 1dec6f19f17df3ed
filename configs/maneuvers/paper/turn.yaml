# The turn in the paper's setting: midpoint rule, no mesh refinement (does not fly).
# yaml-language-server: $schema=../../schemas/maneuver-turn.json
# The paper's setting (Ruzzene et al. 2008, section 4): the midpoint rule on the paper's grid,
# controls constant per interval, no mesh refinement, IPOPT as in the first release. Its plans
# do not fly within the shipped tolerances (the midpoint rule rings on the vehicle's fast roll
# and pitch modes, docs/solver.md): a run ends with exit code 5 and <name>.not-verified.h5.
# Use it to reproduce the paper's numbers: supercav turn -m configs/maneuvers/paper/turn.yaml
family: turn
description: minimum-time heading change, ending trimmed
grid: {intervals: 100, spacing: uniform}   # paper: 100 uniform intervals
transcription: midpoint
final_time: {min: 0.2, max: 30.0, guess: 1.0}
cost: {time_weight: 1.0, rate_weight: 0.01}
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
fixed_controls: {}
state_bounds:
  u: [40.0, 200.0]
# Depth band (a choice of this project): without it the fastest 180 deg turn is a split-S that
# ends 400 m deeper (pitch 67 deg), far outside what a fixed cavitation number models
# (sigma depends on depth). Within the band the turns stay 3-D (roll, pitch, depth change).
path:
  - {quantity: depth, min: -10.0, max: 10.0}
events: []
integrals: []
terminal: []
no_contact: {enabled: true, kind: clearance, margin: 0.01}
turn:
  heading_deg: 90.0      # --heading
  horizontal: false      # the optimal turns are 3-D (paper Fig. 13)
# First step from the kinematic first guess, then 30 deg steps (a failed step is halved). Measured:
# the 100..180 deg turns and the 10..180 deg intercepts reach the same optima as with 10 deg
# steps, with 2-3x fewer solves.
continuation: {first_step: 10.0, step: 30.0, min_step: 0.5}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8}  # 1e-6 (IPOPT default): delayed pivots, 28 s instead of 0.8 s (measured)
# the shipped maneuver's tolerances, so that the flights compare
verification: {tol: 1.0e-9, position: 0.1, attitude_deg: 0.5, velocity: 0.1, rate: 0.05}
mesh: {max_refinements: 0}  # the paper's grid, as it is
