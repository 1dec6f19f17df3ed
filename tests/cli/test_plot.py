"""Figures and the report (issue 5): every figure kind is drawn from small real solutions,
the written files are valid images, the plotted data are the HDF5 data, and the report's
verdicts are computed from the solved families."""

import copy
import os
import re
import subprocess
import sys

import h5py
import numpy as np
import pytest
import yaml
from matplotlib.image import imread
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.plot import figures as F
from supercav_cli.results.plot_data import read_result
from supercav_cli.plot.render import plot_file, save_figures
from supercav_cli.plot.report import check_claims

pytestmark = pytest.mark.slow

PNG = b"\x89PNG\r\n\x1a\n"
FIGURES = ("trajectory", "controls", "velocities", "euler", "alpha_p", "immersions", "flown")

DIVES = """\
family: dive
parameter: depth
settings:
  grid.intervals: 20
chains:
  - [3.0, 6.0]
"""
FIXED = DIVES.replace("settings:\n", "settings:\n  fixed_controls.thrust: 16500.0\n")
TURNS = """\
family: turn
parameter: heading
settings:
  grid.intervals: 20
chains:
  - [10.0]
"""


def cli(*args):
    result = CliRunner().invoke(app, [str(a) for a in args])
    return result


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    sweeps = d / "sweeps"
    sweeps.mkdir()
    (sweeps / "dives.yaml").write_text(DIVES)
    (sweeps / "dives-fixed.yaml").write_text(FIXED)
    (sweeps / "turns.yaml").write_text(TURNS)
    res = cli("report", "-o", d / "out", "--sweeps", sweeps, "--workers", 1, "--fly-runs", 2)
    return d, sweeps, res


@pytest.fixture(scope="module")
def files(tmp_path_factory, report):
    """Small real solutions shared by the tests: a dive, a turn, an intercept, and a sweep
    (the 2-case dive sweep the report fixture solved)."""
    d = tmp_path_factory.mktemp("solved")
    out = {}
    for name, args in (("dive", ["dive", "--depth", 5, "--nodes", 20]),
                       ("turn", ["turn", "--heading", 10, "--nodes", 20]),
                       ("track", ["track", "--angle", 10, "--nodes", 40])):
        out[name] = d / f"{name}.h5"
        res = cli(*args, "-o", out[name], "-q")
        assert res.exit_code == 0, res.output
    out["sweep"] = report[0] / "out" / "dives.h5"
    return out


def lines_by_gid(fig):
    found = {}
    for ax in fig.axes:
        for line in ax.get_lines():
            if line.get_gid():
                found.setdefault(line.get_gid(), []).append((ax, line))
    return found


def one(fig, gid):
    hits = lines_by_gid(fig)[gid]
    return hits[0]


def assert_png(path):
    assert path.read_bytes()[:8] == PNG
    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 500


# the turn's PNGs are written by the command line test, the sweep's by the report test
@pytest.mark.parametrize("kind", ["dive", "track"])
def test_plot_writes_valid_pngs(files, kind, tmp_path):
    paths, problem = plot_file(files[kind], tmp_path)
    assert problem is None  # the plan flies, as verify would say
    expected = FIGURES + (("summary",) if kind == "sweep" else ())
    stem = files[kind].stem
    assert sorted(p.name for p in paths) == sorted(f"{stem}-{n}.png" for n in expected)
    for p in paths:
        assert p.parent == tmp_path
        assert_png(p)


