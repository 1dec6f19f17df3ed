# The dive in the paper's setting: midpoint rule, no mesh refinement (does not fly).
# yaml-language-server: $schema=../../schemas/maneuver-dive.json
# The paper's setting (Ruzzene et al. 2008, section 4): the midpoint rule on the paper's grid,
# controls constant per interval, no mesh refinement, IPOPT as in the first release. Its plans
# do not fly within the shipped tolerances (the midpoint rule rings on the vehicle's fast roll
# and pitch modes, docs/solver.md): a run ends with exit code 5 and <name>.not-verified.h5.
# Use it to reproduce the paper's numbers: supercav dive -m configs/maneuvers/paper/dive.yaml
family: dive
description: minimum-time dive to a new depth, ending trimmed
grid:
  intervals: 80          # paper: 80 uniform intervals
  spacing: uniform
transcription: midpoint  # the paper's reference scheme (alternative: trapezoidal)
final_time: {min: 0.2, max: 30.0, guess: 1.0}   # s
cost:
  time_weight: 1.0       # J = T^2 + alpha * integral |du/dt / range|^2 dt   (paper eq. 51)
  rate_weight: 0.01      # alpha = 1/100 (paper); rates normalized by each control's range
# The paper's thrust range; other limits come from the vehicle's actuators (configs/torpedo.yaml).
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
fixed_controls: {}       # e.g. {thrust: 16500.0}  (--thrust-fixed 0.5)
state_bounds:
  u: [40.0, 200.0]       # m/s, keep the vehicle in the supercavitating speed range
path: []                 # e.g. [{quantity: depth, max: 60.0}]
events: []               # e.g. [{s: 0.5, quantity: depth, min: 10.0}]
integrals: []            # e.g. [{quantity: thrust, max: 60000.0}]  (impulse, N s)
terminal: []
# Keep the afterbody off the cavity wall: transom immersion h_p <= -1 cm, so the planing force
# is exactly zero (activation width 1 mm) also between the nodes and in re-simulation (2 mm was
# not enough: the re-simulated 50 m dive grazed the wall by 1.5 mm). The paper leaves this off
# and its dives happen not to
# touch; with this model the unconstrained minimum-time dive does plane on the wall
# (peak alpha_p 2.0 deg > critical 1.71 deg at 20 m), so the shipped dive asks for no contact.
no_contact: {enabled: true, kind: clearance, margin: 0.01}
dive:
  depth: 50.0            # m (--depth)
  # Hold the rudders at trim so the dive stays in the vertical plane, as in the paper. With
  # planar: false the symmetric dive is still a local optimum (the 5, 10, 20 .. 50 m family
  # stays symmetric), but continuation in other steps found a faster 3-D dive that rolls the
  # vehicle inverted (|phi| > 150 deg, roll rates ~30 rad/s with the solid-cylinder Ixx).
  planar: true
  lateral_controls: [rudder_2, rudder_4]
# Continuation (paper): the trim is the first guess, each solved dive seeds a deeper one.
# A failed step is retried with half the step down to min_step.
continuation: {first_step: 5.0, step: 10.0, min_step: 0.3}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8}  # 1e-6 (IPOPT default): delayed pivots, 28 s instead of 0.8 s (measured)
# the shipped maneuver's tolerances, so that the flights compare
verification: {tol: 1.0e-9, position: 0.05, attitude_deg: 0.2, velocity: 0.05, rate: 0.05}
mesh: {max_refinements: 0}  # the paper's grid, as it is
