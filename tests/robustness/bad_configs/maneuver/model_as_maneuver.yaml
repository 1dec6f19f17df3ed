# expect: a model config given as a maneuver file (-m default.yaml)
vehicle: torpedo.yaml
environment: environment.yaml
trim:
  speed: 85.0