def test_dive_figures_plot_the_stored_data(files):
    data = read_result(files["dive"])
    with h5py.File(files["dive"], "r") as h5:
        t = h5["time"][()]
        x, z = h5["states/x"][()], h5["states/z"][()]
        thrust, cav = h5["controls/thrust"][()], h5["controls/cavitator"][()]
        t_controls = h5["controls/control_time"][()]
        q = h5["states/q"][()]
        theta, psi = h5["outputs/theta"][()], h5["outputs/psi"][()]
        alpha_p, crit = h5["outputs/alpha_p"][()], h5["outputs/alpha_p_critical"][0]
        h_p, imm = h5["outputs/h_p"][()], h5["outputs/immersion_fin_1"][()]
    name = data["name"]

    fig = F.figure_trajectory([data])
    ax, line = one(fig, f"{name}:depth")
    np.testing.assert_allclose(line.get_xdata(), x)
    np.testing.assert_allclose(line.get_ydata(), -z)  # depth positive down
    assert ax.yaxis_inverted() and "depth [m]" in ax.get_ylabel()
    assert line.get_ydata()[-1] == pytest.approx(5.0, abs=1e-3)

    fig = F.figure_controls([data])
    ax, line = one(fig, f"{name}:thrust")
    # continuous actuators: the stored values at /controls/control_time, linear in between
    np.testing.assert_allclose(line.get_xdata(), t_controls)
    assert t_controls[0] == 0.0 and t_controls[-1] == t[-1]
    np.testing.assert_allclose(line.get_ydata(), thrust / 1e3)
    assert line.get_drawstyle() == "default" and ax.get_ylabel() == "thrust [kN]"
    _, lo = one(fig, "bound:thrust:min")
    _, hi = one(fig, "bound:thrust:max")
    assert lo.get_ydata()[0] == 0.0 and hi.get_ydata()[0] == pytest.approx(33.0)
    assert hi.get_linestyle() == "--"
    _, line = one(fig, f"{name}:cavitator")
    np.testing.assert_allclose(line.get_ydata(), np.degrees(cav))
    _, hi = one(fig, "bound:cavitator:max")
    assert hi.get_ydata()[0] == pytest.approx(10.0)  # torpedo.yaml: max_deg 10
    assert [a.get_ylabel() for a in fig.axes if a.get_visible()][0] == "thrust [kN]"

    fig = F.figure_velocities([data])
    ax, line = one(fig, f"{name}:q")
    np.testing.assert_allclose(line.get_ydata(), np.degrees(q))
    assert "[deg/s]" in ax.get_ylabel() and "time [s]" in ax.get_xlabel()
    ax, line = one(fig, f"{name}:v")  # planar dive: v is zero, shown as zero (no offset)
    assert np.max(np.abs(line.get_ydata())) < 1e-9 and ax.get_ylim() == (-1.0, 1.0)

    fig = F.figure_euler([data])
    _, line = one(fig, f"{name}:theta")
    np.testing.assert_allclose(line.get_ydata(), np.degrees(theta))
    _, line = one(fig, f"{name}:psi")
    np.testing.assert_allclose(line.get_ydata(), np.degrees(np.unwrap(psi)))

    fig = F.figure_alpha_p([data])
    _, line = one(fig, f"{name}:alpha_p")
    np.testing.assert_allclose(line.get_ydata(), np.degrees(np.abs(alpha_p)))
    _, line = one(fig, "critical:alpha_p")
    assert line.get_ydata()[0] == pytest.approx(np.degrees(crit))
    _, line = one(fig, f"{name}:h_p")
    np.testing.assert_allclose(line.get_ydata(), h_p * 1e3)

    fig = F.figure_immersions([data])
    ax, line = one(fig, f"{name}:immersion_fin_1")
    np.testing.assert_allclose(line.get_ydata(), imm)
    assert len([g for g in lines_by_gid(fig) if ":immersion_fin_" in g]) == 4


def test_every_axis_has_units(files):
    data = read_result(files["turn"])
    unit = re.compile(r"\[[^\]]+\]")
    for fn in F.MANEUVER_FIGURES.values():
        fig = fn([data])
        axes = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
        for ax in axes:
            labels = [ax.get_ylabel()] + ([ax.get_zlabel()] if ax.name == "3d" else [])
            labels += [ax.get_xlabel()] if ax.get_xlabel() else []  # shared x: bottom row
            for label in labels:
                assert unit.search(label), (fn.__name__, label)
        assert any(unit.search(ax.get_xlabel()) for ax in axes), fn.__name__


