"""Finding the shipped configs (issue 29): `supercav configs` lists them with their
descriptions, `supercav configs copy NAME` copies one to edit, and a name given to a command
is looked up among them (a bare name without .yaml; a misspelt one gets the nearest shipped
names). In-process (typer's CliRunner); nothing here solves (forbid_solves)."""

import pytest
import yaml
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.config.catalog import shipped_configs
from supercav_cli.config.loader import SCHEMA_LINE, find_config, package_config

from helpers.cli import forbid_solves

SHIPPED = package_config("")
ALL_YAML = sorted(p.relative_to(SHIPPED).as_posix() for p in SHIPPED.rglob("*.yaml"))


@pytest.fixture
def run(tmp_path, monkeypatch):
    """Run the CLI in an empty temporary folder, with solves forbidden."""
    monkeypatch.chdir(tmp_path)
    forbid_solves(monkeypatch)
    runner = CliRunner()
    return lambda *args: runner.invoke(app, [str(a) for a in args])


def one_error_line(result, code):
    assert result.exit_code == code, (result.exit_code, result.stdout, result.stderr)
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("supercav: error: "), result.stderr
    return lines[0]


@pytest.mark.parametrize("name", ALL_YAML)
def test_every_shipped_file_starts_with_its_description_and_schema(name):
    """Line 1: a one-line description; line 2: the schema line, whose relative path names a
    shipped schema from the file's own folder (as an editor resolves it)."""
    path = SHIPPED / name
    first, second = path.read_text().splitlines()[:2]
    assert first.startswith("# ") and not SCHEMA_LINE.match(first) and len(first) <= 100
    match = SCHEMA_LINE.match(second)
    assert match, second
    assert (path.parent / match.group(1)).resolve().is_file(), match.group(1)


def test_configs_lists_every_shipped_file_with_its_description(run):
    result = run("configs")
    assert result.exit_code == 0, result.stderr
    listed = {e.path: e for _, entries in shipped_configs() for e in entries}
    assert sorted(listed) == ALL_YAML  # every file in exactly one group
    lines = result.stdout.splitlines()
    for entry in listed.values():
        row = [ln for ln in lines if ln.split() and ln.split()[0] == entry.name]
        assert len(row) == 1 and row[0].endswith(entry.description), (entry, row)
        first = (SHIPPED / entry.path).read_text().splitlines()[0]
        assert entry.description == first[2:]
    for heading in ("Model configs (-c NAME):", "Maneuvers (-m NAME of the family's command):",
                    "Sweeps (supercav sweep NAME):"):
        assert heading in lines
    # the vehicle file is not offered as a model config
    models = lines[lines.index("Model configs (-c NAME):") + 1:]
    models = models[:next(i for i, ln in enumerate(models) if not ln.startswith("  "))]
    assert any(ln.split()[0] == "default.yaml" for ln in models)
    assert not any(ln.split()[0] == "torpedo.yaml" for ln in models)


def test_copy_writes_the_shipped_file_here(run, tmp_path):
    result = run("configs", "copy", "dive")  # .yaml may be left out
    assert result.exit_code == 0, result.stderr
    copy = tmp_path / "dive.yaml"
    shipped = package_config("maneuvers/dive.yaml")
    assert yaml.safe_load(copy.read_text()) == yaml.safe_load(shipped.read_text())
    # the schema line points to the installed schema, by absolute path
    copied, original = copy.read_text().splitlines(), shipped.read_text().splitlines()
    changed = [i for i, (a, b) in enumerate(zip(copied, original)) if a != b]
    assert changed == [1] and len(copied) == len(original)
    target = SCHEMA_LINE.match(copied[1]).group(1)
    assert target.startswith("/") and target.endswith("maneuver-dive.json")
    assert (package_config("schemas") / "maneuver-dive.json").samefile(target)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dive.yaml"]


