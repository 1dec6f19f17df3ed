# Model config: sigma from depth and speed, a ventilated cavity (gas flow a control).
# yaml-language-server: $schema=schemas/model.json
# supercav model configuration with a ventilated cavity: sigma follows depth and speed,
# the gas flow is a control (configs/environment-ventilated.yaml). Otherwise as default.yaml.
# Sections are file names (resolved next to this file, then among the shipped configs) or
# inline mappings. Units are SI unless a key ends in _deg.
vehicle: torpedo.yaml
environment: environment-ventilated.yaml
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
  solver: {tol: 1.0e-10, max_iter: 200}
