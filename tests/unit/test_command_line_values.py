"""What the loader reads for the command line (config/loader.py): a ``--set`` value is read as
YAML the way a config file's values are, and ``--help`` shows the shipped configs' numbers."""

import pytest

from supercav_cli.config.loader import option_value, shipped_data, shipped_number
from supercav_cli.errors import ConfigError


@pytest.mark.parametrize("text, value", [
    ("6", 6), ("0.06", 0.06), ("false", False), ("[1, 2]", [1, 2]), ("abc", "abc"),
    ("1e-6", 1e-6),  # a number, as in a config file (YAML 1.1 alone would read a string)
    ("", None),
])
def test_a_set_value_is_read_as_a_config_file_value(text, value):
    assert option_value(text, "--set k") == value


def test_a_set_value_that_is_not_yaml_names_the_option():
    with pytest.raises(ConfigError, match=r"^--set mesh.max_degree: the value '\[1' is not YAML"):
        option_value("[1", "--set mesh.max_degree")


def test_shipped_numbers_for_help():
    assert shipped_number("default.yaml", "trim.speed") == shipped_data("default.yaml")["trim"][
        "speed"]
    assert shipped_number("maneuvers/dive.yaml", "grid.intervals") == \
        shipped_data("maneuvers/dive.yaml")["grid"]["intervals"]
    assert shipped_number("default.yaml", "trim") is None  # a mapping, not a number
    assert shipped_number("default.yaml", "trim.no_such_key") is None
    assert shipped_number("no_such_config.yaml", "trim.speed") is None  # help never fails
