# Corpus of bad configs (issue 7): every case must fail at load time with exit code 2 and one
# line 'supercav: error: FILE:LINE: field.path: problem (allowed: ...)', before any solve, and
# leave no output. Fields:
#   file:    the config given on the command line (relative to this folder)
#   command: the supercav command; {file} is replaced by the file's path; the test adds
#            -o <tmp>/out.h5
#   code:    the expected exit code
#   expect:  fragments the message must contain (field path, what is allowed, hints)
#   names:   the file the message must name, if not `file` (an included file)
#   line:    the line the message must name (FILE:LINE:); if absent, the line marked '# <-'
#            in the named file; null: no line (the file cannot be read at all)
#   why:     what is wrong (also the first line of the file)
cases:
- file: model/mass_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - greater than 0
  why: a negative mass
- file: model/mass_zero.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - greater than 0
  why: a zero mass
- file: model/mass_quoted.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - valid number in kg
  - write it without quotes
  why: a number given as a string
- file: model/mass_boolean.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - valid number
  why: a boolean (YAML yes) for a number
- file: model/length_with_unit.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.length
  - valid number in m
  - write the number alone
  why: a length with a unit in it
- file: model/length_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.length
  - greater than 0
  why: a negative length
- file: model/diameter_above_length.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.diameter
  - diameter < length
  why: a hull wider than it is long
- file: model/cg_behind_transom.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.cg_from_nose
  - cg_from_nose < length
  why: the CG behind the transom
- file: model/thrust_behind_transom.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.thrust_from_nose
  - <= length
  why: the thrust point behind the transom
- file: model/inertia_list.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.inertia
  - valid dictionary
  why: a list where a mapping is expected
- file: model/inertia_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.inertia.yy
  - greater than 0
  why: a negative moment of inertia
- file: model/inertia_inf.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.inertia.xx
  - finite
  why: an infinite moment of inertia
- file: model/cavitator_diameter_zero.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.cavitator.diameter
  - greater than 0
  why: a zero cavitator diameter
- file: model/mass_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.masss
  - did you mean 'mass'
  why: a misspelt key (mass)
- file: model/vehicle_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicel
  - did you mean 'vehicle'
  why: a misspelt top-level key
- file: model/mass_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - required field is missing
  why: a required field left out (reported at the vehicle section)
  line: 2
- file: model/unknown_top_key.yaml
  command: trim -c {file}
  code: 2
  expect:
  - solver
  - unknown key
  - 'allowed: environment, trim, vehicle'
  why: an unknown top-level key
- file: model/span_zero.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.span
  - greater than 0
  why: a zero fin span
- file: model/fin_root_behind_transom.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.root_from_nose
  - root_from_nose <= length
  why: fins behind the transom
- file: model/fins_layout_empty.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.layout
  - at least 1 item
  why: no fins at all
- file: model/fin_names_duplicate.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.layout.1.name
  - unique names
  why: two fins with the same name
- file: model/fin_mixing_thrust.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.layout.1.mixing.thrust
  - not a fin control
  why: a fin driven by the thrust
- file: model/fin_roll_string.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.layout.1.roll_deg
  - valid number
  why: a fin angle given as a word
- file: model/coefficients_model_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.coefficients.model
  - did you mean 'linear'
  why: a misspelt choice
- file: model/coefficients_linear_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.coefficients.linear
  - required
  why: model linear without its coefficients
- file: model/actuator_min_above_max.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.elevator.min_deg
  - min < max
  why: an actuator range with min > max
- file: model/actuator_rate_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.rudder.rate_deg
  - greater than 0
  why: a negative rate limit
- file: model/actuator_mixed_units.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.cavitator
  - either min/max/rate (SI) or min_deg
  why: SI and degree limits mixed
- file: model/actuator_max_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.thrust.max
  - both a minimum and a maximum
  why: an actuator without a maximum
- file: model/actuator_nan.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.thrust.max
  - finite
  why: NaN as a limit
- file: model/actuator_misspelt_control.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators.elevatr
  - did you mean 'elevator'
  why: a misspelt control name
