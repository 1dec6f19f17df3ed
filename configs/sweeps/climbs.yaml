# Climbs to 5..40 m in one chain (not in the paper).
# yaml-language-server: $schema=../schemas/sweep.json
# Climbs to 5..40 m (not in the paper: the family added after its three). One chain from
# trim; each climb seeds the next.
family: climb
parameter: height
chains:
  - [5.0, 10.0, 20.0, 40.0]
