# A realistic dispersed world: model errors, a current, lags and sensor errors.
# yaml-language-server: $schema=../schemas/scenario.json
# supercav fly: a realistic dispersed world (docs/fly.md says where each number comes from).
# Every run draws its own truth model, current, start and sensor biases from (seed, run).
description: fins, drag, mass, CG, cavity pressure and thrust off by percent; a current; lag
parameters:
  fin_force_scale: {normal: 1.0, three_sigma: 0.15, truncate: 3.0}    # fin lift and drag
  cavitator_drag_scale: {normal: 1.0, three_sigma: 0.05, truncate: 3.0}  # C_D0
  mass_scale: {normal: 1.0, three_sigma: 0.02, truncate: 3.0}
  inertia_scale: {normal: 1.0, three_sigma: 0.05, truncate: 3.0}
  cg_shift: {normal: 0.0, three_sigma: 0.01, truncate: 3.0}           # m, aft
  sigma_scale: {normal: 1.0, three_sigma: 0.03, truncate: 3.0}        # cavity pressure
  thrust_efficiency: {normal: 1.0, three_sigma: 0.05, truncate: 3.0}
current:
  speed: {uniform: [0.0, 0.5]}          # m/s, horizontal
  direction_deg: {uniform: [0.0, 360.0]}
  vertical: {normal: 0.0, three_sigma: 0.05, truncate: 3.0}           # m/s
  random_walk: 0.02                     # m/s per sqrt(s), each axis
initial_errors: {position: 0.1, attitude_deg: 0.1, velocity: 0.1, rate: 0.01}   # 3 sigma
# s; servo-like. lead: the plan's controls commanded ahead of the lag (u + time_constant u')
actuators: {time_constant: 0.01, dead_time: 0.005, saturation: true, lead: true}
sensors:
  rate_hz: 100.0
  noise: {position: 0.02, attitude_deg: 0.02, velocity: 0.02, rate: 0.002}   # 1 sigma
  bias: {position: 0.05, attitude_deg: 0.05, velocity: 0.02, rate: 0.001}    # 3 sigma
lqr:
  position: 0.5
  attitude_deg: 1.0
  velocity: 2.0          # m/s: a current's offset is not fought with sideslip (docs/fly.md)
  rate: 0.2
  control_fraction: 0.25
  final_factor: 10.0
success: {position: 1.0, attitude_deg: 2.0, overrun: 0.1}
# the lqr-water controller's filter (docs/fly.md): the current's prior, 1 sigma, and the
# model errors it must not take for current (a body-axis acceleration bias, white noise)
current_filter:
  current: 0.3                # m/s, each horizontal axis
  vertical: 0.05              # m/s
  acceleration_bias: 3.0      # m/s^2, each body axis
  acceleration: 1.0           # m/s^2 per sqrt(Hz), on each velocity component
  angular_acceleration: 1.0   # rad/s^2 per sqrt(Hz), on each rate
# the truth model integrated by Runge-Kutta with 1 ms substeps (CVODES at 1e-9 agrees to
# ~1e-6 m, tests/fly; at a small fraction of the cost per run)
integration: {method: rk4, step: 1.0e-3}
runs: 200
