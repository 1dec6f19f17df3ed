"""The README is a user guide that stays true: its first screen answers what, install, run
and read, and its five-minute walk-through runs as written, from an empty folder outside the
repository (the shell block after the walk-through marker, then the Python block after it)."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"
MARKER = "<!-- walkthrough:"
FIRST_SCREEN = 60  # lines


def blocks(text, language):
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def walkthrough():
    text = README.read_text()
    assert MARKER in text, "the README has no walk-through marker"
    after = text.split(MARKER, 1)[1]
    return blocks(after, "sh")[0], blocks(after, "python")[0]


def test_first_screen_answers_what_install_run_read():
    head = "\n".join(README.read_text().splitlines()[:FIRST_SCREEN])
    commands = blocks(head, "sh")[0].splitlines()
    assert commands[0].endswith("pip install . && supercav dive --depth 50")
    assert commands[1].endswith("pip install '.[test]' && python -m pytest -q")
    assert "**What it does.**" in head
    assert MARKER in head and "supercav dive" in head
    assert "open_result" in head  # reading the result


def test_walkthrough_commands_are_shipped_commands():
    shell, _ = walkthrough()
    from typer.main import get_command

    from supercav_cli.cli import app

    known = set(get_command(app).commands)
    for line in shell.splitlines():
        words = line.split("#")[0].split()
        if words:
            assert words[0] == "supercav" and words[1] in known, line


@pytest.mark.slow  # a trim, a dive, its figures and flight, a six-case sweep
def test_walkthrough_runs_as_written(tmp_path):
    shell, python = walkthrough()
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}"
               f"{os.environ.get('PATH', '')}")
    for line in shell.splitlines():
        command = line.split("#")[0].strip()
        if not command:
            continue
        res = subprocess.run(["bash", "-c", command], cwd=tmp_path, env=env,
                             capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, (command, res.stderr[-2000:])
    for name in ("trim.h5", "dive.h5", "dive-trajectory.png", "dives.h5"):
        assert (tmp_path / "outputs" / name).is_file(), name
    res = subprocess.run([sys.executable, "-c", python], cwd=tmp_path, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    lines = res.stdout.splitlines()
    assert lines[0] == "dive True Solve_Succeeded"
    assert re.match(r"T = \d\.\d{4} s, final depth 50\.000 m, peak thrust [\d.]+ kN", lines[1])
    rows = [line.split() for line in lines if line.startswith("case_")]
    assert [float(r[1]) for r in rows] == [5.0, 10.0, 20.0, 30.0, 40.0, 50.0]
    assert all(r[3] == "True" for r in rows)
    durations = [float(r[2]) for r in rows]
    assert durations == sorted(durations)  # a deeper dive takes longer (paper Fig. 7)
