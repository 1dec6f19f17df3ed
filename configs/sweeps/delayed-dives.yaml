# The 50 m dive with the delayed (Logvinovich) cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): Dive 50 m with the delayed (Logvinovich)
# cavity: each cavity section stays where, and as, it was formed.
# The report shows it beside the paper's case of the same value.
family: dive
parameter: depth
config: delayed.yaml
chains:
  - [50.0]
