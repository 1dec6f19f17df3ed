# Paper Fig. 12: heading changes 10..180 deg, each turn seeding the next.
# yaml-language-server: $schema=../schemas/sweep.json
family: turn
parameter: heading
chains:
  - [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
  - [100.0, 110.0, 120.0, 130.0, 140.0, 150.0, 160.0, 170.0, 180.0]
