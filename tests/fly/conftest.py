"""The small stored dive the fly tests fly: 3 m on 8 Radau intervals (a continuation on 10
midpoint intervals), no compiled code; solved once per test module."""

import pytest

from supercav_cli.fly.study import load_plan

from helpers.cli import small_dive


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    return small_dive(tmp_path_factory.mktemp("plan"), intervals=8)


@pytest.fixture(scope="module")
def plan(plan_file):
    return load_plan(plan_file)
