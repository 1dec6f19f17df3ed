# The 50 m dive with the afterbody allowed to plane (beyond the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Beyond the paper (issue 14, docs/cavity-physics.md): Dive 50 m that lets the afterbody plane on the cavity wall.
# The report shows it beside the paper's case of the same value.
family: dive
parameter: depth
maneuver: maneuvers/planing/dive.yaml
chains:
  - [50.0]
