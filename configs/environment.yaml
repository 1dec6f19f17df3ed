# Water and cavity: sea water, sigma fixed at 0.02 (default.yaml's environment).
# yaml-language-server: $schema=schemas/environment.json
# Water and cavity environment (spec section 3).
water_density: 1025.0          # kg/m^3, sea water (the paper does not say; choice)
gravity: 9.81                  # m/s^2
kinematic_viscosity: 1.19e-6   # m^2/s, sea water at 15 C (planing friction only)
cavitation_number: 0.02        # sigma, fixed in all the paper's maneuvers
cavitator_drag_coefficient: 0.82   # C_D0 of a disk; C_D(0) = C_D0 (1 + sigma)
# How sigma is set along a maneuver (docs/cavity-physics.md):
#   fixed:   sigma = cavitation_number everywhere (the paper's hypothesis: the cavity
#            pressure follows depth and speed by ventilation nobody models). Default.
#   ambient: sigma = (p_atm + rho g depth - p_c) / (rho V^2 / 2) at the cavitator's speed and
#            the vehicle's depth; cavitation_number is then the trim's sigma, and p_c is
#            fixed (chosen for the trim) or ventilated (the control 'ventilation' feeds
#            the cavity; see configs/ventilated.yaml).
cavitation:
  model: fixed
  cavity_pressure: fixed       # or: ventilated
  memory: quasi_steady         # or: delayed (docs/cavity-physics.md, section 3)
  buoyancy: none               # or: impulse, each section rises with its age (section 5)
  depth: 20.0                  # m, depth of the trimmed flight at z = 0 (choice)
  min_submergence: 5.0         # m of water kept above the CG (ambient: a bound on z)
  atmospheric_pressure: 101325.0   # Pa
  vapour_pressure: 2339.0      # Pa, water at 20 C
  sigma_min: 0.01              # path constraint: the leakage law needs sigma Fr >= 1
  sigma_max: 0.025             # the cavity encloses the 4 m body for sigma < 0.0286
  ventilation:                 # the control 'ventilation' (cavity_pressure: ventilated)
    min: 0.0                   # m^3/s, gas volume flow at cavity pressure
    max: 3.0
    rate: 10.0                 # m^3/s per second
    leakage_coefficient: 0.01  # gamma of Q = gamma V S_max (sigma_v / sigma - 1)
