"""Design variables: numbers of the model config named by dotted keys, and the configs of a
design (the baseline's with those numbers replaced).

A variable of the actuator limits (``vehicle.actuators.thrust.max``) is also a limit that a
maneuver file may tighten for itself (its ``actuators:`` section): the design replaces it there
too, in every leg whose file sets that limit, so that a larger thrust is not capped by the
maneuver file's own copy of the baseline's number.
"""

import difflib

from pydantic import ValidationError

from supercav_cli.config.schema import ModelConfig
from supercav_cli.errors import ConfigError

ACTUATOR_PREFIX = ("vehicle", "actuators")
# keys that are not physical design numbers: the fin table's grid and data
_SKIPPED = (("vehicle", "fins", "coefficients", "table"),)


def numeric_keys(data, prefix=()):
    """The dotted keys of every number of a dumped config (lists by index), for hints."""
    out = []
    if prefix in _SKIPPED:
        return out
    if isinstance(data, dict):
        for k, v in data.items():
            out += numeric_keys(v, prefix + (str(k),))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += numeric_keys(v, prefix + (str(i),))
    elif isinstance(data, (int, float)) and not isinstance(data, bool):
        out.append(".".join(prefix))
    return out


def _walk(data, parts):
    """(container, last key) of a dotted key in a dumped config, or None."""
    node = data
    for part in parts[:-1]:
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return None
    last = parts[-1]
    if isinstance(node, list) and last.isdigit() and int(last) < len(node):
        return node, int(last)
    if isinstance(node, dict) and last in node:
        return node, last
    return None


def baseline_value(cfg, key):
    """The number at ``key`` of the model config, or None when the key names no number."""
    data = cfg.model_dump()
    found = _walk(data, key.split("."))
    if found is None:
        return None
    value = found[0][found[1]]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def check_keys(design, cfg, where):
    """Refuse a variable key that names no number of the model config, in one line with the
    nearest keys (``where(loc)``: the file:line prefix of a design-file location)."""
    keys = numeric_keys(cfg.model_dump())
    for i, var in enumerate(design.variables):
        if baseline_value(cfg, var.key) is None:
            hints = difflib.get_close_matches(var.key, keys, n=3, cutoff=0.6)
            hint = f"did you mean {' or '.join(hints)}? " if hints else ""
            raise ConfigError(f"{where(('variables', i, 'key'))}: variables.{i}.key: "
                              f"'{var.key}' is not a number of the model config ({hint}allowed: "
                              f"a dotted key of a number, e.g. vehicle.fins.span, "
                              f"vehicle.cavitator.diameter, vehicle.cg_from_nose, "
                              f"vehicle.actuators.thrust.max)")


class DesignInvalid(Exception):
    """The design values make a model config that does not validate."""


def model_config(cfg, variables, values):
    """The baseline model config ``cfg`` with each variable's key set to its value."""
    data = cfg.model_dump()
    for var, value in zip(variables, values):
        node, last = _walk(data, var.key.split("."))
        node[last] = float(value)
    try:
        return ModelConfig.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = ".".join(str(p) for p in err["loc"])
        shown = ", ".join(f"{v.key} = {x:.6g}" for v, x in zip(variables, values))
        raise DesignInvalid(f"the design {shown} is not a valid vehicle: {loc}: "
                            f"{err['msg']}") from None


def maneuver_config(mcfg, variables, values):
    """A leg's maneuver config with the actuator limits of the design replaced where the
    maneuver file sets its own copy of them (module docstring)."""
    acts = dict(mcfg.actuators)
    changed = False
    for var, value in zip(variables, values):
        parts = tuple(var.key.split("."))
        if parts[:2] != ACTUATOR_PREFIX or len(parts) != 4 or parts[2] not in acts:
            continue
        name, field = parts[2], parts[3]
        if getattr(acts[name], field) is not None:
            acts[name] = acts[name].model_copy(update={field: float(value)})
            changed = True
    return mcfg.model_copy(update={"actuators": acts}) if changed else mcfg


def optimal_config_text(result, variables, design_path):
    """The optimal vehicle as a model config file (vehicle, environment, trim, every include
    inlined): ``-c FILE`` of any other command flies it."""
    from supercav_cli.config.loader import dump_config

    lines = [f"# The optimal vehicle of `supercav design {design_path}`: the baseline model",
             "# config with the design variables at their optimal values:"]
    lines += [f"#   {v.key}: {x:.10g}" for v, x in zip(variables, result.optimum.values)]
    return "\n".join(lines) + "\n" + dump_config(result.optimum.cfg)
