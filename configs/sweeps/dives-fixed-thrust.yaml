# Paper Fig. 8: the same dives with the thrust held at 0.5 T_max = 16 500 N.
# yaml-language-server: $schema=../schemas/sweep.json
family: dive
parameter: depth
settings:
  fixed_controls.thrust: 16500.0
chains:
  - [5.0, 10.0, 20.0]
  - [30.0, 40.0, 50.0]
