"""Load YAML configs into validated models with one-line, located error messages.

An error reads ``FILE:LINE: field.path: what is wrong (what is allowed)``. Includes (a file name
where a section is expected) are resolved relative to the including file, then among the
configs shipped with the package, so the defaults work from any directory.

The loader sits above the families (supercav_cli/families): a maneuver file is validated
against its family's config class, which extends the schemas of config/schema.py below them.
"""

import difflib
import math
import os
import re
import stat
import typing
from importlib import resources
from pathlib import Path

import yaml
from pydantic import BaseModel, ValidationError

from supercav_cli.config.errors import ConfigError
from supercav_cli.config.schema import (Environment, FieldError, FinTable, ManeuverBase,
                                        ModelConfig, Trim, Vehicle)
from supercav_cli.families import FAMILIES
from supercav_cli.model.states import STATE
from supercav_cli.problem.quantities import DERIVED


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
class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """SafeLoader that also reads 1e-6 and 6.0e4 as numbers, as YAML 1.2 does (YAML 1.1, and
    so PyYAML, wants a dot and a signed exponent: 1.0e-6, 6.0e+4, and reads the others as
    strings, which the strict number fields would then refuse).

    libyaml's parser (CSafeLoader) where PyYAML was built with it: it composes the same nodes,
    with the same line marks, about 10x faster than the pure-Python one."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))

# key-path -> line maps of the files read so far (by path), so that checks made after
# validation (maneuver builders, cross-file checks) can still name the line: see located()
_LINES = {}


def read_yaml(path, included_by=None):
    """Parse a YAML mapping; return (data, lines) where lines maps key paths to line numbers.

    ``included_by`` ("FILE:LINE: key") names the place that referred to this file, for a
    missing file."""
    path = Path(path)
    try:
        info = os.stat(path)
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError
        if not stat.S_ISREG(info.st_mode):
            raise ConfigError(f"{included_by or path}: {_short(str(path))} is not a regular "
                              f"file (a device, FIFO or socket; allowed: a YAML file)")
        if info.st_size > MAX_YAML_BYTES:
            raise ConfigError(f"{included_by or path}: {_short(str(path))} is "
                              f"{info.st_size / 1e6:.1f} MB (allowed: a YAML file of at most "
                              f"{MAX_YAML_BYTES / 1e6:g} MB)")
        raw = path.read_bytes()
    except FileNotFoundError:
        if included_by:
            raise ConfigError(f"{included_by}: included file '{path}' not found (allowed: a "
                              f"file next to the including file or a shipped config)") from None
        raise ConfigError(f"{path}: file not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder (allowed: a YAML file)") from None
    except OSError as exc:
        where = included_by or str(path)
        raise ConfigError(_one_line(f"{where}: cannot read {_short(str(path))} "
                                    f"({exc.strerror or exc})")) from None
    except ValueError as exc:  # e.g. a NUL byte in the name
        where = included_by or str(path)
        raise ConfigError(_one_line(f"{where}: invalid file name {_short(str(path))} ({exc})")) \
            from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ConfigError(f"{path}:{line}: not UTF-8 text: byte 0x{raw[exc.start]:02x} at "
                          f"offset {exc.start} (allowed: a UTF-8 YAML file)") from None
    try:
        node, data = _compose_and_construct(text, lambda node: _check_expansion(node, path))
    except RecursionError:  # PyYAML parses nested collections recursively
        raise ConfigError(f"{path}: the YAML nests too deeply (allowed: a config nested a "
                          f"few levels)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark else f"{path}:1"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"{where}: YAML syntax error: {_one_line(problem)}") from None
    if data is None and (node is None or isinstance(node, yaml.ScalarNode)):
        raise ConfigError(f"{path}:1: the file is empty (allowed: a mapping of keys to values)")
    if not isinstance(data, dict):
        kind = {list: "a list", str: "a string", bool: "a boolean", int: "a number",
                float: "a number"}.get(type(data), f"a {type(data).__name__} value")
        raise ConfigError(f"{path}:{node.start_mark.line + 1}: (top level): expected a mapping "
                          f"of keys to values, got {kind}")
    lines = {}
    _record_lines(node, (), lines, path)
    _LINES[str(path)] = lines
    return data, lines


def _compose_and_construct(text, check=None):
    """(node graph, data) of a YAML text, parsed once: the graph is composed, ``check``ed
    (aliases that expand too far are refused before anything is built from them) and then
    constructed into Python values."""
    if isinstance(text, str):  # libyaml reads UTF-8 bytes: a lone surrogate cannot be one
        try:
            text = text.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise yaml.YAMLError(f"not UTF-8 text: character {exc.start} is a lone "
                                 f"surrogate") from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if check is not None:
            check(node)
        return node, (None if node is None else loader.construct_document(node))
    finally:
        loader.dispose()


def parse_stored_yaml(text):
    """The data of a YAML text supercav wrote itself (the configs stored in a result file),
    parsed by the configs' own loader (libyaml where present: reading an 18-case sweep's
    stored configs with PyYAML's pure-Python parser took seconds). Raises yaml.YAMLError."""
    return _compose_and_construct(text)[1]


def shipped_data(name):
    """The parsed data of a shipped config (e.g. for --help); parsed once per process."""
    if name not in _SHIPPED:
        _SHIPPED[name] = _compose_and_construct(package_config(name).read_text())[1]
    return _SHIPPED[name]


