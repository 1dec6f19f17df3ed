# Paper Fig. 16-17: target intercepts for relative angles 10..180 deg.
# yaml-language-server: $schema=../schemas/sweep.json
family: track
parameter: angle
chains:
  - [10.0, 30.0, 60.0, 90.0]
  - [120.0, 150.0, 180.0]
