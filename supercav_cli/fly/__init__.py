"""Flying a stored plan in a perturbed world: the truth model, the trackers and the
dispersion study behind `supercav fly` (docs/fly.md).

- ``errors``: the tracking error of a state against the plan, with a 3-parameter attitude
  error (the quaternion's norm constraint would make a linearization in it singular).
- ``lqr``: the plan linearized with exact CasADi Jacobians, discretized at the controller's
  rate, and the time-varying discrete Riccati recursion: the gains of the ``lqr`` tracker.
- ``world``: one sampled world of a scenario (truth-model parameters, current, initial errors,
  sensor biases), drawn from (seed, run) only.
- ``flight``: the closed-loop flight of one controller in one world: the truth model built
  from the perturbed config, actuators with lag and saturation, sampled noisy sensors.
- ``study``: many runs of several controllers, on worker processes, with the summary
  (success rate and its Wilson interval, miss and clearance statistics).
"""
