# Paper Fig. 11: the 50 m dive for increasing weight alpha of the control-rate term.
# yaml-language-server: $schema=../schemas/sweep.json
family: dive
parameter: alpha
settings:
  dive.depth: 50.0
chains:
  - [0.01, 0.1, 1.0]
