"""The small stored dive the fly tests fly: 3 m on 8 Radau intervals (a continuation on 10
midpoint intervals), no compiled code; solved once per test module."""

import pytest
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.fly.study import load_plan

from helpers.cli import maneuver_file


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("plan")
    m = maneuver_file(d, "m.yaml", **{"grid.intervals": 8, "continuation.intervals": 10,
                                      "compiled_code.enabled": False})
    res = CliRunner().invoke(app, ["dive", "--depth", "3", "-m", str(m), "-o",
                                   str(d / "dive.h5"), "-q"])
    assert res.exit_code == 0, res.output
    return d / "dive.h5"


@pytest.fixture(scope="module")
def plan(plan_file):
    return load_plan(plan_file)
