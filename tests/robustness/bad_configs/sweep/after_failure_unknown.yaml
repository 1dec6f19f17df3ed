# expect: an after_failure that is neither continue nor stop
family: dive
description: corpus sweep
parameter: depth
after_failure: skip  # <-
chains:
  - [5.0, 10.0]
