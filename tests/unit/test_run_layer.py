"""The run layer (supercav_cli/run/): the delayed-cavity fallbacks are tried in the order the
docs list, the NLP build key says what a rebuild depends on, and the facade keeps the names
its callers use."""

import re
from pathlib import Path

from supercav_cli import api
from supercav_cli.run import family_solver, staged, strategies
from supercav_cli.run.values import with_value

ROOT = Path(__file__).resolve().parents[2]


def test_the_fallbacks_are_listed_in_the_docs_in_the_order_they_are_tried():
    text = (ROOT / "docs" / "solver.md").read_text()
    section = text.split("### The delayed-cavity route", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^ {3}\d\. \*\*([^*]+)\*\* \(`(\w+)`\)", section, re.M)
    assert listed == [(f.name, f.attempt.__name__) for f in strategies.FALLBACKS]


def test_the_build_key_changes_with_the_grid_and_not_with_a_bound_or_a_step():
    mcfg, _ = api.load_maneuver("dive")
    key = family_solver.build_key(mcfg)
    assert family_solver.build_key(with_value(mcfg, "no_contact.margin", 0.0)) == key
    assert family_solver.build_key(with_value(mcfg, "continuation.step", 7.0)) == key
    assert family_solver.build_key(
        with_value(mcfg, "grid.intervals", mcfg.grid.intervals + 1)) != key


def test_the_facade_re_exports_the_run_layer():
    assert api.FamilySolver is family_solver.FamilySolver
    assert api.run_family is staged.run_family and api.trim is staged.trim
    assert api.ManeuverNotConverged is staged.ManeuverNotConverged
    for name in api.__all__:
        assert hasattr(api, name), name