- file: model/actuator_missing_control.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.actuators
  - missing limits for control(s) rudder
  why: a control without limits
  line: 18
- file: model/planing_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.planing.activation_widht
  - did you mean 'activation_width'
  why: a misspelt planing key
- file: model/planing_offset_smoothing_too_large.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.planing.offset_smoothing
  - less than or equal to 0.001
  why: an offset smoothing above its range
- file: model/sigma_above_one.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation_number
  - less than or equal to 0.1
  why: a cavitation number above 1
- file: model/sigma_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation_number
  - greater than 0
  why: a negative cavitation number
- file: model/density_string.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.water_density
  - valid number
  why: a word for a number
- file: model/gravity_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.gravity
  - required field is missing
  why: a required environment field left out
  line: 23
- file: model/viscosity_list.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.kinematic_viscosity
  - valid number
  why: a list for a number
- file: model/environment_file_sigma_zero.yaml
  command: trim -c {file}
  code: 2
  expect:
  - cavitation_number
  - greater than 0
  why: an included environment file with sigma = 0 (the message names that file)
  names: model/environments/sigma_zero.yaml
- file: model/cavitation_vapour_cavity.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.depth
  - below the vapour pressure
  why: the trim's sigma is out of reach 1 m below the surface at 120 m/s (p_c below p_v)
- file: model/cavitation_submergence_below_trim.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.min_submergence
  - not less than the trim's depth 20 m
  - min_submergence < depth
  why: the trim itself would have less water above it than min_submergence keeps
- file: model/cavitation_sigma_max_uncovered.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.sigma_max
  - no longer encloses
  - sigma_max < 0.02
  why: sigma_max at which the cavity no longer encloses the body
- file: model/cavitation_sigma_min_froude.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.sigma_min
  - sigma Fr
  - sigma_min >= 0.009
  why: sigma_min below the leakage law's high-Froude range
- file: model/cavitation_ventilation_too_small.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.ventilation.max
  - gas flow of 0.41
  - m^3/s
  why: a ventilation bound below the trim's gas flow
- file: model/cavitation_model_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.model
  - '''fixed'' or ''ambient'''
  why: an unknown cavitation model
- file: model/cavitation_trim_outside_range.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.sigma_min
  - outside [sigma_min, sigma_max]
  why: the trim's sigma outside [sigma_min, sigma_max]
- file: model/cavitation_ventilation_min_above_max.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment.cavitation.ventilation.min
  - not below max
  why: ventilation min above max
- file: model/speed_too_high.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.speed
  - less than or equal to 200
  why: a speed beyond the incompressible model
- file: model/speed_negative.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.speed
  - greater than or equal to 40
  why: a negative speed
- file: model/extra_condition_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.extra_condition
  - did you mean 'least_thrust'
  why: a misspelt trim condition
- file: model/trim_planing_unknown.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.planing
  - forbid
  - allow
  why: trim.planing is forbid or allow
- file: model/vehicle_file_change_out_of_range.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.planing.offset_smoothing
  - less than or equal to 0.001
  why: a value replaced over the included vehicle file is reported at its own line
- file: model/vehicle_file_change_misspelt.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.planing.offset_smothing
  - did you mean 'offset_smoothing'
  why: a misspelt replaced key, at its own line
- file: model/vehicle_file_not_a_name.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.file
  - expected a file name
  why: the file of a section with changes must be a name
- file: model/max_pitch_90.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.max_pitch_deg
  - less than 90
  why: a pitch limit beyond 90 deg
- file: model/solver_max_iter_float.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim.solver.max_iter
  - valid integer
  why: a fraction for an iteration count
- file: model/trim_scalar.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim
  - expected a mapping
  why: a number where a section is expected
- file: model/vehicle_include_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle
  - no_such_torpedo.yaml
  - not found
  why: an include of a missing file
- file: model/vehicle_number.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle
  - expected a file name or a mapping
  why: a number where a file name is expected