def test_turn_and_track_trajectories_are_3d_with_target_path(files):
    turn = read_result(files["turn"])
    fig = F.figure_trajectory([turn])
    ax, line = one(fig, f"{turn['name']}:path3d")
    xs, ys, zs = line.get_data_3d()
    np.testing.assert_allclose(xs, turn["states"]["x"])
    np.testing.assert_allclose(ys, turn["states"]["y"])
    np.testing.assert_allclose(zs, -turn["states"]["z"])
    assert ax.zaxis_inverted()
    assert not any(g.startswith("target:") for g in lines_by_gid(fig))

    track = read_result(files["track"])
    with h5py.File(files["track"], "r") as h5:
        tx, ty, tz = (h5[f"outputs/target_{a}"][()] for a in "xyz")
    fig = F.figure_trajectory([track])
    hits = lines_by_gid(fig)[f"target:{track['name']}"]
    assert len(hits) == 3  # 3-D view, plan view and depth panel
    xs, ys, zs = [line for ax, line in hits if ax.name == "3d"][0].get_data_3d()
    np.testing.assert_allclose(xs, tx)
    np.testing.assert_allclose(ys, ty)
    np.testing.assert_allclose(zs, -tz)
    plan = [line for ax, line in hits if ax.name != "3d"][0]
    np.testing.assert_allclose(plan.get_xdata(), tx)
    # the vehicle ends inside the target sphere
    end = np.array([track["states"][a][-1] for a in "xyz"])
    assert np.linalg.norm(end - np.array([tx[-1], ty[-1], tz[-1]])) <= 2.0 + 1e-6


def test_sweep_figures_overlay_the_family(files):
    sweep = read_result(files["sweep"])
    assert sweep["kind"] == "sweep" and [c["value"] for c in sweep["cases"]] == [3.0, 6.0]
    figs = F.figures_for(sweep)
    assert set(figs) == set(FIGURES) | {"summary"}
    with h5py.File(files["sweep"], "r") as h5:
        table = summary_columns(h5)
        z1 = h5["case_001/states/z"][()]
    fig = figs["trajectory"]
    gids = lines_by_gid(fig)
    assert {"case_000:depth", "case_001:depth"} <= set(gids)
    np.testing.assert_allclose(gids["case_001:depth"][0][1].get_ydata(), -z1)
    assert fig.legends and [t.get_text() for t in fig.legends[0].get_texts()] == ["3 m", "6 m"]
    _, line = one(figs["summary"], "summary:duration")
    np.testing.assert_allclose(line.get_xdata(), table["value"])
    np.testing.assert_allclose(line.get_ydata(), table["duration_s"])
    _, line = one(figs["summary"], "summary:solve_time")
    np.testing.assert_allclose(line.get_ydata(), table["solve_time_s"])
    # many cases: a colour bar instead of a long legend
    many = [dict(c, value=float(v), name=f"c{v}") for v, c in
            zip(range(10), sweep["cases"] * 5)]
    fig = F.figure_euler(many)
    assert not fig.legends and any(a.get_label() == "<colorbar>" for a in fig.axes)


def test_svg_and_pdf_output(files, tmp_path):
    fig = F.figure_alpha_p([read_result(files["dive"])])
    svg, = save_figures({"alpha_p": fig}, tmp_path, "dive", fmt="svg")
    assert svg.name == "dive-alpha_p.svg" and b"<svg" in svg.read_bytes()[:500]
    pdf, = save_figures({"alpha_p": fig}, tmp_path, "dive", fmt="pdf")
    assert pdf.read_bytes()[:5] == b"%PDF-"


