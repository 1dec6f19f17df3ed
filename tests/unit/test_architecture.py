"""The architecture holds: layers (import-linter contracts in pyproject.toml), every package
installed, every registered family complete and reachable from each command."""

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from supercav_cli.cli import app
from supercav_cli.config.loader import load_maneuver_config, package_config
from supercav_cli.families import FAMILIES

ROOT = Path(__file__).resolve().parents[2]


def test_import_contracts_are_kept():
    contracts = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"][
        "contracts"]
    exe = Path(sys.executable).parent / "lint-imports"
    res = subprocess.run([str(exe)], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and f"{len(contracts)} kept, 0 broken" in res.stdout, \
        res.stdout + res.stderr


def test_every_package_is_installed():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for p in (ROOT / "supercav_cli").rglob("__init__.py")}
    assert found <= listed, f"packages missing from pyproject.toml: {sorted(found - listed)}"


def test_every_family_module_is_registered():
    modules = {p.stem for p in (ROOT / "supercav_cli" / "families").glob("*.py")
               if p.stem not in ("__init__", "base")}
    assert set(FAMILIES) == modules and {"dive", "turn", "track", "climb"} <= modules


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_family_is_complete(name):
    fam = FAMILIES[name]
    mcfg, _ = load_maneuver_config(package_config(f"maneuvers/{name}.yaml"), family=name)
    assert type(mcfg) is fam.config and mcfg.family == name
    assert mcfg.section_value() == mcfg.model_dump()[name][mcfg.primary_field]
    assert fam.primary.option and fam.primary.key.startswith(f"{name}.")
    assert fam.title and fam.description and fam.view in ("vertical", "3d")
    commands = {c.name for c in app.registered_commands}
    assert name in commands
    for p in fam.all_parameters():  # every declared key is a number of the shipped file
        node = mcfg.model_dump()
        for part in p.key.split("."):
            node = node[part]
        assert isinstance(node, (int, float)), (p.key, node)


def test_ruff_is_clean():
    exe = Path(sys.executable).parent / "ruff"
    res = subprocess.run([str(exe), "check", "."], cwd=ROOT, capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