- file: model/environment_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - environment
  - required field is missing
  why: no environment
  line: 1
- file: model/duplicate_key.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.mass
  - duplicate key
  - line 6
  why: a key given twice (YAML would silently keep the last)
- file: model/duplicate_section.yaml
  command: trim -c {file}
  code: 2
  expect:
  - trim
  - duplicate key
  why: a section given twice
- file: files/syntax_indent.yaml
  command: trim -c {file}
  code: 2
  expect:
  - YAML syntax error
  why: 'YAML syntax error: a key indented under a scalar'
- file: files/syntax_bracket.yaml
  command: trim -c {file}
  code: 2
  expect:
  - YAML syntax error
  why: 'YAML syntax error: an unclosed flow mapping'
  line: 6
- file: files/syntax_tab.yaml
  command: trim -c {file}
  code: 2
  expect:
  - YAML syntax error
  why: 'YAML syntax error: a tab for indentation'
- file: files/top_level_list.yaml
  command: trim -c {file}
  code: 2
  expect:
  - (top level)
  - expected a mapping
  - got a list
  why: a list instead of a mapping
- file: files/top_level_scalar.yaml
  command: trim -c {file}
  code: 2
  expect:
  - (top level)
  - expected a mapping
  why: a plain string instead of a mapping
- file: files/empty.yaml
  command: trim -c {file}
  code: 2
  expect:
  - the file is empty
  why: an empty file
  line: 1
- file: files/only_comments.yaml
  command: trim -c {file}
  code: 2
  expect:
  - the file is empty
  why: a file with only comments
  line: 1
- file: files/not_utf8.yaml
  command: trim -c {file}
  code: 2
  expect:
  - not UTF-8
  - '0xe9'
  why: Latin-1 bytes (non-UTF-8)
  line: 3
- file: files/folder.yaml
  command: trim -c {file}
  code: 2
  expect:
  - is a folder
  why: a directory given as a config
  line: null
- file: model/table_alpha_not_increasing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - alpha_deg
  - strictly increasing
  - item 2
  why: fin table angle axis not increasing
  names: tables/alpha_not_increasing.yaml
- file: model/table_immersion_not_increasing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - immersion
  - strictly increasing
  why: fin table immersion axis with a repeated value
  names: tables/immersion_not_increasing.yaml
- file: model/table_alpha_too_few.yaml
  command: trim -c {file}
  code: 2
  expect:
  - alpha_deg
  - at least 4 points
  - cubic
  why: 'three angles: too few for a cubic spline'
  names: tables/alpha_too_few.yaml
- file: model/table_immersion_range.yaml
  command: trim -c {file}
  code: 2
  expect:
  - immersion
  - '[0, 1]'
  why: immersion grid not covering [0, 1]
  names: tables/immersion_range.yaml
- file: model/table_normal_nan.yaml
  command: trim -c {file}
  code: 2
  expect:
  - normal.2.2
  - finite
  why: NaN in the coefficients
  names: tables/normal_nan.yaml
- file: model/table_alpha_inf.yaml
  command: trim -c {file}
  code: 2
  expect:
  - alpha_deg.3
  - finite
  why: inf in the angle grid
  names: tables/alpha_inf.yaml
- file: model/table_row_short.yaml
  command: trim -c {file}
  code: 2
  expect:
  - normal.3
  - row has 3 values
  - 'allowed: 4'
  why: a coefficient row one value short
  names: tables/row_short.yaml
- file: model/table_value_string.yaml
  command: trim -c {file}
  code: 2
  expect:
  - axial.3.2
  - valid number
  why: a word in the coefficients
  names: tables/value_string.yaml
- file: model/table_normal_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - normal
  - required field is missing
  why: a table without normal coefficients
  line: 2
  names: tables/normal_missing.yaml
- file: model/table_rows_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - normal
  - has 3 rows
  - 'allowed: 4 rows'
  why: a coefficient table with a row missing
  names: tables/rows_missing.yaml
- file: model/table_include_missing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.coefficients.table
  - no_such_table.yaml
  - not found
  why: a missing fin table file
