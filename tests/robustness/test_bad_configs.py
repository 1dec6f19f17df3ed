"""The corpus of bad configs (tests/bad_configs/cases.yaml, issue 7) through the real CLI.

Every case must fail at load time, before any trim or NLP is built: exit code 2, exactly one
line on stderr 'supercav: error: FILE:LINE: field.path: problem', naming the file, the line
and the expected fragments, no traceback, and no output file (nor temporary or part files).
The cases run in-process (typer's CliRunner on supercav_cli.cli.app); a few also as a real
subprocess (`python -m supercav_cli`) to check what a user sees.
"""

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from supercav_cli.cli import app

from helpers.cli import forbid_solves

CORPUS = Path(__file__).parent / "bad_configs"
MANIFEST = yaml.safe_load((CORPUS / "cases.yaml").read_text())["cases"]
MARK = "# <-"


def expected_line(case):
    """The line the message must name: explicit in the manifest, else the '# <-' marker."""
    if "line" in case:
        return case["line"]
    named = CORPUS / case.get("names", case["file"])
    marked = [i for i, text in enumerate(named.read_text().splitlines(), 1) if MARK in text]
    assert len(marked) == 1, f"{named}: needs exactly one '{MARK}' marker or a manifest line"
    return marked[0]


def argv(case, out):
    return [part.replace("{file}", str(CORPUS / case["file"]))
            for part in shlex.split(case["command"])] + ["-o", str(out)]


def files_under(root):
    return sorted(str(p.relative_to(root)) for p in Path(root).rglob("*"))


def check_message(case, stderr):
    assert "Traceback" not in stderr, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got:\n{stderr}"
    msg = lines[0]
    assert msg.startswith("supercav: error: "), msg
    named = case.get("names", case["file"])
    assert str(CORPUS / named) in msg, (named, msg)
    line = expected_line(case)
    if line is not None:
        assert f"{CORPUS / named}:{line}: " in msg, (f"line {line}", msg)
    for fragment in case["expect"]:
        assert fragment in msg, (fragment, msg)
    return msg


def test_manifest_covers_the_corpus():
    assert len(MANIFEST) >= 50
    listed = {c["file"] for c in MANIFEST} | {c["names"] for c in MANIFEST if "names" in c}
    on_disk = {str(p.relative_to(CORPUS)) for p in CORPUS.rglob("*.yaml")
               if p.name != "cases.yaml" and p.parent.name != "folder.yaml"}
    assert on_disk <= listed, sorted(on_disk - listed)
    assert len({c["file"] for c in MANIFEST}) == len(MANIFEST), "a file listed twice"
    for case in MANIFEST:
        assert case["code"] == 2 and case["expect"] and case["why"], case
        assert (CORPUS / case["file"]).exists(), case["file"]
        expected_line(case)  # a marker or an explicit line


@pytest.fixture(scope="module")
def runner():
    return CliRunner()


@pytest.mark.parametrize("case", MANIFEST, ids=[c["file"] for c in MANIFEST])
def test_bad_config(case, runner, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a default output would land here: none must appear
    corpus_before = files_under(CORPUS)
    out = tmp_path / "out.h5"
    forbid_solves(monkeypatch)  # validation must not wait for a solve
    result = runner.invoke(app, argv(case, out))
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    assert result.exit_code == case["code"], (result.exit_code, result.stdout, result.stderr)
    check_message(case, result.stderr)
    assert result.stdout == "", result.stdout
    assert files_under(tmp_path) == [], files_under(tmp_path)  # no out.h5, .tmp or .parts
    assert files_under(CORPUS) == corpus_before


SUBPROCESS_CASES = ["model/mass_negative.yaml", "files/not_utf8.yaml",
                    "maneuver/state_bounds_trim_outside.yaml", "sweep/settings_misspelt.yaml"]


@pytest.mark.parametrize("name", SUBPROCESS_CASES)
def test_bad_config_subprocess(name, tmp_path):
    case = next(c for c in MANIFEST if c["file"] == name)
    env = dict(os.environ, PYTHONIOENCODING="utf-8")
    proc = subprocess.run([sys.executable, "-m", "supercav_cli", *argv(case, tmp_path / "out.h5")],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    msg = check_message(case, proc.stderr)
    assert re.match(r"supercav: error: \S+:\d+: ", msg), msg
    assert proc.stdout == ""
    assert files_under(tmp_path) == []
