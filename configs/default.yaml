# The default model config: the paper's torpedo in sea water, sigma fixed at 0.02.
# yaml-language-server: $schema=schemas/model.json
# supercav model configuration: which vehicle, which water, and how to trim.
# Sections are file names (resolved next to this file, then among the shipped configs) or
# inline mappings. Units are SI unless a key ends in _deg.
vehicle: torpedo.yaml
environment: environment.yaml
trim:
  speed: 85.0            # m/s, level steady flight (paper section 4)
  # Level trim has one more unknown (pitch, thrust, cavitator, elevator) than equations
  # (axial force, normal force, pitch moment). The extra condition that makes it unique
  # (spec section 8, a choice of this project):
  #   least_deflection: minimize the sum of squared normalized control deflections
  #                     (cavitator and fins, each divided by its half range); default
  #   least_thrust:     minimize thrust
  #   zero_pitch:       body axis horizontal
  extra_condition: least_deflection
  max_pitch_deg: 15.0
  # forbid: the trim keeps the transom off the cavity wall (every maneuver starts from it, and
  # the no-contact constraint holds from t = 0); if IPOPT finds a trim that planes on the wall
  # (below about 30 m/s), it searches again with the transom kept off and refuses the speed
  # if there is none. allow: a planing trim is accepted (a choice of this project, spec 8).
  planing: forbid
  solver: {tol: 1.0e-10, max_iter: 200}
