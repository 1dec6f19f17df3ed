# The 50 m dive with sigma from depth and speed, ventilated cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): Dive 50 m with sigma from depth and speed, ventilated cavity.
# The report shows it beside the paper's case of the same value.
family: dive
parameter: depth
config: ventilated.yaml
chains:
  - [50.0]
