# The paper's turns, 10..180 deg, with the delayed cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): the paper's turns (Fig. 12, 10..180 deg)
# with the delayed (Logvinovich) cavity. Each case is solved with the quasi-steady cavity on
# the maneuver's own mesh first, then with the memory (api.FamilySolver.solve_final).
# Not in `supercav report`'s default list: it takes ~20-40 min on one core
# (benchmarks/README.md has the measured figures).
family: turn
parameter: heading
config: delayed.yaml
chains:
  - [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]
  - [100.0, 110.0, 120.0, 130.0, 140.0, 150.0, 160.0, 170.0, 180.0]