_SHIPPED = {}


def shipped_number(name, key):
    """The number at the dotted ``key`` of the shipped config ``name`` (``"default.yaml"``,
    ``"trim.speed"``), or None where there is none: for help texts, which must not fail."""
    try:
        data = shipped_data(name)
        for part in key.split("."):
            data = data[part]
    except (OSError, ValueError, yaml.YAMLError, KeyError, TypeError):
        return None
    return data if isinstance(data, (int, float)) else None


def option_value(text, option):
    """A value given on the command line, read as YAML as a config file's values are
    (``--set mesh.max_degree=6``: 6; ``=1e-6``: a number; ``=false``: False); a text that is
    not YAML is a ConfigError naming ``option``."""
    try:
        return _compose_and_construct(text)[1]
    except yaml.YAMLError:
        raise ConfigError(f"{option}: the value {text!r} is not YAML") from None


# Limits of what a config file may be: configs are a few kB; anything far larger, or aliases
# that expand a small file into millions of values (a "billion laughs" file), is refused
# before it is expanded instead of hanging the command and filling the memory.
MAX_YAML_BYTES = 1_000_000
MAX_YAML_VALUES = 100_000  # mapping keys, values and list items after alias expansion


def _check_expansion(root, path):
    """Refuse a YAML node graph whose aliases expand beyond MAX_YAML_VALUES nodes or refer to
    themselves; counted on the composed graph, without expanding it."""
    sizes, open_ = {}, set()

    def size(node):
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in open_:
            raise ConfigError(f"{path}:{node.start_mark.line + 1}: a YAML alias refers to "
                              f"itself (allowed: plain values; aliases only of finished ones)")
        open_.add(key)
        if isinstance(node, yaml.MappingNode):
            n = 1 + sum(size(k) + size(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n = 1 + sum(size(item) for item in node.value)
        else:
            n = 1
        open_.discard(key)
        sizes[key] = n
        if n > MAX_YAML_VALUES:
            raise ConfigError(f"{path}:{node.start_mark.line + 1}: the YAML aliases expand to "
                              f"more than {MAX_YAML_VALUES} values (allowed: a config of at "
                              f"most {MAX_YAML_VALUES} values once aliases are expanded)")
        return n

    if root is not None:
        size(root)


def _one_line(text):
    return " ".join(str(text).split())


def _record_lines(node, loc, lines, path):
    lines.setdefault(loc, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        first = {}
        for key, value in node.value:
            if isinstance(key, yaml.ScalarNode) and key.value != "<<":
                if key.value in first:
                    field = ".".join(str(p) for p in loc + (key.value,))
                    raise ConfigError(f"{path}:{key.start_mark.line + 1}: {field}: duplicate key, "
                                      f"already given on line {first[key.value]} (allowed: "
                                      f"each key once)")
                first[key.value] = key.start_mark.line + 1
                lines[loc + (key.value,)] = key.start_mark.line + 1
                _record_lines(value, loc + (key.value,), lines, path)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _record_lines(item, loc + (i,), lines, path)


def _located(source, *loc):
    """"FILE:LINE" of the key path ``loc`` in a file read before (for checks made after
    validation); the line of the nearest enclosing key that exists."""
    lines = _LINES.get(str(source))
    return f"{source}:{_line_of(lines, loc)}" if lines is not None else str(source)


located = _located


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


_TYPE_TAGS = {"float", "int", "str", "bool", "dict", "list", "tuple", "none"}


def _data_loc(data, loc):
    """The error location as a key path into the data: pydantic adds the names of union
    members and validators (e.g. 'float', 'function-after[...]') that are not keys."""
    out, node = [], data
    for i, part in enumerate(loc):
        if isinstance(node, dict) and part in node:
            out.append(part)
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            out.append(part)
            node = node[part]
        elif (i == len(loc) - 1 and isinstance(part, (str, int)) and "[" not in str(part)
              and " " not in str(part)  # a union member's tag (config/scenario.Draw)
              and str(part) not in _TYPE_TAGS and isinstance(node, (dict, list))):
            out.append(part)  # a missing field (or tuple item) or an unknown key
            node = None
    return tuple(out)


def _unit_at(model, loc):
    """The unit of the number field at ``loc`` (config/schema.py Range(unit=...); "deg" for a
    name ending in _deg), or None."""
    parent = _model_at(model, loc[:-1]) if loc else None
    field = parent.model_fields.get(str(loc[-1])) if parent is not None else None
    if field is None:
        return None
    for info in [field, *(m for a in typing.get_args(field.annotation)
                          for m in getattr(a, "__metadata__", ()))]:
        extra = getattr(info, "json_schema_extra", None)
        if isinstance(extra, dict) and extra.get("unit"):
            return extra["unit"]
    family = model.model_fields.get("family")  # a maneuver: its family's own numbers
    if family is not None and isinstance(family.default, str):
        key = ".".join(str(part) for part in loc)
        fam = FAMILIES.get(family.default)
        for p in fam.all_parameters() if fam else ():
            if p.key == key and p.unit not in ("", "1"):
                return p.unit
    return "deg" if str(loc[-1]).endswith("_deg") else None


def _number_hint(given):
    """How to write a number that was given as a string: "'0.3'" without the quotes, "4 m"
    without its unit (the field's unit is fixed: config/schema.py)."""
    if not isinstance(given, str):
        return ""
    try:
        float(given)
        return "; write it without quotes"
    except ValueError:
        pass
    return "; write the number alone" if re.match(r"\s*[-+]?\.?[0-9]", given) else ""


def _short(value):
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _describe(err, model, loc):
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
    if err["type"] == "missing":
        if loc and isinstance(loc[-1], int):
            return f"item {loc[-1]} is missing (allowed: [min, max])"
        return "required field is missing"
    msg = err["msg"].removeprefix("Value error, ")
    given = err.get("input")
    if err["type"] == "literal_error":
        choices = re.findall(r"'([^']*)'", str(err.get("ctx", {}).get("expected", "")))
        hint = difflib.get_close_matches(str(given), choices, n=1)
        msg = f"{msg} (got {_short(given)})"
        return msg + (f" (did you mean '{hint[0]}'?)" if hint else "")
    if err["type"] in ("float_type", "int_type", "bool_type", "string_type", "dict_type",
                       "list_type", "tuple_type", "model_type", "float_parsing", "int_parsing",
                       "int_from_float", "model_attributes_type"):
        kind = type(given).__name__
        if given is None:
            return f"{msg} (got nothing: an empty value or null)"
        kind = {"dict": "a mapping", "list": "a list", "str": "a string", "bool": "a boolean",
                "float": "a number", "int": "an integer"}.get(kind, kind)
        got = f"got {kind}{'' if isinstance(given, (dict, list)) else ' ' + _short(given)}"
        unit = _unit_at(model, loc) if err["type"] in ("float_type", "float_parsing") else None
        if unit:  # "Input should be a valid number in m (got a string '4 m'; ...)"
            return f"{msg} in {unit} ({got}{_number_hint(given)})"
        return f"{msg} ({got})"
    if err["type"] == "finite_number":
        return f"{msg} (got {_short(given)}; allowed: a finite number, not NaN or inf)"
    if not isinstance(given, (dict, list)) and err["type"] != "value_error":
        msg += f" (got {_short(given)})"
    return msg


def format_validation_error(exc, model, source, lines, prefix=(), overrides=None, data=None):
    """One line for the first error of a pydantic ValidationError; a misspelt key comes first,
    since it also explains the 'missing' error of the field it was meant to be.

    ``overrides`` maps a key path to the option that set it: a string (e.g. "--depth"), or
    (location, label) to report it at another file's line under another field name."""
    errors = exc.errors()
    err = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    loc = tuple(err["loc"])
    loc = _data_loc(data, loc) if data is not None else tuple(
        p for p in loc if not str(p).startswith("function-"))
    cause = (err.get("ctx") or {}).get("error")
    if isinstance(cause, FieldError):
        loc = loc + cause.loc
    full = prefix + loc
    field = ".".join(str(p) for p in full) or "(top level)"
    text = _one_line(_describe(err, model, loc))
    overrides = overrides or {}
    option = overrides.get(full) or next(  # set there, or set within or around it
        (o for k, o in overrides.items() if full and (k[:len(full)] == full or
                                                       full[:len(k)] == k)), None)
    if isinstance(option, tuple):
        where, label = option
        return f"{where}: {label}: {text}"
    if option:
        return f"{option}: {field}: {text}"
    return f"{source}:{_line_of(lines, loc)}: {field}: {text}"


def validate(model, data, source, lines, prefix=(), overrides=None):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(exc, model, source, lines, prefix,
                                                  overrides, data)) from None


# ----------------------------------------------------------------------------- includes
def resolve_path(name, base_dir):
    """A referenced file: relative to the including file, else among the shipped configs."""
    candidate = Path(os.path.normpath(Path(base_dir) / name))
    if path_exists(candidate):
        return candidate
    shipped = package_config(name)
    return shipped if path_exists(shipped) else candidate


def path_exists(path):
    try:
        return path.exists()
    except (OSError, ValueError):  # a name too long, with a NUL byte, ...: read_yaml says why
        return False


# ----------------------------------------------------------------------------- finding configs
# The shipped folders a command looks names up in, and what their configs are called
SHIPPED_FOLDERS = {"": "model config", "maneuvers/": "maneuver", "sweeps/": "sweep",
                   "scenarios/": "scenario", "designs/": "design"}
# The first lines of every shipped config name its JSON Schema (configs/schemas/), whose file
# name is the config's kind: "# yaml-language-server: $schema=../schemas/maneuver-dive.json"
SCHEMA_LINE = re.compile(r"^#\s*yaml-language-server:\s*\$schema=(\S+)\s*$")


def find_config(name, folder=""):
    """The file a name on the command line means (``-c``, ``-m``, ``-s``, ``supercav sweep``):
    the file itself if it exists, else NAME.yaml for a name without a suffix, else the shipped
    config of that name under ``folder`` (a key of SHIPPED_FOLDERS: ``-c delayed.yaml``,
    ``-m planing/dive.yaml``, ``supercav sweep dives``). A name that is none of these is
    refused with the nearest shipped names."""
    path = Path(name)
    local = [path] if path.suffix else [path, path.with_name(path.name + ".yaml")]
    shipped = [] if path.is_absolute() else [package_config(f"{folder}{p.as_posix()}")
                                             for p in local]
    for candidate in local + shipped:
        if path_exists(candidate):
            return candidate
    if path.is_absolute() or not _missing(path):
        return path  # read_yaml says what is wrong with it
    what = SHIPPED_FOLDERS.get(folder, "config")
    typed = local[-1].as_posix()
    hints = difflib.get_close_matches(typed, shipped_names(folder), n=3, cutoff=0.7)
    hint = f"did you mean {' or '.join(hints)}? " if hints else ""
    for other, kind in SHIPPED_FOLDERS.items():  # e.g. -m dives.yaml: a shipped sweep
        if other != folder and typed in shipped_names(other):
            hint = f"the shipped {typed} is a {kind}, not a {what}; " + hint
    raise ConfigError(f"{path}: file not found (not here, nor a shipped {what} of that name; "
                      f"{hint}`supercav configs` lists the shipped ones)")


def _missing(path):
    """Whether ``path`` names no file (and is not, e.g., a name the system refuses: read_yaml
    says why for those)."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return True
    except (OSError, ValueError):
        return False
    return False


def shipped_names(folder=""):
    """The names of the shipped configs under ``folder`` as a command takes them ("dive.yaml",
    "paper/dive.yaml"); in the top folder only the model configs (not the vehicle,
    environment and fin-table files they include)."""
    root = package_config(folder)
    if not folder:
        return sorted(p.name for p in root.glob("*.yaml") if shipped_kind(p) == "model")
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*.yaml"))


def shipped_kind(path):
    """The kind of a shipped config, from its schema line (its schema's file name: "model",
    "vehicle", "maneuver-dive", ...), or None."""
    with open(path, encoding="utf-8") as f:
        for line, _ in zip(f, range(5)):
            match = SCHEMA_LINE.match(line.strip())
            if match:
                return Path(match.group(1)).stem
    return None


# ----------------------------------------------------------------------------- the kind of a file
_KIND_NAMES = {"model": "a model config", "vehicle": "a vehicle file",
               "environment": "an environment file", "fin-table": "a fin table",
               "maneuver": "a maneuver file", "sweep": "a sweep file",
               "scenario": "a fly scenario", "design": "a design file"}
_KIND_USE = {
    "model": "a model config goes with -c/--config",
    "vehicle": "a vehicle file is named in the vehicle: key of a model config (as in the "
               "shipped default.yaml: vehicle: torpedo.yaml)",
    "environment": "an environment file is named in the environment: key of a model config "
                   "(as in the shipped default.yaml)",
    "fin-table": "a fin table is named in fins.coefficients.table of a vehicle file (as in "
                 "the shipped torpedo.yaml)",
    "maneuver": "a maneuver file goes with -m/--maneuver of its family's command",
    "sweep": "a sweep file is run with 'supercav sweep FILE'",
    "scenario": "a scenario goes with 'supercav fly PLAN -s FILE'",
    "design": "a design file is run with 'supercav design FILE'",
}
_KIND_ALLOWED = {
    "model": "a model config with vehicle, environment and trim",
    "maneuver": "a maneuver file with family, its section and grid, bounds, ...",
    "sweep": "a sweep file with family, parameter and chains",
    "scenario": "a fly scenario with parameters, current, sensors, ...",
    "design": "a design file with variables and mission",
}


def _kind_keys():
    """The top-level keys of each kind of config file ('description' left out: several kinds
    have it). The sweep file's model (sweep/config.py) is in a layer above this module: its
    keys are written out here."""
    from supercav_cli.config.design import Design
    from supercav_cli.config.scenario import Scenario

    keys = {"model": set(TOP_KEYS), "vehicle": set(Vehicle.model_fields),
            "environment": set(Environment.model_fields),
            "fin-table": set(FinTable.model_fields),
            "maneuver": set(ManeuverBase.model_fields) | {"family"} | set(FAMILIES),
            "sweep": {"family", "parameter", "chains", "settings", "after_failure", "maneuver",
                      "config"},
            "scenario": set(Scenario.model_fields),
            "design": set(Design.model_fields) - {"config"}}
    return {kind: names - {"description"} for kind, names in keys.items()}


def config_kind(data):
    """The kind of config (a key of _KIND_NAMES) whose top-level keys a parsed mapping shares
    most, or None when no kind, or two equally, fit."""
    scores = {kind: len(keys & set(data)) for kind, keys in _kind_keys().items()}
    best = max(scores.values())
    winners = [k for k, n in scores.items() if n == best]
    return winners[0] if best > 0 and len(winners) == 1 else None


def check_kind(data, expected, source):
    """Refuse a file of another kind than ``expected`` in one line that says what it is and
    where it goes (``-c torpedo.yaml``: a vehicle file given as a model config)."""
    kind = config_kind(data)
    if kind is None or kind == expected:
        return
    raise ConfigError(f"{source}:1: (top level): this looks like {_KIND_NAMES[kind]}, not "
                      f"{_KIND_NAMES[expected]}: {_KIND_USE[kind]} (allowed here: "
                      f"{_KIND_ALLOWED[expected]})")


def _include(value, key, source, lines, base_dir, loc=None, prefix=()):
    """(path, data, lines) of a file named at ``loc`` (default (key,)) of ``source``."""
    loc = loc or (key,)
    field = ".".join(str(p) for p in prefix + loc)
    if not value.strip():
        raise ConfigError(f"{source}:{_line_of(lines, loc)}: {field}: empty file name "
                          f"(allowed: a file name or a mapping)")
    path = resolve_path(value, base_dir)
    data, sub_lines = read_yaml(path, included_by=f"{source}:{_line_of(lines, loc)}: {field}")
    return path, data, sub_lines


def _section(value, key, source, lines, base_dir):
    """A section given inline (mapping), as a file name, or as a file with some of its values
    replaced (``{file: NAME, KEY: VALUE, ...}``: the file's data with the given keys merged
    over it, mappings key by key): (data, source, lines, prefix, overrides), ``overrides``
    for ``validate``, so that an invalid replaced value is reported at its own line."""
    if isinstance(value, dict) and "file" in value:
        name = value["file"]
        if not isinstance(name, str):
            raise ConfigError(f"{source}:{_line_of(lines, (key, 'file'))}: {key}.file: "
                              f"expected a file name (got {_short(name)})")
        path, data, sub_lines = _include(name, key, source, lines, base_dir, loc=(key, "file"))
        changes = {k: v for k, v in value.items() if k != "file"}
        replaced = []
        merged = _merge(data, changes, (), replaced)
        overrides = {loc: (f"{source}:{_line_of(lines, (key,) + loc)}",
                           ".".join(str(p) for p in (key,) + loc)) for loc in replaced}
        return merged, path, sub_lines, (), overrides
    if isinstance(value, dict):
        sub = {k[1:]: v for k, v in lines.items() if k[:1] == (key,)}
        return value, source, sub, (key,), {}
    if isinstance(value, str):
        path, data, sub_lines = _include(value, key, source, lines, base_dir)
        return data, path, sub_lines, (), {}
    raise ConfigError(f"{source}:{_line_of(lines, (key,))}: {key}: expected a file name or a "
                      f"mapping (got {_short(value)})")


def _merge(base, changes, loc, replaced):
    """``base`` with ``changes`` merged over it (mappings key by key, anything else
    replaced); the key path of every replaced value goes into ``replaced``."""
    out = dict(base) if isinstance(base, dict) else {}
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v, loc + (k,), replaced)
        else:
            out[k] = v
            replaced.append(loc + (k,))
    return out


# ----------------------------------------------------------------------------- model config
TOP_KEYS = {"vehicle", "environment", "trim"}


def load_model_config(path=None, speed=None, sigma=None):
    """Load the vehicle/environment/trim configuration, with command-line overrides.

    Returns a validated ModelConfig with every include resolved and inlined.
    """
    path = find_config(path) if path is not None else package_config(DEFAULT_MODEL_CONFIG)
    data, lines = read_yaml(path)
    if not set(data) <= TOP_KEYS:
        check_kind(data, "model", path)
    for key in data:
        if key not in TOP_KEYS:
            hint = difflib.get_close_matches(str(key), sorted(TOP_KEYS), n=1)
            extra = f" (did you mean '{hint[0]}'?)" if hint else f" (allowed: {', '.join(sorted(TOP_KEYS))})"
            raise ConfigError(f"{path}:{_line_of(lines, (key,))}: {key}: unknown key "
                              f"'{key}'{extra}")
    for key in ("vehicle", "environment"):
        if key not in data:
            raise ConfigError(f"{path}:1: {key}: required field is missing (allowed: a file "
                              f"name or a mapping)")
    base = path.parent

    vdata, vsource, vlines, vprefix, vchanged = _section(data["vehicle"], "vehicle", path,
                                                         lines, base)
    vdata = dict(vdata)
    coeffs = vdata.get("fins", {}).get("coefficients") if isinstance(vdata.get("fins"), dict) else None
    if isinstance(coeffs, dict) and isinstance(coeffs.get("table"), str):
        tloc = ("fins", "coefficients", "table")
        tpath, tdata, tlines = _include(coeffs["table"], "table", vsource, vlines,
                                        Path(vsource).parent, loc=tloc, prefix=vprefix)
        table = validate(FinTable, tdata, tpath, tlines)
        vdata["fins"] = {**vdata["fins"], "coefficients": {**coeffs, "table": table.model_dump()}}
    elif isinstance(coeffs, dict) and not isinstance(coeffs.get("table"), (dict, type(None))):
        tloc = ("fins", "coefficients", "table")
        raise ConfigError(f"{vsource}:{_line_of(vlines, tloc)}: "
                          f"{'.'.join(vprefix + tloc)}: expected a file name or a mapping (got "
                          f"{_short(coeffs['table'])})")
    vehicle = validate(Vehicle, vdata, vsource, vlines, prefix=vprefix, overrides=vchanged)

    edata, esource, elines, eprefix, overrides = _section(data["environment"], "environment",
                                                          path, lines, base)
    if sigma is not None:
        edata = {**edata, "cavitation_number": sigma}
        overrides[eprefix + ("cavitation_number",)] = "--sigma"
    environment = validate(Environment, edata, esource, elines, prefix=eprefix,
                           overrides=overrides)
    _check_cavity_covers_body(vehicle, environment, sigma is not None, esource, elines,
                              eprefix)

    tdata = data.get("trim")
    tdata = {} if tdata is None else tdata
    if not isinstance(tdata, dict):
        raise ConfigError(f"{path}:{_line_of(lines, ('trim',))}: trim: expected a mapping "
                          f"(got {_short(tdata)})")
    overrides = {}
    if speed is not None:
        tdata = {**tdata, "speed": speed}
        overrides[("trim", "speed")] = "--speed"
    tlines = {k[1:]: v for k, v in lines.items() if k[:1] == ("trim",)}
    trim = validate(Trim, tdata, path, tlines, prefix=("trim",), overrides=overrides)
    _check_cavitation(vehicle, environment, trim, esource, elines, eprefix)
    return ModelConfig(vehicle=vehicle, environment=environment, trim=trim)


def _check_cavitation(vehicle, environment, trim, source, lines, prefix):
    """A depth- and speed-dependent sigma must be reachable at the trim and stay where the
    model holds: a cavity pressure at or above the vapour pressure, a trim gas flow within
    the ventilation bounds, the leakage law's high-Froude closure (sigma Fr >= 1, Fr = V /
    sqrt(g d_N)) and a sigma_max at which the cavity still encloses the body."""
    from supercav_cli.config.physics import largest_covering_sigma
    from supercav_cli.model import cavitation as cav_law

    c = environment.cavitation
    if c.model == "fixed":
        return

    def fail(field, message):
        loc = ("cavitation",) + field
        raise ConfigError(f"{source}:{_line_of(lines, loc)}: {'.'.join(prefix + loc)}: "
                          f"{message}")

    rho, g, sigma = environment.water_density, environment.gravity, environment.cavitation_number
    p_inf = cav_law.ambient_pressure(c.depth, c.atmospheric_pressure, rho, g)
    dynamic_pressure = cav_law.dynamic_pressure(trim.speed, rho)
    sigma_v = (p_inf - c.vapour_pressure) / dynamic_pressure
    if sigma >= sigma_v:
        fail(("depth",), f"at {c.depth:g} m and the trim speed {trim.speed:g} m/s the vapour "
             f"cavity has sigma = {sigma_v:.4g}: the cavity pressure for the trim's sigma = "
             f"{sigma:g} would be {p_inf - sigma * dynamic_pressure:.0f} Pa, below the vapour "
             f"pressure {c.vapour_pressure:g} Pa (allowed: a depth or speed with sigma_v > "
             f"{sigma:g})")
    limit = largest_covering_sigma(vehicle, environment)
    if c.sigma_max >= limit:
        fail(("sigma_max",), f"{c.sigma_max:g}: at this sigma the cavity no longer encloses "
             f"the body (allowed for this vehicle: sigma_max < {limit:.4g})")
    if not c.ventilated:
        return
    froude = trim.speed / math.sqrt(g * vehicle.cavitator.diameter)
    if c.sigma_min * froude < 1:
        fail(("sigma_min",), f"{c.sigma_min:g}: sigma Fr = {c.sigma_min * froude:.3g} at the "
             f"trim speed (Fr = {froude:.1f}): the leakage law holds for a re-entrant-jet "
             f"closure, sigma Fr >= 1 (allowed: sigma_min >= {1 / froude:.4g})")
    d_n = vehicle.cavitator.diameter
    flow = cav_law.ventilation_coefficient(sigma, sigma_v, environment.cavitator_drag_coefficient,
                                           c.ventilation.leakage_coefficient) * trim.speed * d_n**2
    if not c.ventilation.min <= flow <= c.ventilation.max:
        fail(("ventilation", "max" if flow > c.ventilation.max else "min"),
             f"the trim needs a gas flow of {flow:.4g} m^3/s to hold sigma = {sigma:g}, "
             f"outside [{c.ventilation.min:g}, {c.ventilation.max:g}] (allowed: bounds that "
             f"contain it)")


def _check_cavity_covers_body(vehicle, environment, from_option, source, lines, prefix):
    """The model is a supercavitating one: the cavity must enclose the body up to the transom
    in straight flight (otherwise the hull is wetted, which no term of the model describes)."""
    from supercav_cli.config.physics import cavity_clearance, largest_covering_sigma

    d_cavity, d_hull = cavity_clearance(vehicle, environment)
    if d_cavity > d_hull:
        return
    sigma = environment.cavitation_number
    where = "--sigma" if from_option else f"{source}:{_line_of(lines, ('cavitation_number',))}"
    limit = largest_covering_sigma(vehicle, environment)
    what = (f"the cavity is {d_cavity:.3g} m wide at the transom, narrower than the "
            f"{d_hull:g} m hull" if d_cavity > 0 else "the cavity closes before the transom")
    raise ConfigError(f"{where}: {'.'.join(prefix + ('cavitation_number',))}: at sigma = "
                      f"{sigma:g} {what}: the body is not supercavitating and the model does "
                      f"not apply (allowed for this vehicle: sigma < {limit:.4g})")


# libyaml's emitter writes the same text as PyYAML's pure-Python one, several times faster
# (the configs are dumped into every result file)
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def dump_yaml(data, width=100):
    """Plain data as YAML text, keys in their order."""
    return yaml.dump(data, Dumper=_DUMPER, sort_keys=False, width=width)


def dump_config(config, width=100):
    """The fully resolved config as YAML text (stored in every output file)."""
    return dump_yaml(config.model_dump(mode="json"), width)


# ----------------------------------------------------------------------------- maneuvers
def maneuver_class(data, source, lines, family=None):
    """The family config class of a maneuver mapping (supercav_cli.families), checked: a
    known family, the one the caller runs, its own section and no other family's."""
    names = list(FAMILIES)
    name = data.get("family")
    where = f"{source}:{_line_of(lines, ('family',))}: family"
    if name is None:
        raise ConfigError(f"{source}:1: family: required field is missing (allowed: "
                          f"{', '.join(names)})")
    if not isinstance(name, str) or name not in FAMILIES:
        hint = difflib.get_close_matches(str(name), names, n=1)
        raise ConfigError(f"{where}: unknown family {_short(name)} ("
                          f"{f'did you mean {hint[0]!r}?; ' if hint else ''}allowed: "
                          f"{', '.join(names)})")
    if family is not None and name != family:
        raise ConfigError(f"{where}: this is a '{name}' maneuver file (allowed here: {family}; "
                          f"use 'supercav {name}')")
    for other in names:
        if other != name and other in data:
            raise ConfigError(f"{source}:{_line_of(lines, (other,))}: {other}: section "
                              f"'{other}' is not used by family '{name}' (allowed: only a "
                              f"'{name}' section)")
    if data.get(name) is None:
        raise ConfigError(f"{where}: family '{name}' needs a '{name}' section (allowed: add "
                          f"'{name}:' with its target)")
    return FAMILIES[name].config


def set_dotted(data, dotted, value, source, lines):
    """data with the value at the dotted key path (mappings created as needed)."""
    keys = dotted.split(".")
    node = data
    for depth, k in enumerate(keys[:-1]):
        if node.get(k) is None:
            node[k] = {}
        elif not isinstance(node[k], dict):
            where = ".".join(keys[:depth + 1])
            raise ConfigError(f"{source}:{_line_of(lines, keys[:depth + 1])}: {where}: "
                              f"expected a mapping (got {_short(node[k])})")
        node = node[k]
    node[keys[-1]] = value
    return tuple(keys)


def load_maneuver_config(path, overrides=None, family=None, model_config=None):
    """A maneuver YAML file validated against its family's config class.

    ``overrides`` maps dotted field paths to (value, option), e.g.
    {"dive.depth": (50.0, "--depth")}: the value replaces the file's, and an invalid one is
    reported against the option (a name, or (location, label): see format_validation_error).
    ``family``: the family the caller runs (the file must be one). ``model_config``: also check
    the names and bounds that depend on the vehicle (check_maneuver), before any solve.
    """
    path = find_config(path, "maneuvers/")
    data, lines = read_yaml(path)
    check_kind(data, "maneuver", path)
    named = {}
    for dotted, (value, option) in (overrides or {}).items():
        named[set_dotted(data, dotted, value, path, lines)] = option
    cls = maneuver_class(data, path, lines, family)
    mcfg = validate(cls, data, path, lines, overrides=named)
    if model_config is not None:
        check_maneuver(mcfg, model_config, path, named)
    return mcfg, path


def _unknown(kind, name, known):
    hint = difflib.get_close_matches(str(name), list(known), n=1)
    extra = f"did you mean '{hint[0]}'?" if hint else f"allowed: {', '.join(known)}"
    return f"unknown {kind} '{name}' ({extra})"


def value_locations(source, overrides=None):
    """A function of a dotted maneuver-file key giving where its value was set: the line of
    ``source``, or the option or sweep line of an override ({key path: (location, label)})."""
    def where(key):
        return _override_or_line(source, overrides, *key.split("."))
    return where


def _override_or_line(source, overrides, *loc):
    """The location of the value at the key path ``loc``: an override's option, else its line."""
    for path, option in (overrides or {}).items():
        if loc[:len(path)] == path:
            return option[0] if isinstance(option, tuple) else option
    return _located(source, *loc)


def check_maneuver(mcfg, cfg, source, overrides=None, swept=None):
    """The checks of a maneuver that need the vehicle: control, state and quantity names,
    held controls within their bounds, and the bounds that the start (the level trim at
    trim.speed, heading 0, depth 0) certainly violates. Raises ConfigError naming the line;
    a field set by ``overrides`` ({key path: (location, label)}, as for load_maneuver_config)
    is reported at that location (an option's name, or (location, label)). ``swept``: the
    dotted key a sweep replaces (the family's own checks then run on each of its values, in
    sweep/config.py)."""
    def located(source, *loc):
        return _override_or_line(source, overrides, *loc)
    controls = cfg.control_names()
    if cfg.environment.cavitation.memory == "delayed":
        from supercav_cli.solve.schemes import SCHEMES

        if not SCHEMES[mcfg.transcription.scheme].supports_memory:
            allowed = ", ".join(n for n, c in SCHEMES.items() if c.supports_memory)
            raise ConfigError(f"{located(source, 'transcription', 'scheme')}: "
                              f"transcription.scheme: '{mcfg.transcription.scheme}' cannot read "
                              f"the delayed cavity's past (environment.cavitation.memory: "
                              f"delayed; allowed: {allowed})")
    if swept is None:
        FAMILIES[mcfg.family].check(mcfg, cfg, value_locations(source, overrides))
    lo, hi, _ = (dict(zip(controls, a)) for a in cfg.control_limits())
    for name, act in mcfg.actuators.items():
        if name not in controls:
            raise ConfigError(f"{located(source, 'actuators', name)}: actuators.{name}: "
                              f"{_unknown('control', name, controls)}")
        lo[name], hi[name], _r = act.si()
    for name, value in mcfg.fixed_controls.items():
        if name not in controls:
            raise ConfigError(f"{located(source, 'fixed_controls', name)}: fixed_controls.{name}:"
                              f" {_unknown('control', name, controls)}")
        if not lo[name] <= value <= hi[name]:
            raise ConfigError(f"{located(source, 'fixed_controls', name)}: fixed_controls.{name}:"
                              f" {value:g} is outside the actuator bounds (allowed: "
                              f"[{lo[name]:g}, {hi[name]:g}])")
    for i, name in enumerate(getattr(mcfg.section, "lateral_controls", ())):
        where = located(source, mcfg.family, "lateral_controls", i)
        if name not in controls:
            raise ConfigError(f"{where}: {mcfg.family}.lateral_controls.{i}: "
                              f"{_unknown('control', name, controls)}")
    # the start: level trim at trim.speed; |pitch| <= max_pitch and the flight path is level,
    # so u lies in [speed cos(max_pitch), speed]; these states are known exactly
    speed = cfg.trim.speed
    known = {"v": 0.0, "p": 0.0, "q": 0.0, "r": 0.0, "x": 0.0, "y": 0.0, "z": 0.0, "q1": 0.0,
             "q3": 0.0, "depth": 0.0, "speed": speed, "psi": 0.0, "phi": 0.0}
    u_range = (speed * math.cos(math.radians(cfg.trim.max_pitch_deg)), speed)
    for name, (a, b) in mcfg.state_bounds.items():
        where = f"{located(source, 'state_bounds', name)}: state_bounds.{name}"
        if name not in STATE.names:
            raise ConfigError(f"{where}: {_unknown('state', name, STATE.names)}")
        start = known.get(name)
        if start is not None and not a <= start <= b:
            raise ConfigError(f"{where}: the start value {start:g} (level trim) lies outside "
                              f"[{a:g}, {b:g}] (allowed: bounds that contain the start)")
        if name == "u" and (b < u_range[0] or a > u_range[1]):
            raise ConfigError(f"{where}: the trim value of u (between {u_range[0]:.4g} and "
                              f"{u_range[1]:g} m/s at trim.speed {speed:g}) lies outside "
                              f"[{a:g}, {b:g}] (allowed: bounds that contain the start)")
    quantities = list(STATE.names) + list(controls) + list(DERIVED)
    for section in ("path", "events", "integrals", "terminal"):
        for k, bound in enumerate(getattr(mcfg, section)):
            where = f"{located(source, section, k, 'quantity')}: {section}.{k}.quantity"
            if bound.quantity not in quantities:
                raise ConfigError(f"{where}: {_unknown('quantity', bound.quantity, quantities)}")
            start = known.get(bound.quantity)
            at_start = section == "path" or (section == "events" and bound.s == 0)
            a, b = bound.si()
            if at_start and start is not None and not a <= start <= b:
                raise ConfigError(f"{located(source, section, k)}: {section}.{k}: the start "
                                  f"value of {bound.quantity} ({start:g}, level trim) lies "
                                  f"outside [{a:g}, {b:g}] (allowed: bounds that contain "
                                  f"the start)")


def model_config_from_yaml(text, source):
    """A ModelConfig from the resolved YAML stored in a result file."""
    try:
        data = _compose_and_construct(text)[1]
    except yaml.YAMLError:
        raise ConfigError(f"{source}: stored config is not valid YAML") from None
    return validate(ModelConfig, data, source, {})


def maneuver_config_from_yaml(text, source):
    """A maneuver config from YAML text (e.g. the resolved ``maneuver_config`` stored in a
    result file), validated like a maneuver file; ``source`` names it in error messages."""
    try:
        node, data = _compose_and_construct(text)
    except yaml.YAMLError:
        raise ConfigError(f"{source}: stored maneuver config is not valid YAML") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{source}:1: expected a mapping of keys to values at the top level")
    lines = {}
    _record_lines(node, (), lines, source)
    return validate(maneuver_class(data, source, lines), data, source, lines)


# ----------------------------------------------------------------------------- fly scenarios
def load_scenario(path=None):
    """A `supercav fly` scenario file (config/scenario.py), validated; default the shipped
    scenarios/nominal.yaml. A name without a folder is looked up among the shipped
    scenarios when no such file exists here (``--scenario dispersed.yaml``)."""
    from supercav_cli.config.scenario import Scenario

    path = find_config(path or "nominal.yaml", "scenarios/")
    data, lines = read_yaml(path)
    check_kind(data, "scenario", path)
    return validate(Scenario, data, path, lines), path


def load_design(path):
    """A `supercav design` file (config/design.py), validated, and its path; a name without
    a folder is looked up among the shipped designs when no such file exists here."""
    from supercav_cli.config.design import Design

    path = find_config(path, "designs/")
    data, lines = read_yaml(path)
    check_kind(data, "design", path)
    return validate(Design, data, path, lines), path, lines


def scenario_from_yaml(text, source="scenario"):
    """A Scenario from YAML text (as a fly file stores it, or as a worker receives it)."""
    from supercav_cli.config.scenario import Scenario

    try:
        data = _compose_and_construct(text)[1]
    except yaml.YAMLError:
        raise ConfigError(f"{source}: stored scenario is not valid YAML") from None
    return validate(Scenario, data, source, {})

