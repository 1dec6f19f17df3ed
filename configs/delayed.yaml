# Model config: default.yaml with the delayed (Logvinovich) cavity.
# yaml-language-server: $schema=schemas/model.json
# supercav model configuration with the delayed (Logvinovich) cavity: fixed sigma as in the
# paper, the cavity remembers (configs/environment-delayed.yaml). Otherwise as default.yaml,
# but for the transom offset's cone, smoothed over 1 micrometre (planing.offset_smoothing in
# torpedo.yaml: h_p moves by below 1e-10 m where contact can happen; the delayed intercepts
# fly for seconds aligned with their cavity, on the cone, and the 10 deg one does not
# converge without it; docs/cavity-physics.md 3.1). The paper's configs keep the spec's
# offset, to which their results are pinned.
# Sections are file names (resolved next to this file, then among the shipped configs),
# inline mappings, or a file with some values replaced ({file: NAME, KEY: VALUE, ...}).
# Units are SI unless a key ends in _deg.
vehicle: {file: torpedo.yaml, planing: {offset_smoothing: 1.0e-6}}
environment: environment-delayed.yaml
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
