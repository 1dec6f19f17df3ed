"""`supercav design`: the vehicle's numbers optimized together with its maneuvers.

variables.py (which numbers, the configs of a design), mission.py (a design evaluated: trim,
every leg solved and flown), optimize.py (the outer loop and the sensitivities), run.py (the
design file to a result, for the command line). docs/design.md says what is solved and how.
"""
