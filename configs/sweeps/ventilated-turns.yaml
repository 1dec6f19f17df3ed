# The 90 deg turn with sigma from depth and speed, ventilated cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): Turn 90 deg with sigma from depth and speed, ventilated cavity.
# The report shows it beside the paper's case of the same value.
family: turn
parameter: heading
config: ventilated.yaml
chains:
  - [90.0]
