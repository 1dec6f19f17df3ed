# Water and cavity environment (spec section 3).
water_density: 1025.0          # kg/m^3, sea water (the paper does not say; choice)
gravity: 9.81                  # m/s^2
kinematic_viscosity: 1.19e-6   # m^2/s, sea water at 15 C (planing friction only)
cavitation_number: 0.02        # sigma, fixed in all the paper's maneuvers
cavitator_drag_coefficient: 0.82   # C_D0 of a disk; C_D(0) = C_D0 (1 + sigma)
