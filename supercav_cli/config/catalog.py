"""The shipped configs (configs/ in the repository, package data when installed): what there
is (`supercav configs`) and a copy of one to edit (`supercav configs copy dive.yaml`).

Each shipped YAML file starts with two comment lines: a one-line description, then the
schema line that names its kind (``# yaml-language-server: $schema=schemas/model.json``;
config/loader.py SCHEMA_LINE). Both are read from the files, so a new shipped file is listed
as soon as it has them (tests/cli/test_configs.py checks that every one has).
"""

import difflib
from dataclasses import dataclass
from pathlib import Path

from supercav_cli.config.loader import SCHEMA_LINE, package_config, shipped_kind
from supercav_cli.errors import ConfigError

# (heading, folder, kinds or None for every kind of the folder), in the order listed; a
# file's name is relative to its folder, as the option that takes it wants it
GROUPS = (
    ("Model configs (-c NAME)", "", ("model",)),
    ("Vehicle, environment and fin-table files (named inside a model config)", "",
     ("vehicle", "environment", "fin-table")),
    ("Maneuvers (-m NAME of the family's command)", "maneuvers/", None),
    ("Sweeps (supercav sweep NAME)", "sweeps/", None),
    ("Fly scenarios (supercav fly PLAN -s NAME)", "scenarios/", None),
    ("Designs (supercav design NAME)", "designs/", None),
)


@dataclass(frozen=True)
class Shipped:
    name: str  # as the command takes it: "dive.yaml", "paper/dive.yaml"
    path: str  # under the shipped configs: "maneuvers/paper/dive.yaml"
    kind: str  # the schema's name: "model", "maneuver-dive", ...
    description: str


def description(path):
    """The first comment line of a YAML file that is not its schema line ("" if none)."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            text = line.strip()
            if not text.startswith("#"):
                return ""
            if not SCHEMA_LINE.match(text):
                return text.lstrip("#").strip()
    return ""


def shipped_configs():
    """[(heading, [Shipped, ...]), ...] for every group of GROUPS."""
    root = package_config("")
    out = []
    for heading, folder, kinds in GROUPS:
        base = package_config(folder)
        files = base.glob("*.yaml") if not folder else base.rglob("*.yaml")
        entries = []
        for path in sorted(files):
            kind = shipped_kind(path)
            if kinds is None or kind in kinds:
                entries.append(Shipped(path.relative_to(base).as_posix(),
                                       path.relative_to(root).as_posix(), kind,
                                       description(path)))
        out.append((heading, entries))
    return out


def find_shipped(name):
    """The shipped config ``name`` means: its name as listed ("dive.yaml", "paper/dive.yaml",
    also without .yaml) or its path under the shipped configs ("maneuvers/dive.yaml")."""
    wanted = name if Path(name).suffix else f"{name}.yaml"
    everything = [e for _, entries in shipped_configs() for e in entries]
    found = [e for e in everything if wanted in (e.name, e.path)]
    if len(found) == 1:
        return found[0]
    if found:
        raise ConfigError(f"{name}: several shipped configs have this name (allowed: one of "
                          f"{', '.join(e.path for e in found)})")
    names = sorted({e.name for e in everything} | {e.path for e in everything})
    hints = difflib.get_close_matches(wanted, names, n=3, cutoff=0.7)
    hint = f"did you mean {' or '.join(hints)}? " if hints else ""
    raise ConfigError(f"{name}: not a shipped config ({hint}`supercav configs` lists them)")


def copy_text(entry):
    """The text of a shipped config for a copy elsewhere: its schema line points to the
    installed schema by absolute path (the relative one works only inside configs/)."""
    schema = package_config(f"schemas/{entry.kind}.json").resolve()
    lines = package_config(entry.path).read_text(encoding="utf-8").splitlines(keepends=True)
    for i, line in enumerate(lines[:5]):
        if SCHEMA_LINE.match(line.strip()):
            lines[i] = f"# yaml-language-server: $schema={schema}\n"
    return "".join(lines)


def copy_config(name, output=None, overwrite=False):
    """Copy the shipped config ``name`` to ``output`` (default: its file name in the current
    folder); an existing file is replaced only with ``overwrite`` (OutputError otherwise).
    Returns (Shipped, the path written)."""
    from supercav_cli.io.files import check_output, write_text

    entry = find_shipped(name)
    target = Path(output) if output is not None else Path(Path(entry.name).name)
    check_output(target, overwrite)
    write_text(target, copy_text(entry), overwrite)
    return entry, target
