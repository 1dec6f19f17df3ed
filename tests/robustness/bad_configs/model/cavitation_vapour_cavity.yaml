# expect: the trim's sigma is out of reach 1 m below the surface at 120 m/s (p_c below p_v)
vehicle: torpedo.yaml
environment:
  water_density: 1025.0
  gravity: 9.81
  kinematic_viscosity: 1.19e-6
  cavitation_number: 0.02
  cavitator_drag_coefficient: 0.82
  cavitation:
    model: ambient
    depth: 1.0  # <-
    min_submergence: 0.5  # below the depth: the vapour check is the one that fails
trim: {speed: 120.0}
