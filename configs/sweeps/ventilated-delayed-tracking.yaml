# The 90 deg intercept with a ventilated and delayed cavity (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md 3.1): the 90 deg intercept with the delayed
# cavity, sigma from depth and speed and a ventilated cavity (the benchmark's case (c)).
# Its plans flew 1.1 m off the plan with the shipped split-only refinement (the roll-in's stiff
# roll dynamics between the collocation points; a 0.02 deg roll error grows open loop over the
# 1 km), and the third split mesh did not converge. With the ph refinement's p part (degrees up
# to 6 where an interval's own error is too large) the first refined mesh flies: measured,
# converged and verified, T = 10.2248 s, flown 0.25 m (tolerance 0.5 m), 7 min on one core
# (425 s, quiet machine).
# Not in `supercav report`'s default list (its time).
family: track
parameter: angle
config: ventilated-delayed.yaml
settings:
  mesh.max_degree: 6
chains:
  - [90.0]
