# The plan's own world, but the cavity's gas takes time to fill (ventilated plans only).
# yaml-language-server: $schema=../schemas/scenario.json
# supercav fly for a ventilated plan (-c ventilated.yaml): sigma is a state of the gas
# balance (docs/cavity-physics.md 2.1) and the vehicle gets lighter by the gas it blows,
# otherwise the nominal world. Compare a plan open loop and tracked (docs/fly.md).
description: the plan's own world with the cavity gas as an inventory and the vehicle carrying it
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
physics: {gas: inventory, gas_supply: 30.0}   # kg of gas carried at the start
integration: {method: cvodes, tolerance: 1.0e-9}   # as verify flies a plan
runs: 1
