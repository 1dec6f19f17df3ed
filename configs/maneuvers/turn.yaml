# Minimum-time heading change, ending trimmed (paper Fig. 12-14).
# yaml-language-server: $schema=../schemas/maneuver-turn.json
# Minimum-time turn (paper section 4, Fig. 12-14): from trim at 85 m/s to a trimmed state at
# the same speed on a new heading (left turn, positive heading change about e3 up).
family: turn
description: minimum-time heading change, ending trimmed
# 60 Radau intervals (180 points), refined where the plan does not fly (roll-in and roll-out)
grid: {intervals: 60, spacing: uniform}
# Legendre-Gauss-Radau collocation (L-stable), continuous actuator positions; see dive.yaml
transcription: {scheme: radau, degree: 3, controls: linear}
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
# The steps are solved with the paper's midpoint rule on its 100 uniform intervals (kept in the
# file as the paper's result); the target is then solved with the Radau transcription from
# that solution (see dive.yaml).
continuation: {first_step: 10.0, step: 30.0, min_step: 0.5, transcription: midpoint,
               intervals: 100}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8,
         final: {nlp_scaling: none, mu_max: 1.0e-3}}  # measured reasons: solve/ipopt.py
# The plan must fly (see dive.yaml): flown within 10 cm, 0.5 deg, 0.1 m/s and 0.05 rad/s of
# the plan, ending on the new heading within 0.5 deg.
verification: {tol: 1.0e-9, position: 0.1, attitude_deg: 0.5, velocity: 0.1, rate: 0.05}
mesh: {max_refinements: 5, tolerance: 0.1, min_degree: 3, max_degree: 3, max_intervals: 400}
