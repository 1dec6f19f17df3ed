# The 90 deg intercept with sigma from depth and speed, ventilated (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): Intercept 90 deg with sigma from depth and speed, ventilated cavity.
# The report shows it beside the paper's case of the same value.
family: track
parameter: angle
config: ventilated.yaml
chains:
  - [90.0]
