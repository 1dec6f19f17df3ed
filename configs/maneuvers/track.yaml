# Minimum-time intercept of a target on a straight line (paper Fig. 15-20).
# yaml-language-server: $schema=../schemas/maneuver-track.json
# Minimum-time target intercept (paper section 4, Fig. 15-20): a target runs at 12 m/s on a
# straight line, starting 1000 m away; the vehicle starts at trim heading angle_deg off the
# target's path and must be inside the target sphere (4 m diameter) at the final time.
family: track
description: minimum-time intercept of a target moving on a straight line
grid:
  intervals: 100         # paper: 100 intervals, refined near the start
  spacing: geometric     # each step `ratio` times the previous one: fine where the vehicle
  ratio: 1.02            # accelerates and turns, coarser towards the end (last/first = 7.1)
# Legendre-Gauss-Radau collocation (L-stable), continuous actuator positions; see dive.yaml
transcription: {scheme: radau, degree: 3, controls: linear}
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
  plan_margin: 0.25      # m: the plan ends inside the sphere of radius 1.75 m
# First step from the kinematic first guess, then 30 deg steps (a failed step is halved). Measured:
# the 100..180 deg turns and the 10..180 deg intercepts reach the same optima as with 10 deg
# steps, with 2-3x fewer solves.
# The steps are solved with the paper's midpoint rule on the same grid (kept in the file as the
# paper's result); the target is then solved with the Radau transcription from that solution
# (see dive.yaml).
continuation: {first_step: 10.0, step: 30.0, min_step: 0.5, transcription: midpoint}
# mu_max 1: the continuation steps' barrier is kept at most 1. Unbounded (IPOPT's rule, 1000 x
# the initial complementarity), the adaptive barrier jumped to mu ~ 1e3 on some steps (the
# 150 -> 180 deg step of the tracking sweep, the first 10 deg step with tighter actuator
# limits), the Hessian then needed a regularization of 1e10 and MUMPS ever more memory: 160 s
# and 300 s for one step. With 1 the tracking sweep reaches the same optima (within 3e-5 s) in
# a quarter of the time; 10 did not help (docs/solver.md).
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8, mu_max: 1.0,
         final: {nlp_scaling: none, mu_max: 1.0e-3}}  # measured reasons: solve/ipopt.py
# The plan must fly (see dive.yaml): flown within 0.5 m, 1 deg, 0.1 m/s and 0.1 rad/s of the
# plan, and the flown end inside the target sphere (the plan aims 0.25 m inside it).
verification: {tol: 1.0e-9, position: 0.5, attitude_deg: 1.0, velocity: 0.1, rate: 0.1}
mesh: {max_refinements: 5, tolerance: 0.1, min_degree: 3, max_degree: 3, max_intervals: 400}
