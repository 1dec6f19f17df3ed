"""The YAML loader (config/loader.py) called directly: a stored config reads back equal, an
include with replaced values takes the rest from the named file, a file in the user's folder
wins over the shipped one of the same name, dotted overrides, the kind of a file, and the
line an error names."""

import pytest
import yaml

from supercav_cli.config.loader import (config_kind, dump_config, load_maneuver_config,
                                        load_model_config, maneuver_config_from_yaml,
                                        model_config_from_yaml, package_config, set_dotted,
                                        shipped_data)
from supercav_cli.errors import ConfigError


def test_a_dumped_config_reads_back_equal(model_config):
    assert model_config_from_yaml(dump_config(model_config), "stored") == model_config
    mcfg, _ = load_maneuver_config(package_config("maneuvers/track.yaml"), family="track")
    assert maneuver_config_from_yaml(dump_config(mcfg, width=80), "stored") == mcfg


def test_an_include_with_replaced_values_keeps_the_rest(tmp_path, model_config):
    (tmp_path / "m.yaml").write_text("vehicle: {file: torpedo.yaml, mass: 160.0}\n"
                                     "environment: environment.yaml\ntrim: {speed: 85.0}\n")
    cfg = load_model_config(tmp_path / "m.yaml")
    assert cfg.vehicle.mass == 160.0
    shipped = model_config.vehicle.model_dump()
    assert {k: v for k, v in cfg.vehicle.model_dump().items() if k != "mass"} == \
        {k: v for k, v in shipped.items() if k != "mass"}
    assert cfg.environment == model_config.environment  # not in the folder: the shipped one


def test_a_file_in_the_users_folder_wins_over_the_shipped_one(tmp_path):
    env = shipped_data("environment.yaml")
    env = {**env, "cavitation_number": 0.015}
    (tmp_path / "environment.yaml").write_text(yaml.safe_dump(env))
    (tmp_path / "m.yaml").write_text("vehicle: torpedo.yaml\nenvironment: environment.yaml\n"
                                     "trim: {speed: 85.0}\n")
    assert load_model_config(tmp_path / "m.yaml").environment.cavitation_number == 0.015


def test_set_dotted_makes_mappings_and_refuses_to_step_into_a_number():
    data = {"grid": {"intervals": 60}, "solver": None}
    assert set_dotted(data, "solver.max_iter", 500, "m.yaml", {}) == ("solver", "max_iter")
    assert data["solver"] == {"max_iter": 500}
    set_dotted(data, "mesh.max_degree", 6, "m.yaml", {})
    assert data["mesh"] == {"max_degree": 6} and data["grid"] == {"intervals": 60}
    with pytest.raises(ConfigError, match="grid.intervals: expected a mapping"):
        set_dotted(data, "grid.intervals.x", 1, "m.yaml", {})


@pytest.mark.parametrize("name,kind", [
    ("default.yaml", "model"), ("torpedo.yaml", "vehicle"), ("environment.yaml", "environment"),
    ("maneuvers/dive.yaml", "maneuver"), ("sweeps/dives.yaml", "sweep"),
    ("scenarios/dispersed.yaml", "scenario"),
])
def test_the_kind_of_every_shipped_file_is_recognized(name, kind):
    assert config_kind(shipped_data(name)) == kind


def test_an_error_names_the_line_of_the_field(tmp_path):
    text = package_config("maneuvers/dive.yaml").read_text()
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.strip().startswith("depth:"))
    lines[k] = lines[k].split(":")[0] + ": -5.0"
    (tmp_path / "d.yaml").write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as info:
        load_maneuver_config(tmp_path / "d.yaml", family="dive")
    assert str(info.value).startswith(f"{tmp_path / 'd.yaml'}:{k + 1}: dive.depth: ")
