# expect: a dive depth with its unit written in
family: dive
description: corpus dive
grid: {intervals: 4, spacing: uniform}
transcription: midpoint
final_time: {min: 0.2, max: 30.0, guess: 1.0}
cost: {time_weight: 1.0, rate_weight: 0.01}
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
fixed_controls: {}
state_bounds:
  u: [40.0, 200.0]
path: []
events: []
integrals: []
terminal: []
no_contact: {enabled: true, kind: clearance, margin: 0.01}
dive: {depth: 10 m, planar: true, lateral_controls: [rudder_2, rudder_4]}  # <-
continuation: {first_step: 5.0, step: 10.0, min_step: 0.3}
solver: {tol: 1.0e-8, max_iter: 1000, mu_strategy: adaptive}
