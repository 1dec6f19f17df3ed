"""Load YAML configs into validated models with one-line, located error messages.

An error reads ``FILE:LINE: field.path: what is wrong (what is allowed)``. Includes (a file name
where a section is expected) are resolved relative to the including file, then among the
configs shipped with the package, so the defaults work from any directory.
"""

import difflib
import typing
from importlib import resources
from pathlib import Path

import yaml
from pydantic import BaseModel, ValidationError

from supercav_cli.config.schema import Environment, FinTable, ModelConfig, Trim, Vehicle


class ConfigError(Exception):
    """Invalid input; the message is one line that names the file, field and what is allowed."""


def package_config(name):
    """Path of a config shipped with the package (e.g. 'default.yaml', 'maneuvers/dive.yaml').

    Installed, the configs are the package data ``supercav_cli.configs``; running from a source
    checkout (repository root first on sys.path, as with ``python -m pytest``) they are the
    repository's ``configs/`` folder, which that package data is built from.
    """
    try:
        return Path(str(resources.files("supercav_cli.configs").joinpath(name)))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[2] / "configs" / name


DEFAULT_MODEL_CONFIG = "default.yaml"


# ----------------------------------------------------------------------------- YAML reading
def read_yaml(path):
    """Parse a YAML mapping; return (data, lines) where lines maps key paths to line numbers."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: file not found") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{where}: YAML syntax error: {problem}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}:1: expected a mapping of keys to values at the top level")
    lines = {}
    _record_lines(node, (), lines)
    return data, lines


def _record_lines(node, loc, lines):
    lines.setdefault(loc, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            lines[loc + (key.value,)] = key.start_mark.line + 1
            _record_lines(value, loc + (key.value,), lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _record_lines(item, loc + (i,), lines)


# ----------------------------------------------------------------------------- error messages
def _line_of(lines, loc):
    loc = tuple(loc)
    while loc not in lines and loc:
        loc = loc[:-1]
    return lines.get(loc, 1)


def _model_at(model, loc):
    """The pydantic model class whose fields are addressed at ``loc``, or None."""
    skip = False  # the next part is a key of a dict[str, Model], not a field
    for part in loc:
        if isinstance(part, int) or model is None or skip:
            skip = False
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        skip = typing.get_origin(field.annotation) is dict
        model = _find_model(field.annotation)
    return model


def _find_model(annotation):
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for arg in typing.get_args(annotation):
        found = _find_model(arg)
        if found is not None:
            return found
    return None


def _describe(err, model):
    loc = tuple(err["loc"])
    if err["type"] == "extra_forbidden":
        parent = _model_at(model, loc[:-1])
        allowed = sorted(parent.model_fields) if parent else []
        hint = difflib.get_close_matches(str(loc[-1]), allowed, n=1)
        text = f"unknown key '{loc[-1]}'"
        if hint:
            text += f" (did you mean '{hint[0]}'?)"
        elif allowed:
            text += f" (allowed: {', '.join(allowed)})"
        return text
    msg = err["msg"].removeprefix("Value error, ")
    if err["type"] == "missing":
        return "required field is missing"
    given = err.get("input")
    if err["type"] not in ("model_type",) and not isinstance(given, (dict, list)):
        msg += f" (got {given!r})"
    return msg


def format_validation_error(exc, model, source, lines, prefix=(), overrides=None):
    """One line for the first error of a pydantic ValidationError; a misspelt key comes first,
    since it also explains the 'missing' error of the field it was meant to be."""
    errors = exc.errors()
    err = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    loc = tuple(p for p in err["loc"] if p != "function-after")
    full = prefix + loc
    field = ".".join(str(p) for p in full) or "(top level)"
    option = (overrides or {}).get(full)
    if option:
        return f"{option}: {field}: {_describe(err, model)}"
    return f"{source}:{_line_of(lines, loc)}: {field}: {_describe(err, model)}"


def validate(model, data, source, lines, prefix=(), overrides=None):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, model, source, lines, prefix,
                                                  overrides)) from None


# ----------------------------------------------------------------------------- includes
def resolve_path(name, base_dir):
    """A referenced file: relative to the including file, else among the shipped configs."""
    candidate = Path(base_dir) / name
    if candidate.exists():
        return candidate
    shipped = package_config(name)
    return shipped if shipped.exists() else candidate


def _section(value, key, source, lines, base_dir):
    """A section given inline (mapping) or as a file name: (data, source, lines, prefix)."""
    if isinstance(value, dict):
        sub = {k[1:]: v for k, v in lines.items() if k[:1] == (key,)}
        return value, source, sub, (key,)
    if isinstance(value, str):
        path = resolve_path(value, base_dir)
        data, sub_lines = read_yaml(path)
        return data, path, sub_lines, ()
    raise ConfigError(f"{source}:{_line_of(lines, (key,))}: {key}: expected a file name or a "
                      f"mapping (got {value!r})")


# ----------------------------------------------------------------------------- model config
TOP_KEYS = {"vehicle", "environment", "trim"}


def load_model_config(path=None, speed=None, sigma=None):
    """Load the vehicle/environment/trim configuration, with command-line overrides.

    Returns a validated ModelConfig with every include resolved and inlined.
    """
    path = Path(path) if path is not None else package_config(DEFAULT_MODEL_CONFIG)
    data, lines = read_yaml(path)
    for key in data:
        if key not in TOP_KEYS:
            hint = difflib.get_close_matches(str(key), sorted(TOP_KEYS), n=1)
            extra = f" (did you mean '{hint[0]}'?)" if hint else f" (allowed: {', '.join(sorted(TOP_KEYS))})"
            raise ConfigError(f"{path}:{_line_of(lines, (key,))}: unknown key '{key}'{extra}")
    for key in ("vehicle", "environment"):
        if key not in data:
            raise ConfigError(f"{path}:1: {key}: required field is missing")
    base = path.parent

    vdata, vsource, vlines, vprefix = _section(data["vehicle"], "vehicle", path, lines, base)
    vdata = dict(vdata)
    coeffs = vdata.get("fins", {}).get("coefficients") if isinstance(vdata.get("fins"), dict) else None
    if isinstance(coeffs, dict) and isinstance(coeffs.get("table"), str):
        tpath = resolve_path(coeffs["table"], Path(vsource).parent)
        tdata, tlines = read_yaml(tpath)
        table = validate(FinTable, tdata, tpath, tlines)
        vdata["fins"] = {**vdata["fins"], "coefficients": {**coeffs, "table": table.model_dump()}}
    vehicle = validate(Vehicle, vdata, vsource, vlines, prefix=vprefix)

    edata, esource, elines, eprefix = _section(data["environment"], "environment", path, lines,
                                               base)
    overrides = {}
    if sigma is not None:
        edata = {**edata, "cavitation_number": sigma}
        overrides[eprefix + ("cavitation_number",)] = "--sigma"
    environment = validate(Environment, edata, esource, elines, prefix=eprefix,
                           overrides=overrides)

    tdata = data.get("trim") or {}
    if not isinstance(tdata, dict):
        raise ConfigError(f"{path}:{_line_of(lines, ('trim',))}: trim: expected a mapping")
    overrides = {}
    if speed is not None:
        tdata = {**tdata, "speed": speed}
        overrides[("trim", "speed")] = "--speed"
    tlines = {("trim",) + k[1:]: v for k, v in lines.items() if k[:1] == ("trim",)}
    trim = validate(Trim, tdata, path, {k[1:]: v for k, v in tlines.items()}, prefix=("trim",),
                    overrides=overrides)
    return ModelConfig(vehicle=vehicle, environment=environment, trim=trim)


def dump_config(config):
    """The fully resolved config as YAML text (stored in every output file)."""
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False, width=100)


# ----------------------------------------------------------------------------- maneuvers
def load_maneuver_config(path, overrides=None):
    """A maneuver YAML file validated against schema.Maneuver.

    ``overrides`` maps dotted field paths to (value, option name), e.g.
    {"dive.depth": (50.0, "--depth")}: the value replaces the file's, and an invalid one is
    reported against the command-line option.
    """
    from supercav_cli.config.schema import Maneuver

    path = Path(path)
    data, lines = read_yaml(path)
    named = {}
    for dotted, (value, option) in (overrides or {}).items():
        keys = dotted.split(".")
        node = data
        for k in keys[:-1]:
            if not isinstance(node.get(k), dict):
                node[k] = {}
            node = node[k]
        node[keys[-1]] = value
        named[tuple(keys)] = option
    return validate(Maneuver, data, path, lines, overrides=named), path


def model_config_from_yaml(text, source):
    """A ModelConfig from the resolved YAML stored in a result file."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ConfigError(f"{source}: stored config is not valid YAML") from None
    return validate(ModelConfig, data, source, {})


def maneuver_config_from_yaml(text, source):
    """A maneuver config from YAML text (e.g. the resolved ``maneuver_config`` stored in a
    result file), validated like a maneuver file; ``source`` names it in error messages."""
    from supercav_cli.config.schema import Maneuver

    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        raise ConfigError(f"{source}: stored maneuver config is not valid YAML") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{source}:1: expected a mapping of keys to values at the top level")
    lines = {}
    _record_lines(node, (), lines)
    return validate(Maneuver, data, source, lines)
