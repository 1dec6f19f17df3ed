# The supercavitating torpedo of Ruzzene et al. 2008, Table 1.
# yaml-language-server: $schema=schemas/vehicle.json
# Stations are measured aft of the nose (the cavitator disk), in metres.
name: ruzzene2008-torpedo
length: 4.0          # m (Table 1)
diameter: 0.2        # m (Table 1), cylindrical hull
mass: 150.0          # kg (Table 1), constant
# The paper gives no CG or inertia (spec choice): a uniform solid cylinder, CG at mid-length.
cg_from_nose: 2.0    # m = length / 2
inertia:             # kg m^2 about the CG
  xx: 0.75           # m R^2 / 2          = 150 * 0.1^2 / 2
  yy: 200.375        # m (3 R^2 + L^2)/12 = 150 * (3 * 0.01 + 16) / 12
  zz: 200.375        # same by symmetry
thrust_from_nose: 4.0   # m, thrust along b1 at the transom, on the axis (no moment)
cavitator:
  diameter: 0.07     # m, flat disk (Table 1)
  from_nose: 0.0
fins:
  span: 0.25           # m (Table 1); reference area S_fin = span^2 (paper)
  root_from_nose: 3.5  # m, "3.5 m aft of the cavitator" (paper section 4); root on the hull
  coefficients:
    # 'table': B-spline through a grid of C_axial, C_side, C_normal(alpha, immersion)
    # 'linear': C_normal = immersion * normal_slope * alpha, C_axial = immersion * axial
    model: table
    table: fin_table.yaml
    linear: {normal_slope: 1.5708, axial: 0.0099}
  # Cruciform fins numbered as seen from behind looking forward (paper Fig. 6). roll_deg is
  # the angle of the span axis from b2 towards b3. A fin's deflection turns it about its own
  # span axis (outward); positive deflection pushes the fin along -f3 (f3 = b1 x span).
  # Fins 1 and 3 are elevators deflecting together (delta_F1 = -delta_F3 in their own
  # conventions); fins 2 and 4 are independent rudders that also give roll control.
  layout:
    - {name: fin_1, roll_deg: 0,   mixing: {elevator: 1.0}}
    - {name: fin_2, roll_deg: 90,  mixing: {rudder_2: 1.0}}
    - {name: fin_3, roll_deg: 180, mixing: {elevator: -1.0}}
    - {name: fin_4, roll_deg: 270, mixing: {rudder_4: 1.0}}
planing:
  enabled: true
  viscous: true
  activation_width: 0.001   # m: the force is exactly zero 1 mm clear of the cavity wall
  max_wetted_length: 1.0    # m: wetted length cap when body and cavity axes are aligned
  # The transom's offset from the cavity axis, a cone where body and cavity are aligned:
  # unset, as the spec writes it (the shipped results); a length eps [m], e.g. 1.0e-6, smooths
  # it over eps (h_p moves by eps^2 / 2 offset), which the delayed 10 deg intercept needs to
  # converge (docs/model-choices.md, docs/cavity-physics.md 3.1). At most 1e-3.
  # offset_smoothing: 1.0e-6
# Actuator limits. The paper gives only the thrust range [0, 33 000] N; the rest is a choice
# of this project, physically plausible for a fin/cavitator servo. Maneuver configs may tighten
# them.
actuators:
  thrust:    {min: 0.0, max: 33000.0, rate: 20000.0}        # N, N/s
  cavitator: {min_deg: -10.0, max_deg: 10.0, rate_deg: 20.0}
  elevator:  {min_deg: -10.0, max_deg: 10.0, rate_deg: 60.0}
  rudder_2:  {min_deg: -10.0, max_deg: 10.0, rate_deg: 60.0}
  rudder_4:  {min_deg: -10.0, max_deg: 10.0, rate_deg: 60.0}
