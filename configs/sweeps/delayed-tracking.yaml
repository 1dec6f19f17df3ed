# The paper's intercepts, 10..180 deg, with the delayed cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): the paper's intercepts (Fig. 16-20,
# 10..180 deg) with the delayed (Logvinovich) cavity, solved as delayed-turns.yaml is.
# Not in `supercav report`'s default list (benchmarks/README.md has the measured figures).
family: track
parameter: angle
config: delayed.yaml
chains:
  - [10.0, 30.0, 60.0, 90.0]
  - [120.0, 150.0, 180.0]
