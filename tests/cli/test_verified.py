"""The command line when a plan converges but does not fly: exit code 5, the result in
<name>.not-verified.h5 flagged verified = false, the good file untouched; `supercav verify`
both ways."""

import json

import h5py
import pytest

from supercav_cli.config.loader import package_config

from helpers.cli import digest, run_cli

pytestmark = pytest.mark.slow
PAPER_DIVE = str(package_config("maneuvers/paper/dive.yaml"))


def one_line(stderr):
    lines = [ln for ln in stderr.strip().splitlines() if ln.startswith("supercav:")]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("verified")
    good = run_cli(["dive", "--depth", 10, "--nodes", 30, "-o", "d.h5", "--json"], d)
    assert good.returncode == 0, good.stderr
    before = digest(d / "d.h5")
    # --overwrite: d.h5 may be replaced, but only by a plan that flies
    bad = run_cli(["dive", "--depth", 10, "-m", PAPER_DIVE, "-o", "d.h5", "--json",
                   "--overwrite"], d)
    assert digest(d / "d.h5") == before
    return d, json.loads(good.stdout), bad


def test_converged_plan_that_does_not_fly_exits_5_and_keeps_the_good_file(files):
    d, good, bad = files
    assert bad.returncode == 5, bad.stderr
    line = one_line(bad.stderr)
    assert "converged but the plan does not fly" in line and "d.not-verified.h5" in line
    assert "flown body rate error" in line and "rad/s" in line
    summary = json.loads(bad.stdout)
    assert summary["converged"] and not summary["verified"]
    assert summary["output"].endswith("d.not-verified.h5")
    assert summary["verification"]["failures"]
    with h5py.File(d / "d.not-verified.h5") as h5:
        assert h5.attrs["converged"] and not h5.attrs["verified"]
        assert not h5["verification"].attrs["verified"]
        assert "flown body rate error" in h5["verification"].attrs["failures"]
        # the paper's layout, stated in the file: one control per interval of /time
        assert h5["controls"].attrs["layout"].startswith("piecewise constant")
        assert len(h5["controls/control_time"]) == len(h5["time"]) - 1
    with h5py.File(d / "d.h5") as h5:  # the verified result of the first run
        assert h5.attrs["verified"] and h5.attrs["converged"]
    assert good["verified"] and good["output"] == "d.h5"


def test_a_run_refuses_at_once_to_replace_an_earlier_not_verified_file(files, tmp_path):
    d, _, _ = files
    (tmp_path / "d.not-verified.h5").write_bytes((d / "d.not-verified.h5").read_bytes())
    before = digest(tmp_path / "d.not-verified.h5")
    res = run_cli(["dive", "--depth", 10, "-m", PAPER_DIVE, "-o", "d.h5"], tmp_path)
    assert res.returncode == 4 and "d.not-verified.h5" in one_line(res.stderr)
    assert digest(tmp_path / "d.not-verified.h5") == before
    assert not (tmp_path / "d.h5").exists()


def test_verify_reports_against_the_tolerances_both_ways(files):
    d, good, _ = files
    res = run_cli(["verify", "d.h5", "--json"], d)
    assert res.returncode == 0, res.stderr
    figures = json.loads(res.stdout)
    assert figures["verified"] and figures["failures"] == []
    assert figures["max_position_error"] == pytest.approx(
        good["verification"]["max_position_error"], rel=1e-6, abs=1e-9)
    assert figures["tolerances"]["position"] == 0.05
    res = run_cli(["verify", "d.not-verified.h5"], d)
    assert res.returncode == 5, res.stderr
    assert "NOT VERIFIED" in res.stdout and "body rate error" in res.stdout
    for tol in ("-1", "0", "nan", "1"):
        res = run_cli(["verify", "d.h5", "--tol", tol], d)
        assert res.returncode == 2 and "--tol" in one_line(res.stderr)


def test_verify_plot_draws_this_flight_over_the_plan(files, tmp_path):
    """--plot draws the flight just made over the plan; the plotted flown errors are those
    verify prints; the figure is never replaced without --overwrite (refused before flying)."""
    from matplotlib import pyplot as plt

    from supercav_cli.plot import figures as F

    d, _, _ = files
    res = run_cli(["verify", "d.h5", "--plot", "-o", tmp_path / "figs", "--json"], d)
    assert res.returncode == 0, res.stderr
    png = tmp_path / "figs" / "d-verified.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = json.loads(res.stdout)["max_position_error"]
    drawn = {}
    real_flown = F.figure_flown

    def spy(cases):
        drawn["position"] = F.flight_errors(cases[0])[0]
        return real_flown(cases)

    from typer.testing import CliRunner

    from supercav_cli.cli import app

    F.figure_flown = spy
    try:
        out = CliRunner().invoke(app, ["verify", str(d / "d.h5"), "--plot", "-o",
                                       str(tmp_path / "again")])
    finally:
        F.figure_flown = real_flown
        plt.close("all")
    assert out.exit_code == 0, out.output
    assert max(drawn["position"]) == pytest.approx(printed, rel=1e-6)
    res = run_cli(["verify", "d.h5", "--plot", "-o", tmp_path / "figs"], d)
    assert res.returncode == 4 and "--overwrite" in one_line(res.stderr)
    assert "flown with its stored controls" not in res.stdout  # refused before any flight


def test_a_split_only_refinement_that_fails_points_at_the_p_part(tmp_path):
    """A Radau plan that still does not fly after split refinements: the message says how to
    let the refinement raise degrees; with degrees allowed, or without any refinement, it
    does not (a 5e-4 rad/s rate tolerance is out of these meshes' reach)."""
    base = ["dive", "--depth", 5, "--nodes", 10, "--set", "compiled_code.enabled=false",
            "--set", "verification.rate=0.0005", "-q"]
    hint = "--set mesh.max_degree=6 lets it raise their degree"
    split = run_cli(base + ["--set", "mesh.max_refinements=1", "-o", "a.h5"], tmp_path)
    assert split.returncode == 5, split.stderr
    line = one_line(split.stderr)
    assert "after 1 mesh refinements" in line and hint in line
    assert "(mesh.max_degree = 3)" in line
    for extra, out in ((["--set", "mesh.max_refinements=1", "--set", "mesh.max_degree=6"],
                        "b.h5"), (["--set", "mesh.max_refinements=0"], "c.h5")):
        res = run_cli(base + extra + ["-o", out], tmp_path)
        assert res.returncode == 5, res.stderr
        assert hint not in one_line(res.stderr)
