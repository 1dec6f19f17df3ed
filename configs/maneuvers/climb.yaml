# Minimum-time climb to a new height, ending trimmed (not in the paper).
# yaml-language-server: $schema=../schemas/maneuver-climb.json
# Minimum-time climb at constant heading (not in the paper; the dive reversed): from trim at
# 85 m/s back to the same trim state at a new height above the start, controls back to trim.
# The cavitation number stays that of the start (docs/model-choices.md), so keep climbs to
# some tens of metres.
family: climb
description: minimum-time climb to a new height, ending trimmed
grid:
  intervals: 60          # Radau: 60 intervals of 3 points (the paper: 80 midpoint intervals)
  spacing: uniform
# Legendre-Gauss-Radau collocation (L-stable): the plans fly with the stored controls. The
# paper's midpoint rule (scheme: midpoint) rings on the vehicle's fast roll and pitch modes
# (docs/solver.md); it stays available for reproducing the paper (configs/paper/).
transcription:
  scheme: radau
  degree: 3              # collocation points per interval (or a list, one per interval)
  controls: linear       # continuous actuator positions, rate constant on each interval
final_time: {min: 0.2, max: 30.0, guess: 1.0}   # s
cost:
  time_weight: 1.0       # J = T^2 + alpha * integral |du/dt / range|^2 dt   (paper eq. 51)
  rate_weight: 0.01      # alpha = 1/100 (paper); rates normalized by each control's range
# The paper's thrust range; other limits come from the vehicle's actuators (configs/torpedo.yaml).
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
fixed_controls: {}       # e.g. {thrust: 16500.0}  (--thrust-fixed 0.5)
state_bounds:
  u: [40.0, 200.0]       # m/s, keep the vehicle in the supercavitating speed range
path: []                 # e.g. [{quantity: depth, max: 60.0}]
events: []               # e.g. [{s: 0.5, quantity: depth, min: 10.0}]
integrals: []            # e.g. [{quantity: thrust, max: 60000.0}]  (impulse, N s)
terminal: []
# Keep the afterbody off the cavity wall: transom immersion h_p <= -1 cm, so the planing force
# is exactly zero (activation width 1 mm) also between the nodes and in re-simulation (2 mm was
# not enough: the re-simulated 50 m dive grazed the wall by 1.5 mm). The paper leaves this off
# and its dives happen not to
# touch; with this model the unconstrained minimum-time dive does plane on the wall
# (peak alpha_p 2.0 deg > critical 1.71 deg at 20 m), so the shipped dive (and this climb) ask for no contact.
no_contact: {enabled: true, kind: clearance, margin: 0.01}
climb:
  height: 20.0           # m above the start (--height)
  # Hold the rudders at trim so the climb stays in the vertical plane (as the paper's dive).
  planar: true
  lateral_controls: [rudder_2, rudder_4]
# Continuation (as the paper's dive): the trim is the first guess, each solved climb seeds a
# higher one.
# A failed step is retried with half the step down to min_step. The steps are solved with the
# midpoint rule on 80 intervals (cheap guesses, as for the dive) and seed the target, which is
# then solved with the Radau transcription above.
continuation: {first_step: 10.0, step: 20.0, min_step: 0.3, transcription: midpoint,
               intervals: 80}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8,
         final: {nlp_scaling: none, mu_max: 1.0e-3}}  # measured reasons: solve/ipopt.py
# The plan is flown with its stored controls (CVODES, tol) and must stay this close to the
# planned trajectory at every point (m, deg, m/s, rad/s), and end at the height within
# `position`; otherwise it is not a result (exit code 5).
verification: {tol: 1.0e-9, position: 0.05, attitude_deg: 0.2, velocity: 0.05, rate: 0.05}
# Until it flies, the mesh is refined (at most max_refinements re-solves): every interval is
# flown alone from its planned start, and one whose error is above `tolerance` times the
# verification tolerances is split (the degree stays 3: min_degree = max_degree).
mesh: {max_refinements: 5, tolerance: 0.1, min_degree: 3, max_degree: 3, max_intervals: 400}
# C code of the block derivatives (solve/compiled.py), cached on disk, at -O0 (dive.yaml says
# why: -O1 doubles the first run for a few per cent after)
compiled_code: {enabled: true, flags: ["-O0"]}
