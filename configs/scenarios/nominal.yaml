# The plan's own world: its model, still water, exact start, ideal actuators.
# yaml-language-server: $schema=../schemas/scenario.json
# supercav fly: the plan's own world. The truth model is the plan's model config, the water
# is still, the start is exact, the actuators follow their commands and the sensors are
# perfect: every controller must reproduce the plan's own flight check here.
description: the plan's own model, still water, exact start, ideal actuators and sensors
parameters: {}           # every scale 1, every offset 0 (config/scenario.py)
current: {speed: 0.0}
initial_errors: {}
actuators: {time_constant: 0.0, dead_time: 0.0, saturation: true}
sensors: {rate_hz: 100.0}
lqr:                     # Bryson's rule: the largest acceptable error and correction
  position: 0.5          # m
  attitude_deg: 1.0
  velocity: 2.0          # m/s: a current's offset is not fought with sideslip (docs/fly.md)
  rate: 0.2              # rad/s
  control_fraction: 0.25 # of each control's range
  final_factor: 10.0
success: {position: 1.0, attitude_deg: 2.0, overrun: 0.0}   # dive/climb final depth (m), turn heading (deg)
integration: {method: cvodes, tolerance: 1.0e-9}   # as verify flies a plan
runs: 1