- file: model/table_number.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.coefficients.table
  - expected a file name or a mapping
  why: a number for the table
- file: model/table_inline_not_increasing.yaml
  command: trim -c {file}
  code: 2
  expect:
  - vehicle.fins.coefficients.table.alpha_deg
  - strictly increasing
  why: an inline fin table with a repeated angle
- file: maneuver/intervals_string.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.intervals
  - valid integer
  why: a word for the number of intervals
- file: maneuver/intervals_one.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.intervals
  - greater than or equal to 3
  why: one interval
- file: maneuver/nodes_not_increasing.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.nodes
  - strictly increasing
  why: grid nodes not increasing
- file: maneuver/nodes_not_0_to_1.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.nodes
  - start at 0 and end at 1
  why: grid nodes not ending at 1
- file: maneuver/nodes_too_few.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.nodes
  - at least 3 nodes
  why: a grid of a single interval
- file: maneuver/nodes_intervals_disagree.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - grid.intervals
  - does not match
  why: explicit nodes and a different interval count
- file: maneuver/spacing_misspelt.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - grid.spacing
  - did you mean 'geometric'
  why: a misspelt grid spacing
- file: maneuver/ratio_with_uniform.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - grid.ratio
  - no effect
  why: a geometric ratio with uniform spacing
- file: maneuver/final_time_min_above_max.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - final_time.min
  - above max
  why: final_time bounds with min > max
- file: maneuver/final_time_guess_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - final_time.guess
  - outside [min, max]
  why: a final-time guess outside its bounds
- file: maneuver/final_time_negative.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - final_time.min
  - greater than 0
  why: a negative final time
- file: maneuver/actuator_min_above_max.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - actuators.thrust.min
  - min < max
  why: an actuator override with min > max
- file: maneuver/actuator_unknown_control.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - actuators.rudder_3
  - unknown control
  - did you mean 'rudder_4'
  why: an override for a control the vehicle lacks
- file: maneuver/fixed_control_unknown.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - fixed_controls.thrus
  - did you mean 'thrust'
  why: a misspelt control in fixed_controls
- file: maneuver/fixed_control_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - fixed_controls.thrust
  - outside the actuator bounds
  - '[0, 33000]'
  why: a held control beyond its limits
- file: maneuver/fixed_control_string.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - fixed_controls.thrust
  - valid number
  why: a word for a held control value
- file: maneuver/fixed_controls_list.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - fixed_controls
  - valid dictionary
  why: a list where a mapping is expected
- file: maneuver/state_bounds_min_above_max.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.u
  - above max
  why: state bounds with min > max
- file: maneuver/state_bounds_unknown_state.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.speed
  - unknown state
  - 'allowed: u, v, w'
  why: a state bound on a name that is not a state
- file: maneuver/state_bounds_trim_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.u
  - trim value of u
  - outside [100, 200]
  why: the initial trim outside the state bounds
- file: maneuver/state_bounds_start_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.z
  - start value 0
  - outside [-100, -10]
  why: the start position outside the bounds of z
- file: maneuver/state_bounds_one_value.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.u
  - item 1 is missing
  why: a state bound with one number
- file: maneuver/state_bounds_inf.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - state_bounds.u.1
  - finite
  why: an infinite state bound
- file: maneuver/path_min_above_max.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path.0.min
  - above max
  why: a path constraint with min > max
- file: maneuver/path_unknown_quantity.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path.0.quantity
  - unknown quantity 'dept'
  - did you mean 'depth'
  why: an unknown quantity name
- file: maneuver/path_no_bounds.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path.0
  - needs a min or a max
  why: a path constraint without bounds
- file: maneuver/path_start_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path.0
  - start value of depth
  - outside [5, 60]
  why: a path bound the start violates
- file: maneuver/path_deg_and_si.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path.0
  - not both
  why: radian and degree bounds mixed
- file: maneuver/path_not_list.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - path
  - valid list
  why: a mapping where a list is expected
