"""Helpers shared by the tests that run the real command line in a subprocess."""

import hashlib
import subprocess
import sys

import yaml

from supercav_cli.config.loader import package_config


def run_cli(args, cwd, timeout=600):
    return subprocess.run([sys.executable, "-m", "supercav_cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)


def invoke(args, cwd):
    """The command line in this process (typer's CliRunner) with ``cwd`` as the current
    folder, as a user in that folder would run it."""
    import os

    from typer.testing import CliRunner

    from supercav_cli.cli import app

    old = os.getcwd()
    os.chdir(cwd)
    try:
        return CliRunner().invoke(app, [str(a) for a in args])
    finally:
        os.chdir(old)


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def maneuver_file(tmp_path, name, family="dive", **changes):
    """The shipped maneuver file with dotted-path changes, written to tmp_path/name."""
    data = yaml.safe_load(package_config(f"maneuvers/{family}.yaml").read_text())
    for dotted, value in changes.items():
        node = data
        keys = dotted.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data))
    return path


def small_dive(folder, name="dive.h5", intervals=6, depth=3):
    """A small stored dive (``intervals`` Radau intervals, interpreted code) written by the
    command line into ``folder``: the plan that file, fly and dry-run tests read."""
    from typer.testing import CliRunner

    from supercav_cli.cli import app

    m = maneuver_file(folder, "m.yaml", **{"grid.intervals": intervals,
                                           "continuation.intervals": 10,
                                           "compiled_code.enabled": False})
    res = CliRunner().invoke(app, ["dive", "--depth", str(depth), "-m", str(m), "-o",
                                   str(folder / name), "-q"])
    assert res.exit_code == 0, res.output
    return folder / name


class SolveStarted(AssertionError):
    """Raised by ``forbid_solves`` when an NLP or an integrator is built."""


def forbid_solves(monkeypatch):
    """Make building an NLP or an integrator raise SolveStarted in this test: input that must
    be refused before any work is checked by what it started, not by a wall time (which a
    busy machine stretches)."""
    import casadi

    def refuse(kind):
        def raiser(*args, **kwargs):
            raise SolveStarted(f"a {kind} was built for input that should have been refused")
        return raiser

    monkeypatch.setattr(casadi, "nlpsol", refuse("solver (nlpsol)"))
    monkeypatch.setattr(casadi, "integrator", refuse("flight (integrator)"))
