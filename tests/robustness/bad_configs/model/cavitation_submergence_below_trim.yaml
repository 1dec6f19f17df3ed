# expect: the trim itself has less water above it than min_submergence asks for
vehicle: torpedo.yaml
environment:
  water_density: 1025.0
  gravity: 9.81
  kinematic_viscosity: 1.19e-6
  cavitation_number: 0.02
  cavitator_drag_coefficient: 0.82
  cavitation:
    model: ambient
    depth: 20.0
    min_submergence: 25.0  # <-
