# expect: a maneuver file given as a sweep file
family: dive
description: corpus maneuver
dive: {depth: 10.0}
grid: {intervals: 20}
continuation: {first_step: 5.0, step: 5.0, min_step: 0.5}
