"""The sweep file: a family, the number that varies, its values in chains, further settings.

``parameter`` is a parameter of the family (its own, e.g. ``depth``, or any other it declares,
e.g. ``alpha`` or a track's ``target_speed``: supercav_cli/families) or a dotted key of the
maneuver file (e.g. ``final_time.max``). Every value is checked as that maneuver-file number
before anything is solved.
"""

import difflib
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, model_validator

from supercav_cli.config.loader import (check_kind, check_maneuver, load_maneuver_config,
                                        load_model_config, located, value_locations,
                                        package_config, path_exists, read_yaml, resolve_path,
                                        validate)
from supercav_cli.config.schema import FieldError, Finite, Strict
from supercav_cli.errors import ConfigError
from supercav_cli.families import FAMILIES


class SweepFile(Strict):
    family: str
    description: str = ""
    maneuver: str | None = None  # maneuver file; default: the family's shipped one
    config: str | None = None  # model config; default: the shipped default.yaml
    parameter: str  # a family parameter (depth, heading, alpha, ...) or a dotted key
    chains: list[Annotated[list[Finite], Field(min_length=1)]] = Field(min_length=1)
    settings: dict[str, Annotated[float, Field(strict=True, allow_inf_nan=False)] | int | str
                   | bool] = {}  # dotted maneuver-file overrides
    # a case that does not converge is stored flagged; "continue": its chain goes on (from
    # the last solution the continuation found), so one hard case does not cost the rest of
    # a batch; "stop": it ends its chain (the cases after it are not attempted)
    after_failure: Literal["continue", "stop"] = "continue"

    @model_validator(mode="after")
    def _check(self):
        if self.family not in FAMILIES:
            hint = difflib.get_close_matches(self.family, list(FAMILIES), n=1)
            raise FieldError(("family",), f"unknown family '{self.family}' ("
                             f"{f'did you mean {hint[0]!r}?; ' if hint else ''}allowed: "
                             f"{', '.join(FAMILIES)})")
        fam = FAMILIES[self.family]
        if fam.sweep_parameter(self.parameter) is None:
            names = [p.name for p in fam.all_parameters()]
            hint = difflib.get_close_matches(self.parameter, names, n=1)
            raise FieldError(("parameter",), f"parameter '{self.parameter}' does not vary in a "
                             f"{self.family} family ("
                             f"{f'did you mean {hint[0]!r}?; ' if hint else ''}allowed: "
                             f"{', '.join(names)}, or a dotted key of the maneuver file)")
        seen = {}
        for i, chain in enumerate(self.chains):
            for j, value in enumerate(chain):
                if value in seen:
                    raise FieldError(("chains", i, j), f"value {value:g} is already in "
                                     f"chains.{seen[value][0]}.{seen[value][1]} (allowed: each "
                                     f"value once)")
                seen[value] = (i, j)
        key = self.swept().key
        if key in self.settings:
            raise FieldError(("settings", key), f"'{key}' is the swept parameter "
                             f"(allowed: set its values in chains)")
        return self

    def swept(self):
        """The families.Parameter that varies."""
        return FAMILIES[self.family].sweep_parameter(self.parameter)

    def cases(self):
        """(name, chain index, value) of every case, in file order."""
        out, k = [], 0
        for i, chain in enumerate(self.chains):
            for v in chain:
                out.append((f"case_{k:03d}", i, float(v)))
                k += 1
        return out

    def chain_names(self):
        """{chain index: its case names in order}."""
        chains = {}
        for name, i, _ in self.cases():
            chains.setdefault(i, []).append(name)
        return chains


def load_sweep(path):
    path = Path(path)
    data, lines = read_yaml(path)
    check_kind(data, "sweep", path)  # e.g. a maneuver file given as a sweep
    return validate(SweepFile, data, path, lines), path


def resolve(name, sweep_path, default):
    """A file the sweep names (relative to the sweep file), or the shipped ``default``."""
    return resolve_path(name, Path(sweep_path).parent) if name else package_config(default)


def sweep_files(sweep, sweep_path):
    """{"config": path, "maneuver": path} of a sweep, each checked to exist."""
    files = {}
    for key, default in (("config", "default.yaml"),
                         ("maneuver", f"maneuvers/{sweep.family}.yaml")):
        path = resolve(getattr(sweep, key), sweep_path, default)
        if not path_exists(path):
            raise ConfigError(f"{located(sweep_path, key)}: {key}: file "
                              f"{getattr(sweep, key)!r} not found (allowed: a path relative to "
                              f"the sweep file or a shipped config)")
        files[key] = path
    return files


def settings_overrides(sweep, sweep_path):
    """The sweep's settings as maneuver-file overrides, reported at the setting's line."""
    return {k: (v, (located(sweep_path, "settings", k), f"settings.{k}"))
            for k, v in sweep.settings.items()}


def check_sweep(sweep, sweep_path):
    """Everything a sweep refers to, before anything is solved or written: the model config,
    the maneuver file with the settings applied (errors at the setting's line), and every
    chain value as the swept maneuver-file number (errors at the value's line)."""
    from supercav_cli.api import with_value

    sweep_path = Path(sweep_path)
    files = sweep_files(sweep, sweep_path)
    cfg = load_model_config(files["config"])
    overrides = settings_overrides(sweep, sweep_path)
    mcfg, source = load_maneuver_config(files["maneuver"], overrides, family=sweep.family)
    key = sweep.swept().key
    paths = {tuple(k.split(".")): o for k, (_, o) in overrides.items()}
    check_maneuver(mcfg, cfg, source, paths, swept=key)
    elsewhere = value_locations(source, paths)
    for i, chain in enumerate(sweep.chains):
        for j, value in enumerate(chain):
            where = located(sweep_path, "chains", i, j)
            case = with_value(mcfg, key, value, where, f"chains.{i}.{j} (as {key})")
            FAMILIES[sweep.family].check(
                case, cfg, lambda k, at=where: at if k == key else elsewhere(k))
    return cfg, mcfg