def test_cli_plot_headless_and_error_conventions(files, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "MPLBACKEND",
                                                             "WAYLAND_DISPLAY")}
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "plot", str(files["turn"]),
                          "-o", "figs"], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert f"{len(FIGURES)} figures" in res.stdout
    for name in FIGURES:
        assert_png(tmp_path / "figs" / f"turn-{name}.png")

    def error(args, code):
        r = cli("plot", *args)
        assert r.exit_code == code, r.output
        lines = [ln for ln in r.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("supercav: error: "), r.output
        assert "Traceback" not in r.output
        return lines[0]

    assert "exists" in error([files["turn"], "-o", tmp_path / "figs"], 4)  # no --overwrite
    assert cli("plot", files["turn"], "-o", tmp_path / "figs", "--overwrite", "-q").exit_code == 0
    assert "not found" in error([tmp_path / "missing.h5"], 2)
    (tmp_path / "text.h5").write_text("not hdf5")
    assert "HDF5" in error([tmp_path / "text.h5"], 2)
    with h5py.File(tmp_path / "foreign.h5", "w") as h5:
        h5["a"] = [1.0]
    assert "not a supercav" in error([tmp_path / "foreign.h5"], 2)
    assert cli("trim", "-o", tmp_path / "trim.h5", "-q").exit_code == 0
    assert "trim" in error([tmp_path / "trim.h5", "-o", tmp_path], 2)
    assert "--format" in error([files["dive"], "-o", tmp_path / "x", "--format", "jpg"], 2)
    (tmp_path / "afile").write_text("")
    assert "not a folder" in error([files["dive"], "-o", tmp_path / "afile"], 4)


def summary_columns(h5):
    """{column name: values} of a sweep file's /summary."""
    table = h5["summary"]
    return {name: table[name][()] for name in table if name != "case"}


def test_report_end_to_end(report):
    d, sweeps, res = report
    assert res.exit_code == 0, res.output
    out = d / "out"
    text = (out / "report.md").read_text()
    for stem in ("dives", "dives-fixed", "turns"):
        assert (out / f"{stem}.h5").exists()
    links = re.findall(r"!\[[^\]]*\]\((figures/[^)]+)\)", text)
    assert len(links) >= 15
    for link in links:
        assert_png(out / link)  # relative links that resolve
    assert {f"dives-{n}.png" for n in FIGURES + ("summary",)} <= {
        p.name for p in (out / "figures").iterdir()}
    # the claim is checked from the data: free vs fixed thrust, per depth
    with h5py.File(out / "dives.h5", "r") as a, h5py.File(out / "dives-fixed.h5", "r") as b:
        free, fixed = summary_columns(a), summary_columns(b)
    solve = float(np.sum(free["solve_time_s"]))
    np.testing.assert_array_equal(free["value"], fixed["value"])
    faster = bool(np.all(free["duration_s"] < fixed["duration_s"]))
    row = [ln for ln in text.splitlines() if ln.startswith("| 2 | Fig. 8 |")][0]
    assert ("| agrees |" in row) == faster and ("DIFFERS" in row) == (not faster)
    section = text.split("### 2. ")[1].split("### 3. ")[0]  # the claim beside its figure
    assert "](figures/dives-free-vs-fixed-durations.png)" in section
    for depth, t_free, t_fixed in zip(free["value"], free["duration_s"], fixed["duration_s"]):
        assert f"{depth:g} m: {t_free:.3f} s vs {t_fixed:.3f} s" in row
    # per family: solve time from /summary, wall time, verification errors
    fam_row = [ln for ln in text.splitlines() if ln.startswith("| dives | dive")][0]
    assert f"| {solve:.1f} |" in fam_row
    assert "not run" in text  # alpha and tracking sweeps were not part of this run
    # no cavity contact: the verdict follows max h_p of the stored cases
    with h5py.File(out / "turns.h5", "r") as h5:
        hp = max(h5[n]["outputs/h_p"][()].max() for n in h5 if n.startswith("case_"))
    row = [ln for ln in text.splitlines() if "does not touch the cavity in any turn" in ln][0]
    assert ("agrees" in row) == (hp < 0)
    assert "hold by construction" in text  # the no-contact constraint is named


def test_report_flies_the_nearest_cases_and_tabulates_their_fly_files(report, tmp_path):
    """The fly section: the dive case nearest 50 m (6 m of 3 and 6) and the turn, written
    as maneuver files of their own that verify and hold the sweep's case, each also planned
    with the actuator margin (slower, and within the narrower limits); each row of the table
    is its fly file's summary; the same study flown again by `supercav fly` from the written
    plan gives the same runs."""
    import json

    from supercav_cli.errors import ConfigError
    from supercav_cli.plot.report.flying import CLEARANCE, MARGIN
    from supercav_cli.results.sweep import write_case_as_maneuver

    d, _, _ = report
    out = d / "out"
    text = (out / "report.md").read_text()
    section = text.split("## Beyond the paper: the plans flown in `dispersed.yaml`")[1]
    stems = ("dives-case_001", "dives-case_001-margin", "turns-case_000",
             "turns-case_000-margin")
    assert {p.name for p in (out / "fly").iterdir()} == {
        f"{s}{end}.h5" for s in stems for end in ("", "-fly")}
    sweep_case = [c for c in read_result(out / "dives.h5")["cases"] if c["name"] == "case_001"]
    plan = read_result(out / "fly" / "dives-case_001.h5")
    assert plan["kind"] == "maneuver" and sweep_case[0]["value"] == 6.0
    for name in ("u", "w", "q", "z"):
        np.testing.assert_array_equal(plan["states"][name], sweep_case[0]["states"][name])
    for stem in ("dives-case_001", "dives-case_001-margin"):
        res = cli("verify", out / "fly" / f"{stem}.h5")
        assert res.exit_code == 0 and "verified: the plan flies" in res.output
    margin = read_result(out / "fly" / "dives-case_001-margin.h5")
    assert margin["solver"]["final_time"] > plan["solver"]["final_time"]
    def thrust_rate(p):  # linear controls: the slope between control times
        return np.max(np.abs(np.diff(p["controls"]["thrust"]) / np.diff(p["control_time"])))

    limit = MARGIN["actuators.thrust"]
    assert np.max(margin["controls"]["thrust"]) <= limit["max"] * (1 + 1e-6)
    assert thrust_rate(margin) <= limit["rate"] * (1 + 1e-6)
    assert thrust_rate(plan) > limit["rate"]  # the shipped plan ramps faster
    # and keeps the transom CLEARANCE off the wall where the shipped one keeps 10 mm
    assert yaml.safe_load(margin["maneuver_config"])["no_contact"]["margin"] == CLEARANCE
    assert np.max(margin["outputs"]["h_p"]) <= -CLEARANCE + 1e-7
    assert np.max(plan["outputs"]["h_p"]) > -CLEARANCE
    for stem, label, planned in (("dives-case_001", "dive 6 m", "as shipped"),
                                 ("dives-case_001-margin", "dive 6 m", "with margin"),
                                 ("turns-case_000", "turn 10 deg", "as shipped")):
        with h5py.File(out / "fly" / f"{stem}-fly.h5", "r") as h5:
            summaries = json.loads(h5.attrs["summary"])
        assert set(summaries) == {"open-loop", "lqr", "lqr-water"}
        for controller, s in summaries.items():
            row = [ln for ln in section.splitlines()
                   if ln.startswith(f"| {label} | {planned} |") and f"| {controller} |" in ln]
            assert len(row) == 1, (label, planned, controller)
            assert f"| {s['successes']} / 2 |" in row[0]
            assert f"{s['mean_miss']:.3g} / {s['p95_miss']:.3g} / {s['worst_miss']:.3g}" \
                in row[0]
        again = tmp_path / f"{stem}-again.h5"
        res = cli("fly", out / "fly" / f"{stem}.h5", "-s", "dispersed.yaml", "--runs", 2,
                  "--controller", "open-loop", "--controller", "lqr", "--controller",
                  "lqr-water", "-o", again, "-q")
        assert res.exit_code == 0, res.output
        with h5py.File(again, "r") as h5:
            assert json.loads(h5.attrs["summary"]) == summaries
    assert "figures/dives-case_001-fly-fan.png" in section
    assert "figures/dives-case_001-margin-fly-miss.png" in section
    with pytest.raises(ConfigError, match="no case 'case_009'.*allowed: case_000, case_001"):
        write_case_as_maneuver(out / "dives.h5", "case_009", tmp_path / "x.h5", "")


def test_fly_flies_a_case_of_a_sweep_file(report, tmp_path, monkeypatch):
    """`supercav fly SWEEP.h5 --case VALUE`: the case written beside the output as the plan
    the fly file names, flown as the report's fly section flew it (same summary); a sweep
    without --case, an unknown case and --case on a maneuver file are refused in one line;
    a dry run writes nothing."""
    import json

    d, _, _ = report
    sweep = d / "out" / "dives.h5"
    monkeypatch.chdir(tmp_path)
    res = cli("fly", sweep, "--case", 6, "--dry-run")
    assert res.exit_code == 0 and "dive to depth 6 m" in res.output, res.output
    assert list(tmp_path.iterdir()) == []
    res = cli("fly", sweep, "--case", 6, "-s", "dispersed.yaml", "--runs", 2, "--controller",
              "open-loop", "--controller", "lqr", "--controller", "lqr-water", "-o", "six.h5",
              "-q")
    assert res.exit_code == 0, res.output
    with h5py.File("six.h5", "r") as h5:
        assert h5.attrs["plan"] == "six.plan.h5"
        mine = json.loads(h5.attrs["summary"])
    with h5py.File(d / "out" / "fly" / "dives-case_001-fly.h5", "r") as h5:
        assert mine == json.loads(h5.attrs["summary"])
    assert read_result("six.plan.h5")["value"] == 6.0
    for args, words in ((["fly", sweep], "a sweep file (allowed: a single maneuver file"),
                        (["fly", sweep, "--case", 7], "--case 7: no such case (allowed: a case "
                         "name or its swept value: case_000 (3), case_001 (6))"),
                        (["fly", "six.plan.h5", "--case", 6], "--case 6: not a sweep file")):
        res = cli(*args, "-o", "other.h5")
        assert res.exit_code == 2 and words in res.output and "Traceback" not in res.output, \
            res.output
    assert not (tmp_path / "other.h5").exists()


def test_report_refuses_to_overwrite_and_resumes(report):
    d, sweeps, _ = report
    out = d / "out"
    before = (out / "dives.h5").stat().st_mtime_ns
    res = cli("report", "-o", out, "--sweeps", sweeps)
    assert res.exit_code == 4 and "supercav: error:" in res.output
    res = cli("report", "-o", out, "--sweeps", sweeps, "--resume", "--fly-runs", 0)
    assert res.exit_code == 0, res.output
    assert "reused" in res.output
    assert (out / "dives.h5").stat().st_mtime_ns == before  # not solved again
    fam_row = [ln for ln in (out / "report.md").read_text().splitlines()
               if ln.startswith("| dives | dive")][0]
    assert "earlier run; reused" in fam_row  # the wall time measured by the first run
    assert "figures up to date" in res.output
    res = cli("report", "-o", d / "none", "--sweeps", d / "no-such-folder")
    assert res.exit_code == 2 and "supercav: error:" in res.output


def test_report_without_figures_has_the_same_claims_and_no_image(report, tmp_path):
    import shutil

    d, sweeps, _ = report
    out = tmp_path / "out"
    shutil.copytree(d / "out", out, ignore=shutil.ignore_patterns("figures", "fly"))
    res = cli("report", "-o", out, "--sweeps", sweeps, "--resume", "--fly-runs", 0,
              "--no-figures")
    assert res.exit_code == 0, res.output
    assert "drawing" not in res.output and not (out / "figures").exists()
    text = (out / "report.md").read_text()
    assert "![" not in text and "figures/" not in text

    def claim_rows(md):
        return [ln for ln in md.splitlines() if re.match(r"\| \d+ \| Fig", ln)]

    assert claim_rows(text) == claim_rows((d / "out" / "report.md").read_text())
    assert len(claim_rows(text)) >= 5


def test_claims_are_computed_not_written(report):
    d, _, _ = report
    out = d / "out"
    fam = {"dives": read_result(out / "dives.h5"), "dives_fixed": read_result(out / "dives-fixed.h5"),
           "turns": read_result(out / "turns.h5")}
    verdicts = {c["id"]: c["verdict"] for c in check_claims(fam, {})}
    # make the fixed-thrust dives faster than the free ones: the verdict must turn
    slow = copy.deepcopy(fam)
    for case in slow["dives_fixed"]["cases"]:
        case["solver"]["final_time"] = 0.01
    assert {c["id"]: c["verdict"] for c in check_claims(slow, {})}["free-thrust-faster"] \
        == "DIFFERS"
    assert verdicts["free-thrust-faster"] != "not run"
    # a turn that touches the cavity
    touch = copy.deepcopy(fam)
    touch["turns"]["cases"][0]["outputs"]["h_p"][3] = 0.004
    got = {c["id"]: c for c in check_claims(touch, {})}
    assert got["turns-no-contact"]["verdict"] == "DIFFERS"
    assert "4.00 mm" in got["turns-no-contact"]["value"]
    assert got["no-contact-everywhere"]["verdict"] == "DIFFERS"
    # a flat turn (no roll, no depth change) is not three-dimensional
    flat = copy.deepcopy(fam)
    for key in ("phi", "depth"):
        flat["turns"]["cases"][0]["outputs"][key][:] = 0.0
    got = {c["id"]: c["verdict"] for c in check_claims(flat, {})}
    assert got["turns-3d"] == "DIFFERS" and got["turns-roll"] == "DIFFERS"
