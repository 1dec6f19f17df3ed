"""Input refused at once and outputs checked before any work (issue 12): ranges of the
physical options, the cavity that must enclose the body, output paths, file modes that follow
the umask, help that shows the shipped defaults, --json naming its output."""

import json
import os
import stat

import h5py
import pytest
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.io.files import write_text

from helpers.cli import forbid_solves, maneuver_file, run_cli


def refused(args, code=2, *needles, cwd=None):
    with pytest.MonkeyPatch.context() as mp:  # refused before any work: no NLP, no flight
        forbid_solves(mp)
        res = CliRunner().invoke(app, [str(a) for a in args])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code == code, (res.exit_code, res.output)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("supercav: error: "), res.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


@pytest.mark.parametrize("args,needles", [
    (["dive", "--depth", "1e308"], ["--depth", "less than or equal to 200"]),
    (["dive", "--depth", "-5"], ["--depth", "greater than 0"]),
    (["dive", "--nodes", "2"], ["--nodes", "greater than or equal to 3"]),
    (["dive", "--nodes", "20000"], ["--nodes", "less than or equal to 1000"]),
    (["dive", "--speed", "10"], ["--speed", "trim.speed", "greater than or equal to 40"]),
    (["dive", "--alpha", "-1"], ["--alpha", "greater than or equal to 0"]),
    (["track", "--target-speed", "200"], ["--target-speed", "less than 100"]),
    (["turn", "--heading", "400"], ["--heading"]),
    (["climb", "--height", "1e9"], ["--height", "less than or equal to 200"]),
    (["trim", "--speed", "1e9"], ["--speed", "less than or equal to 200"]),
    (["trim", "--sigma", "0.5"], ["--sigma", "less than or equal to 0.1"]),
    (["trim", "--sigma", "0.03"], ["--sigma", "not supercavitating", "sigma < 0.028"]),
    (["verify", "x.h5", "--tol", "-1"], ["--tol"]),
])
def test_out_of_range_is_refused_at_once(tmp_path, monkeypatch, args, needles):
    monkeypatch.chdir(tmp_path)
    refused(args + ["-o", "out.h5"] if args[0] != "verify" else args, 2, *needles)
    assert list(tmp_path.iterdir()) == []


def test_output_paths_are_checked_before_any_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "F").mkdir()
    (tmp_path / "afile").write_text("x")
    os.mkfifo(tmp_path / "fifo")
    msg = refused(["dive", "-o", "F"], 4, "F: is a folder", "F/result.h5")
    assert "--overwrite" not in msg  # it would not help
    refused(["dive", "-o", "newdir/"], 4, "names a folder")
    refused(["dive", "-o", ""], 4, "empty file name")
    refused(["trim", "-o", "fifo", "--overwrite"], 4, "not a regular file")
    assert stat.S_ISFIFO(os.stat(tmp_path / "fifo").st_mode)  # never replaced
    for command in (["dive"], ["trim"], ["climb"]):
        refused(command + ["-o", "afile/x.h5"], 4, "afile")  # its folder cannot be made
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\nchains: [[2.0]]\n")
    refused(["sweep", "s.yaml", "-o", "afile/s.h5"], 4, "afile")
    refused(["sweep", "s.yaml", "-o", "F"], 4, "is a folder")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["F", "afile", "fifo", "s.yaml"]
    assert not any((tmp_path / "F").iterdir())
    # a folder that access() calls writable for root but where no file can be made (/proc):
    # found by making a file there before the work, not by the write after it
    refused(["dive", "-o", "/proc/x.h5"], 4, "/proc: folder is not writable")
    refused(["trim", "-o", "/proc/new/x.h5"], 4, "/proc/new: cannot be created")


@pytest.mark.slow  # solves through the CLI, several times
def test_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        res = run_cli(["trim", "-o", "t.h5", "-q"], tmp_path)
        assert res.returncode == 0, res.stderr
        m = maneuver_file(tmp_path, "m.yaml", **{"grid.intervals": 6,
                                                 "continuation.intervals": 10,
                                                 "compiled_code.enabled": False})
        assert run_cli(["dive", "--depth", 3, "-m", m, "-o", "d.h5", "-q"],
                       tmp_path).returncode == 0
        assert run_cli(["plot", "d.h5", "-o", "figs", "-q"], tmp_path).returncode == 0
        write_text(tmp_path / "report.md", "text")
    finally:
        os.umask(old)
    for path in [tmp_path / "t.h5", tmp_path / "d.h5", tmp_path / "report.md",
                 *sorted((tmp_path / "figs").glob("*.png"))]:
        assert stat.S_IMODE(os.stat(path).st_mode) == 0o640, (path, oct(os.stat(path).st_mode))


def help_text(command):
    """The --help text of a command as one line (the box drawing removed)."""
    out = CliRunner().invoke(app, [command, "--help"]).output
    return " ".join(out.replace("\u2502", " ").split())


def test_help_shows_the_shipped_defaults():
    text = help_text("dive")
    for fragment in ("dive.depth, m; shipped 50", "shipped 0.01", "grid.intervals; shipped 60",
                     "trim.speed; shipped 85"):
        assert fragment in text, fragment
    text = help_text("track")
    for fragment in ("shipped 90", "shipped 1000", "shipped 12", "shipped 2"):
        assert fragment in text, fragment
    text = help_text("trim")
    assert "shipped 85" in text and "shipped 0.02" in text
    text = help_text("sweep")
    assert "supercav[dask]" in text
    assert "<bool>" not in text  # flags take no value


@pytest.mark.slow  # solves through the CLI, several times
def test_a_coarse_grid_never_passes_for_a_result_that_misses_its_end(tmp_path):
    """Asked for 20 m on 3 intervals: the old midpoint plan ended 14.3 m down with exit 0.
    Now either the refined plan flies to 20 m (exit 0) or the run says it does not (5)."""
    m = maneuver_file(tmp_path, "m.yaml", **{"compiled_code.enabled": False})
    res = run_cli(["dive", "--depth", 20, "--nodes", 3, "-m", m, "-o", "d.h5", "--json",
                   "-q"], tmp_path)
    summary = json.loads(res.stdout)
    assert summary["output"].endswith(".h5")  # --json names the file it wrote
    with h5py.File(tmp_path / summary["output"]) as h5:
        z = h5["verification/states/z"][()]
        flown_depth = z[0] - z[-1]
        verified = bool(h5.attrs["verified"])
    assert verified == (res.returncode == 0)
    if res.returncode == 0:
        assert abs(flown_depth - 20.0) <= 0.05, flown_depth
        assert summary["verification"]["end_condition"]["ok"]
    else:
        assert res.returncode == 5 and summary["output"].endswith(".not-verified.h5")
