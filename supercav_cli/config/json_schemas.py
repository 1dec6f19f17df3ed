"""JSON Schemas of the config files, generated from their pydantic models (issue 29).

An editor with a YAML language server reads the schema a file names in its first lines
(``# yaml-language-server: $schema=schemas/model.json``) and completes keys, shows each key's
description (units, what it is) and flags values outside their range. The schemas are shipped
in configs/schemas/ (written by scripts/write_schemas.py; tests/unit/test_config_schemas.py
regenerates them and compares, so they cannot go stale) and printed by `supercav schema KIND`.

The pydantic models describe a config after the loader has resolved it; a file may write
a few things more briefly, which the schemas here allow too:
- a model config's ``vehicle:`` and ``environment:`` may be a file name, an inline mapping,
  or ``{file: NAME, KEY: VALUE, ...}`` (config/loader.py _section);
- a vehicle's ``fins.coefficients.table`` may be a file name;
- a maneuver's ``transcription`` (and ``continuation.transcription``) may be a scheme's name.
The loader stays the judge: it checks what a schema cannot (e.g. names of controls, a cavity
that covers the body) and gives the one-line errors.
"""

import copy
import json
from pathlib import Path

DIALECT = "https://json-schema.org/draft/2020-12/schema"


def _model_classes():
    """{kind: (pydantic model, what the file is)}. The sweep file's model lives in a layer
    above config/ (supercav_cli/sweep/config.py): imported here, in a function, so that
    importing this module pulls in no solver code."""
    from supercav_cli.config.design import Design
    from supercav_cli.config.scenario import Scenario
    from supercav_cli.config.schema import Environment, FinTable, ModelConfig, Vehicle
    from supercav_cli.families import FAMILIES
    from supercav_cli.sweep.config import SweepFile

    kinds = {
        "model": (ModelConfig, "model config (-c): vehicle, environment, trim"),
        "vehicle": (Vehicle, "vehicle file (named by a model config's vehicle:)"),
        "environment": (Environment, "environment file (named by a model config's "
                                     "environment:)"),
        "fin-table": (FinTable, "fin coefficient table (named by a vehicle's "
                                "fins.coefficients.table)"),
    }
    for name, fam in FAMILIES.items():
        kinds[f"maneuver-{name}"] = (fam.config, f"{name} maneuver file (-m of "
                                                 f"`supercav {name}`)")
    kinds["sweep"] = (SweepFile, "sweep file (`supercav sweep FILE`)")
    kinds["scenario"] = (Scenario, "fly scenario (`supercav fly PLAN -s FILE`)")
    kinds["design"] = (Design, "design file (`supercav design FILE`)")
    return kinds


def kinds():
    """{kind: what the file is}, in the order `supercav schema` lists them."""
    return {kind: what for kind, (_, what) in _model_classes().items()}


def schema(kind):
    """The JSON Schema (a dict) of the config files of ``kind`` (KeyError if unknown)."""
    model, what = _model_classes()[kind]
    generated = model.model_json_schema()
    out = {"$schema": DIALECT, "title": f"supercav {what}"}
    out["description"] = generated.get("description", f"A supercav {what}.")
    out.update((k, v) for k, v in generated.items()
               if k not in ("title", "description", "$defs"))
    if "$defs" in generated:
        out["$defs"] = generated["$defs"]
    _allow_shorthands(kind, out)
    if kind.startswith("maneuver-"):
        _family_units(kind.removeprefix("maneuver-"), out)
    return out


def _family_units(name, out):
    """The units of a family's own numbers (its Parameters, supercav_cli/families: e.g.
    dive.depth in m) into its section's schema, where the section does not give them."""
    from supercav_cli.families import FAMILIES

    for p in FAMILIES[name].all_parameters():
        section, _, field = p.key.partition(".")
        ref = out["properties"].get(section, {}).get("$ref", "")
        props = out["$defs"].get(ref.rsplit("/", 1)[-1], {}).get("properties", {})
        if section != name or field not in props or "unit" in props[field]:
            continue
        unit = "" if p.unit in ("", "1") else p.unit
        said = props[field].get("description")  # e.g. "bounded: ..." (config/schema.py Range)
        props[field]["description"] = "; ".join(
            part for part in (f"{p.label}{', ' + unit if unit else ''}", said) if part)
        if unit:
            props[field]["unit"] = unit


def _allow_shorthands(kind, out):
    """The brief forms a file may use that the resolved models do not have (module doc)."""
    defs = out.get("$defs", {})
    if kind == "model":
        for key in ("vehicle", "environment"):
            out["properties"][key] = _file_or(out["properties"][key], key)
    if "FinCoefficients" in defs:  # in the model and the vehicle schemas
        table = defs["FinCoefficients"]["properties"]["table"]
        table["anyOf"].insert(0, {"type": "string", "description": "a fin-table file, next "
                                  "to this file or shipped (fin_table.yaml)"})
    if "Transcription" in defs:  # in every maneuver schema
        from supercav_cli.solve.schemes import SCHEMES

        names = sorted(SCHEMES)  # a plain string in the model: checked by its validator
        defs["Transcription"]["properties"]["scheme"]["enum"] = names
        defs["Transcription"] = {"anyOf": [
            {"type": "string", "enum": names, "description": "a scheme's name alone"},
            defs["Transcription"]]}


def _file_or(section, what):
    """A model config's section: a file name, the section inline, or a file with some of its
    values replaced ({file: NAME, KEY: VALUE, ...})."""
    inline = copy.deepcopy(section)
    return {"anyOf": [
        {"type": "string", "description": f"a {what} file, next to this file or shipped "
                                          f"(supercav configs lists them)"},
        inline,
        {"type": "object", "required": ["file"],
         "properties": {"file": {"type": "string", "description": f"the {what} file whose "
                                 f"values the other keys replace"}},
         "description": f"a {what} file with some of its values replaced"},
    ]}


def schema_text(kind):
    """The schema as the shipped file holds it (and `supercav schema KIND` prints it)."""
    return json.dumps(schema(kind), indent=2, ensure_ascii=False) + "\n"


def write_schemas(folder):
    """Write every kind's schema to FOLDER/<kind>.json; returns the paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for kind in kinds():
        path = folder / f"{kind}.json"
        path.write_text(schema_text(kind), encoding="utf-8")
        paths.append(path)
    return paths
