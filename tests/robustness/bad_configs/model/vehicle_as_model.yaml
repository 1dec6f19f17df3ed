# expect: a vehicle file given as a model config (-c torpedo.yaml)
name: corpus-torpedo
length: 4.0
diameter: 0.2
mass: 150.0
cg_from_nose: 2.0
inertia: {xx: 0.75, yy: 200.375, zz: 200.375}
thrust_from_nose: 4.0
cavitator: {diameter: 0.07, from_nose: 0.0}
fins:
  span: 0.25
  root_from_nose: 3.5
  coefficients: {model: linear, linear: {normal_slope: 1.5708, axial: 0.0099}}
  layout:
    - {name: fin_1, roll_deg: 0, mixing: {elevator: 1.0}}
    - {name: fin_2, roll_deg: 90, mixing: {rudder: 1.0}}
actuators:
  thrust: {min: 0.0, max: 33000.0, rate: 20000.0}
  cavitator: {min_deg: -10.0, max_deg: 10.0, rate_deg: 20.0}
  elevator: {min_deg: -10.0, max_deg: 10.0, rate_deg: 60.0}
  rudder: {min_deg: -10.0, max_deg: 10.0, rate_deg: 60.0}
environment: environment.yaml
trim: {speed: 85.0, extra_condition: least_deflection, max_pitch_deg: 15.0}