- file: maneuver/event_s_outside.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - events.0.s
  - less than or equal to 1
  why: an event after the end (s > 1)
- file: maneuver/integral_unknown_quantity.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - integrals.0.quantity
  - unknown quantity 'impulse'
  why: an integral of an unknown quantity
- file: maneuver/terminal_deg_min_above_max.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - terminal.0.min_deg
  - above max_deg
  why: terminal bounds in degrees with min > max
- file: maneuver/family_misspelt.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - family
  - did you mean 'dive'
  why: a misspelt family
- file: maneuver/dive_section_missing.yaml
  command: dive --maneuver {file}
  code: 2
  expect:
  - family
  - needs a 'dive' section
  why: a dive without its dive section
- file: maneuver/unused_turn_section.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - turn
  - not used by family 'dive'
  why: a turn section in a dive file
- file: maneuver/continuation_missing.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - continuation
  - required field is missing
  why: no continuation section
  line: 2
- file: maneuver/continuation_misspelt.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - continuaton
  - did you mean 'continuation'
  why: a misspelt section name
- file: maneuver/min_step_too_large.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - continuation.min_step
  - exceeds
  why: a minimum continuation step above the first step
- file: maneuver/rate_weight_negative.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - cost.rate_weight
  - greater than or equal to 0
  why: a negative rate weight
- file: maneuver/transcription_misspelt.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - transcription
  - did you mean 'midpoint'
  why: a misspelt transcription
- file: maneuver/solver_max_iter_zero.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - solver.max_iter
  - greater than 0
  why: zero iterations
- file: maneuver/solver_quasi_newton_negative.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - solver.quasi_newton_first
  - greater than or equal to 0
  why: a negative number of L-BFGS iterations for the delayed cavity
- file: maneuver/solver_unknown_option.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - solver.tolerance
  - unknown key
  - 'allowed: final, max_cpu_time, max_iter'
  why: an option IPOPT is not given
- file: maneuver/no_contact_kind_misspelt.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - no_contact.kind
  - did you mean 'clearance'
  why: a misspelt no-contact kind
- file: maneuver/depth_negative.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - dive.depth
  - greater than 0
  why: a negative dive depth
- file: maneuver/lateral_control_unknown.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - dive.lateral_controls.1
  - unknown control 'rudder_3'
  why: an unknown lateral control
