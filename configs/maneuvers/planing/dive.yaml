# dive.yaml with the afterbody allowed to plane on the cavity wall.
# yaml-language-server: $schema=../../schemas/maneuver-dive.json
# Variant of configs/maneuvers/dive.yaml that lets the afterbody plane (issue 14); otherwise the same.
# Minimum-time dive (paper section 4, Fig. 7-11): from trim at 85 m/s back to the same trim
# state (body velocities, level attitude, zero rates) at a new depth, controls back to trim.
family: dive
description: minimum-time dive to a new depth, ending trimmed
grid:
  intervals: 60          # Radau: 60 intervals of 3 points (the paper: 80 midpoint intervals)
  spacing: uniform
# Legendre-Gauss-Radau collocation (L-stable): the plans fly with the stored controls. The
# paper's midpoint rule (scheme: midpoint) rings on the vehicle's fast roll and pitch modes
# (docs/solver.md); it stays available for reproducing the paper (configs/paper/).
transcription:
  scheme: radau
  degree: 3              # collocation points per interval (or a list, one per interval)
  controls: linear       # continuous actuator positions, rate constant on each interval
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
# The afterbody may plane on the cavity wall (the paper's open question, issue 14): no
# no-contact constraint; the planing force of model/planing.py acts whenever h_p > 0.
no_contact: {enabled: false}
dive:
  depth: 50.0            # m (--depth)
  # Hold the rudders at trim so the dive stays in the vertical plane, as in the paper. With
  # planar: false the symmetric dive is still a local optimum (the 5, 10, 20 .. 50 m family
  # stays symmetric), but continuation in other steps found a faster 3-D dive that rolls the
  # vehicle inverted (|phi| > 150 deg, roll rates ~30 rad/s with the solid-cylinder Ixx).
  planar: true
  lateral_controls: [rudder_2, rudder_4]
# Continuation (paper): the trim is the first guess, each solved dive seeds a deeper one.
# A failed step is retried with half the step down to min_step. The steps are solved with the
# paper's scheme (the midpoint rule on the paper's 80-interval grid; its solution at the target
# is kept in the file as the paper's result) and seed the target, which is then solved with the Radau
# transcription above (measured on the 50 m dive: 106 + 22 iterations, 1.2 s, against 258
# iterations, 6.2 s, for a continuation of 5 m then 10 m steps in Radau itself; every variant
# reached the same Radau optimum, T = 2.5570 s on 80 intervals; on the 60 below, 2.5589 s).
continuation: {first_step: 10.0, step: 20.0, min_step: 0.3, transcription: midpoint,
               intervals: 80}
solver: {tol: 1.0e-8, max_iter: 1000, max_wall_time: 300.0, print_level: 0, mu_strategy: adaptive,
         mumps_pivtol: 1.0e-8,
         final: {nlp_scaling: none, mu_max: 1.0e-3}}  # measured reasons: solve/ipopt.py
# The plan is flown with its stored controls (CVODES, tol) and must stay this close to the
# planned trajectory at every point (m, deg, m/s, rad/s), and end at the depth within
# `position`; otherwise it is not a result (exit code 5).
verification: {tol: 1.0e-9, position: 0.05, attitude_deg: 0.2, velocity: 0.05, rate: 0.05}
# Until it flies, the mesh is refined (at most max_refinements re-solves): every interval is
# flown alone from its planned start, and one whose error is above `tolerance` times the
# verification tolerances is split (the degree stays 3: min_degree = max_degree).
mesh: {max_refinements: 5, tolerance: 0.1, min_degree: 3, max_degree: 3, max_intervals: 400}
# C code of the block derivatives (solve/compiled.py), cached on disk, at -O0 as the shipped
# dive: this dive's blocks are the shipped dive's, so it reuses that dive's libraries (none to
# compile once the shipped dive has run). -O1 evaluates an iteration ~15 % faster, but its
# libraries are its own: 5 more, ~20 s of gcc on a 2-core machine before its first solve
# (benchmarks/README.md, "Speed (issue 28)"); the plan is bit for bit the same either way.
compiled_code: {enabled: true, flags: ["-O0"]}
