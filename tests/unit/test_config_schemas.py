"""The JSON Schemas of the config files (issue 29): the shipped configs/schemas/*.json are the
ones generated from the pydantic models now (regenerate: python scripts/write_schemas.py),
every shipped YAML file is valid against the schema its first lines name, the schemas refuse
what the loader refuses for the simple rules (a range, a type, an unknown key), and they
carry the units and ranges an editor shows."""

import copy
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.config.json_schemas import kinds, schema, schema_text
from supercav_cli.config.loader import SCHEMA_LINE, _compose_and_construct, package_config

SCHEMAS = package_config("schemas")
SHIPPED = package_config("")
ALL_YAML = sorted(p.relative_to(SHIPPED).as_posix() for p in SHIPPED.rglob("*.yaml"))


def shipped_data(name):
    """A shipped YAML file as supercav reads it (1e-6 is a number, as in YAML 1.2)."""
    return _compose_and_construct((SHIPPED / name).read_text())[1]


def schema_of(name):
    """The schema file the YAML file's schema line names, relative to the file."""
    for line in (SHIPPED / name).read_text().splitlines()[:5]:
        match = SCHEMA_LINE.match(line)
        if match:
            return (SHIPPED / name).parent / match.group(1)
    raise AssertionError(f"{name}: no schema line")


def test_shipped_schemas_are_the_generated_ones():
    shipped = sorted(p.stem for p in SCHEMAS.glob("*.json"))
    assert shipped == sorted(kinds()), "run: python scripts/write_schemas.py"
    for kind in kinds():
        assert (SCHEMAS / f"{kind}.json").read_text() == schema_text(kind), \
            f"configs/schemas/{kind}.json is stale: run python scripts/write_schemas.py"


def validator(path):
    jsonschema = pytest.importorskip("jsonschema")
    return jsonschema.Draft202012Validator(json.loads(Path(path).read_text()))


@pytest.mark.parametrize("name", ALL_YAML)
def test_every_shipped_file_is_valid_against_its_schema(name):
    check = validator(schema_of(name))
    errors = [f"{list(e.absolute_path)}: {e.message[:200]}"
              for e in check.iter_errors(shipped_data(name))]
    assert errors == []


def errors_of(kind, data):
    check = validator(SCHEMAS / f"{kind}.json")
    return [e.message for e in check.iter_errors(data)]


def test_the_schemas_refuse_out_of_range_values_wrong_types_and_unknown_keys():
    """The schemas are no rubber stamp: what the loader refuses by a range, a type or an
    unknown key, they refuse too."""
    torpedo = shipped_data("torpedo.yaml")
    assert errors_of("vehicle", torpedo) == []
    for key, value in (("mass", -1.0), ("length", 25.0), ("length", "4 m"), ("lenght", 4.0)):
        bad = copy.deepcopy(torpedo)
        bad[key] = value
        assert errors_of("vehicle", bad), (key, value)
    dive = shipped_data("maneuvers/dive.yaml")
    for section, key, value in (("grid", "intervals", 2), ("grid", "spacing", "random"),
                                ("transcription", "scheme", "euler"),
                                ("final_time", "max", 1e4)):
        bad = copy.deepcopy(dive)
        bad[section] = {**(bad.get(section) if isinstance(bad.get(section), dict) else {}),
                        key: value}
        assert errors_of("maneuver-dive", bad), (section, key, value)
    assert errors_of("maneuver-dive", {**dive, "family": "turn"})
    # the brief forms of a model config: a file name, inline, or a file with values replaced
    model = {"vehicle": {"file": "torpedo.yaml", "mass": 160.0}, "environment": "water.yaml"}
    assert errors_of("model", model) == []
    assert errors_of("model", {**model, "trim": {"speed": 500.0}})


def test_the_schemas_show_units_and_ranges():
    vehicle = schema("vehicle")["properties"]
    assert vehicle["length"]["description"] == "body length, m"
    assert vehicle["length"]["exclusiveMinimum"] == 0 and vehicle["length"]["maximum"] == 20
    fins = schema("vehicle")["$defs"]["Fins"]["properties"]
    assert fins["span"]["description"].endswith(", m") and fins["span"]["unit"] == "m"
    trim = schema("model")["$defs"]["Trim"]["properties"]
    assert trim["speed"]["minimum"] == 40 and trim["speed"]["maximum"] == 200
    assert "m/s" in trim["speed"]["description"]
    final_time = schema("maneuver-dive")["$defs"]["FinalTime"]["properties"]
    assert final_time["max"]["unit"] == "s" and final_time["max"]["maximum"] == 600


def test_schema_command_prints_a_kind_and_refuses_an_unknown_one():
    runner = CliRunner()
    result = runner.invoke(app, ["schema", "maneuver-turn"])
    assert result.exit_code == 0, result.stderr
    assert result.stdout == (SCHEMAS / "maneuver-turn.json").read_text()
    listed = runner.invoke(app, ["schema"])
    assert listed.exit_code == 0 and [ln.split()[0] for ln in listed.stdout.splitlines()] == \
        list(kinds())
    bad = runner.invoke(app, ["schema", "modle"])
    assert bad.exit_code == 2 and "Traceback" not in bad.stderr
    (line,) = bad.stderr.strip().splitlines()
    assert "unknown kind 'modle'" in line and "did you mean 'model'" in line
