# Paper Fig. 7: dives to 5..50 m, free thrust, in two chains.
# yaml-language-server: $schema=../schemas/sweep.json
# Paper Fig. 7: dives to 5..50 m, free thrust. Two chains that each start from trim (so they
# can run in parallel); inside a chain each dive seeds the next (continuation).
family: dive
parameter: depth
chains:
  - [5.0, 10.0, 20.0]
  - [30.0, 40.0, 50.0]