def test_copy_of_a_file_in_a_subfolder_to_a_chosen_name(run, tmp_path):
    result = run("configs", "copy", "paper/dive.yaml", "-o", "mine.yaml")
    assert result.exit_code == 0, result.stderr
    assert yaml.safe_load((tmp_path / "mine.yaml").read_text()) == \
        yaml.safe_load(package_config("maneuvers/paper/dive.yaml").read_text())


def test_copy_refuses_to_overwrite_an_existing_file(run, tmp_path):
    mine = tmp_path / "dives.yaml"
    mine.write_text("# my own sweep\n")
    msg = one_error_line(run("configs", "copy", "dives.yaml"), 4)
    assert str(mine.name) in msg and "--overwrite" in msg
    assert mine.read_text() == "# my own sweep\n"  # untouched
    result = run("configs", "copy", "dives.yaml", "--overwrite")
    assert result.exit_code == 0, result.stderr
    assert yaml.safe_load(mine.read_text()) == \
        yaml.safe_load(package_config("sweeps/dives.yaml").read_text())


def test_copy_of_a_misspelt_name_suggests_the_shipped_one(run, tmp_path):
    msg = one_error_line(run("configs", "copy", "dvie.yaml"), 2)
    assert "did you mean dive.yaml" in msg and "supercav configs" in msg
    assert list(tmp_path.iterdir()) == []


def test_bare_names_find_the_shipped_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert find_config("dives", "sweeps/") == package_config("sweeps/dives.yaml")
    assert find_config("dives.yaml", "sweeps/") == package_config("sweeps/dives.yaml")
    assert find_config("delayed", "") == package_config("delayed.yaml")
    assert find_config("planing/dive", "maneuvers/") == \
        package_config("maneuvers/planing/dive.yaml")
    assert find_config("dispersed", "scenarios/") == package_config("scenarios/dispersed.yaml")
    (tmp_path / "dives.yaml").write_text("family: dive\n")  # a file here comes first
    assert find_config("dives", "sweeps/").resolve() == (tmp_path / "dives.yaml").resolve()


def test_sweep_with_a_bare_name_runs_the_shipped_sweep(run, tmp_path):
    """`supercav sweep dives` finds and checks the shipped dives.yaml: it gets as far as the
    output (refused here, as it exists), which is checked after the sweep file."""
    (tmp_path / "taken.h5").write_text("")
    msg = one_error_line(run("sweep", "dives", "-o", "taken.h5"), 4)
    assert "taken.h5: file exists" in msg


@pytest.mark.parametrize("args, suggestion, kind", [
    (["sweep", "dvies.yaml"], "did you mean dives.yaml", "a shipped sweep"),
    (["trim", "-c", "defualt.yaml"], "did you mean default.yaml", "a shipped model config"),
    (["dive", "-m", "dvie"], "did you mean dive.yaml", "a shipped maneuver"),
    (["fly", "plan.h5", "-s", "dispresed.yaml"], "did you mean dispersed.yaml",
     "a shipped scenario"),
])
def test_a_misspelt_name_suggests_the_shipped_names(run, tmp_path, args, suggestion, kind):
    msg = one_error_line(run(*args), 2)
    assert "file not found" in msg and suggestion in msg and kind in msg, msg
    assert "supercav configs" in msg
    assert list(tmp_path.iterdir()) == []


def test_a_shipped_name_of_another_kind_says_what_it_is(run):
    msg = one_error_line(run("dive", "-m", "dives.yaml"), 2)
    assert "the shipped dives.yaml is a sweep, not a maneuver" in msg


@pytest.mark.parametrize("args, what", [
    (["trim", "-c", "torpedo.yaml"], "this looks like a vehicle file, not a model config"),
    (["trim", "-c", "environment.yaml"], "this looks like an environment file"),
    (["dive", "-c", "maneuvers/dive.yaml"], "this looks like a maneuver file, not a model"),
    (["sweep", package_config("maneuvers/turn.yaml")],
     "this looks like a maneuver file, not a sweep file"),
])
def test_a_shipped_file_of_the_wrong_kind_says_what_it_is(run, args, what):
    msg = one_error_line(run(*args), 2)
    assert what in msg, msg
