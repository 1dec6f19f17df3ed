# The intercept in the paper's setting: midpoint rule, no mesh refinement (does not fly).
# yaml-language-server: $schema=../../schemas/maneuver-track.json
# The paper's setting (Ruzzene et al. 2008, section 4): the midpoint rule on the paper's grid,
# controls constant per interval, no mesh refinement, IPOPT as in the first release. Its plans
# do not fly within the shipped tolerances (the midpoint rule rings on the vehicle's fast roll
# and pitch modes, docs/solver.md): a run ends with exit code 5 and <name>.not-verified.h5.
# Use it to reproduce the paper's numbers: supercav track -m configs/maneuvers/paper/track.yaml
family: track
description: minimum-time intercept of a target moving on a straight line
grid:
  intervals: 100         # paper: 100 intervals, refined near the start
  spacing: geometric     # each step `ratio` times the previous one: fine where the vehicle
  ratio: 1.02            # accelerates and turns, coarser towards the end (last/first = 7.1)
transcription: midpoint
final_time: {min: 1.0, max: 60.0, guess: 12.0}
cost: {time_weight: 1.0, rate_weight: 0.01}
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
fixed_controls: {}
state_bounds:
  u: [40.0, 200.0]
path:
  - {quantity: depth, min: -10.0, max: 10.0}   # as for turns: sigma is held fixed
events: []
integrals: []
terminal: []
no_contact: {enabled: true, kind: clearance, margin: 0.01}
track:
  angle_deg: 90.0        # --angle
  distance: 1000.0       # --distance, m
  target_speed: 12.0     # --target-speed, m/s
  target_radius: 2.0     # --target-radius, m
# First step from the kinematic first guess, then 30 deg steps (a failed step is halved). Measured:
# the 100..180 deg turns and the 10..180 deg intercepts reach the same optima as with 10 deg
# steps, with 2-3x fewer solves.
continuation: {first_step: 10.0, step: 30.0, min_step: 0.5}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8}  # 1e-6 (IPOPT default): delayed pivots, 28 s instead of 0.8 s (measured)
# the shipped maneuver's tolerances, so that the flights compare
verification: {tol: 1.0e-9, position: 0.5, attitude_deg: 1.0, velocity: 0.1, rate: 0.1}
mesh: {max_refinements: 0}  # the paper's grid, as it is