- file: maneuver/turn_file_for_dive.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - family
  - '''turn'' maneuver file'
  - 'allowed here: dive'
  why: a turn file given to the dive command
- file: maneuver/heading_too_large.yaml
  command: turn --maneuver {file} --nodes 4
  code: 2
  expect:
  - turn.heading_deg
  - less than or equal to 180
  why: a heading change beyond 180 deg
- file: maneuver/track_distance_zero.yaml
  command: track --maneuver {file} --nodes 4
  code: 2
  expect:
  - track.distance
  - greater than 0
  why: a zero target distance
- file: maneuver/syntax_colon.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - YAML syntax error
  why: 'YAML syntax error: two colons on one line'
- file: maneuver/not_mapping.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - (top level)
  - expected a mapping
  why: a flow list instead of a mapping
- file: sweep/chains_empty.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains
  - at least 1 item
  why: a sweep without chains
- file: sweep/chain_empty.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.1
  - at least 1 item
  why: an empty chain
- file: sweep/after_failure_unknown.yaml
  command: sweep {file}
  code: 2
  expect:
  - after_failure
  - continue
  - stop
  why: after_failure is continue or stop
- file: sweep/family_unknown.yaml
  command: sweep {file}
  code: 2
  expect:
  - family
  - did you mean 'dive'
  why: an unknown family
- file: sweep/parameter_unknown.yaml
  command: sweep {file}
  code: 2
  expect:
  - parameter
  - did you mean 'depth'
  why: a misspelt parameter
- file: sweep/parameter_of_other_family.yaml
  command: sweep {file}
  code: 2
  expect:
  - parameter
  - does not vary in a dive family
  - 'allowed: depth, alpha, time_weight, or a dotted key'
  why: a turn parameter in a dive sweep
- file: sweep/value_duplicate.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.1.0
  - already in chains.0.1
  why: the same depth twice
- file: sweep/value_string.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.0.1
  - valid number
  why: a word among the values
- file: sweep/value_nan.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.1.0
  - finite
  why: NaN among the values
- file: sweep/value_out_of_range.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.0.0
  - greater than 0
  - dive.depth
  why: a negative depth
- file: sweep/heading_out_of_range.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.0.1
  - less than or equal to 180
  - turn.heading_deg
  why: a heading change beyond 180 deg
- file: sweep/chains_flat.yaml
  command: sweep {file}
  code: 2
  expect:
  - chains.0
  - valid list
  why: a flat list of values instead of chains
- file: sweep/settings_misspelt.yaml
  command: sweep {file}
  code: 2
  expect:
  - settings.dive.depht
  - did you mean 'depth'
  why: a misspelt maneuver field in settings
- file: sweep/settings_unknown_control.yaml
  command: sweep {file}
  code: 2
  expect:
  - fixed_controls.thrsut
  - did you mean 'thrust'
  why: a misspelt control in settings
- file: sweep/settings_out_of_range.yaml
  command: sweep {file}
  code: 2
  expect:
  - settings.grid.intervals
  - greater than or equal to 3
  why: a setting out of its range
- file: sweep/settings_sets_parameter.yaml
  command: sweep {file}
  code: 2
  expect:
  - settings.dive.depth
  - swept parameter
  why: a setting for the swept parameter itself
- file: sweep/settings_list.yaml
  command: sweep {file}
  code: 2
  expect:
  - settings.grid.nodes
  - valid number
  why: a list as a setting value
- file: sweep/maneuver_missing.yaml
  command: sweep {file}
  code: 2
  expect:
  - maneuver
  - no_such_dive.yaml
  - not found
  why: a maneuver file that does not exist
- file: sweep/maneuver_other_family.yaml
  command: sweep {file}
  code: 2
  expect:
  - family
  - '''turn'' maneuver file'
  why: a turn maneuver in a dive sweep
  names: maneuver/turn_file_for_dive.yaml
- file: sweep/config_missing.yaml
  command: sweep {file}
  code: 2
  expect:
  - config
  - no_such_model.yaml
  - not found
  why: a model config that does not exist
- file: sweep/config_bad.yaml
  command: sweep {file}
  code: 2
  expect:
  - vehicle.mass
  - greater than 0
  why: a sweep whose model config is invalid
  names: model/mass_negative.yaml
- file: sweep/chains_misspelt.yaml
  command: sweep {file}
  code: 2
  expect:
  - chain
  - did you mean 'chains'
  why: a misspelt key
- file: sweep/parameter_missing.yaml
  command: sweep {file}
  code: 2
  expect:
  - parameter
  - required field is missing
  why: no parameter
  line: 2
- file: sweep/empty.yaml
  command: sweep {file}
  code: 2
  expect:
  - the file is empty
  why: an empty sweep file
  line: 1
- file: model/vehicle_as_model.yaml
  command: trim -c {file}
  code: 2
  line: 1
  expect:
  - this looks like a vehicle file, not a model config
  - 'the vehicle: key of a model config'
  why: a vehicle file given as a model config (-c torpedo.yaml)
- file: maneuver/model_as_maneuver.yaml
  command: dive -m {file}
  code: 2
  line: 1
  expect:
  - this looks like a model config, not a maneuver file
  - -c/--config
  why: a model config given as a maneuver file
- file: sweep/maneuver_as_sweep.yaml
  command: sweep {file}
  code: 2
  line: 1
  expect:
  - this looks like a maneuver file, not a sweep file
  - -m/--maneuver
  why: a maneuver file given as a sweep file
- file: maneuver/depth_with_unit.yaml
  command: dive --maneuver {file} --nodes 4
  code: 2
  expect:
  - dive.depth
  - valid number in m
  - write the number alone
  why: a dive depth with its unit written in
