"""Figures and tables fit for a report (issue 29): the flown errors' log axes start near their
tolerances, tolerance lines and the path panel are labelled, a 3-D path states its aspect and
has a depth panel beside it, legend handles are drawn as their lines, a control has one
spelling in every figure; tables keep their columns for wide numbers, print exact zeros as 0
and count in words that agree; `plot` of a file that `verify` refuses says so in verify's
words.

The table tests format made-up rows (fast); the figure tests draw small real solutions (a
6-interval dive, a 40-node intercept: a few seconds) and are marked slow."""

import re
import shutil

import h5py
import numpy as np
import pytest
from matplotlib.colors import to_rgba
from typer.testing import CliRunner

from supercav_cli import cli
from supercav_cli.cli import app
from supercav_cli.plot import figures as F
from supercav_cli.plot.fly_figures import fly_figures
from supercav_cli.results.plot_data import read_result
from supercav_cli.tables import ANGLE_ROUND_OFF_DEG, angle, number, plural, table

from helpers.cli import maneuver_file

# ------------------------------------------------------------------------------ tables


def cell_spans(line):
    """(start, end) of each cell of a table line (cells are separated by two or more spaces;
    a cell may hold single spaces, e.g. "NOT VERIFIED")."""
    return [m.span() for m in re.finditer(r"\S+(?: \S+)*", line)]


def assert_aligned(lines, align):
    """Every row has a cell per column, left-aligned columns start and right-aligned columns
    end at the same place in every row."""
    spans = [cell_spans(line) for line in lines]
    assert all(len(s) == len(align) for s in spans), lines
    for k, a in enumerate(align):
        edge = 0 if a == "<" else 1
        assert len({s[k][edge] for s in spans}) == 1, (k, lines)


def test_number_prints_exact_zeros_as_0_and_plural_agrees():
    assert [number(v, ".4f") for v in (0.0, -0.0, 0, 1.5)] == ["0", "0", "0", "1.5000"]
    assert number(0.0, ".1e") == "0" and number(2e-6, ".1e") == "2.0e-06"
    assert number(float("nan"), ".3g") == "nan"
    assert [plural(n, "step") for n in (0, 1, 2)] == ["0 steps", "1 step", "2 steps"]


def sweep_row(value, duration, solve, iterations, error, verified=True):
    return {"value": value, "converged": True, "verified": verified, "duration_s": duration,
            "iterations_total": iterations, "solve_time_s": solve,
            "max_position_error_m": error, "max_attitude_error_deg": 0.0,
            "max_rate_error_rad_s": 0.02}


def test_sweep_table_holds_wide_numbers_and_prints_zeros_as_0(capsys):
    rows = {"case_000": sweep_row(3.0, 1.2345, 2.5, 68, 0.0),
            # wider than the old fixed columns (8.4f, 8.2f, 6d): they pushed the row apart
            "case_001": sweep_row(1e-05, 12345.678, 123456.78, 12345678, 3.2e-4),
            "case_002": sweep_row(250.0, 2.0, 0.0, 5, 0.01, verified=False)}
    with pytest.raises(cli.typer.Exit) as stop:  # case_002 does not fly: exit 5
        cli._report_sweep(rows, "out.h5", 1.0, quiet=False, json_out=False)
    assert stop.value.exit_code == cli.EXIT_NOT_VERIFIED
    lines = capsys.readouterr().out.splitlines()
    assert lines[-1] == "wrote out.h5 (1.0 s)"
    table_lines = lines[:-1]
    assert len(table_lines) == 4
    assert_aligned(table_lines, "<><>>>>>>")
    cells = [re.split(r"\s{2,}", line.strip()) for line in table_lines]
    assert cells[1][6] == "0" and cells[1][7] == "0"  # flown errors exactly zero
    assert cells[3][5] == "0" and cells[3][2] == "NOT VERIFIED"  # solve time zero
    assert cells[2][3] == "12345.6780" and cells[2][4] == "12345678"


def test_round_off_angles_print_as_0_and_the_trim_table_names_controls_as_figures_do(
        tmp_path, monkeypatch):
    assert angle(1.27e-16, ".6g") == "0" and angle(-0.5 * ANGLE_ROUND_OFF_DEG) == "0"
    assert angle(2 * ANGLE_ROUND_OFF_DEG, ".3g") == "2e-09"  # just above: printed
    assert angle(-0.9467, ".6g") == "-0.9467"
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(app, ["trim", "-o", "t.h5"])
    assert res.exit_code == 0, res.output
    rows = {line[:40].strip(): line[40:].split() for line in res.stdout.splitlines()[1:-1]}
    assert rows["rudder 2 angle"] == ["0", "deg"]  # the symmetric vehicle's lateral rudder
    assert "immersion fin 1" in rows
    assert not any(stored in label for label in rows for stored in ("rudder_", "fin_"))
    res = CliRunner().invoke(app, ["trim", "-o", "u.h5", "--json"])
    import json

    exact = {r["name"]: r["value"] for r in json.loads(res.stdout)["trim"]}
    assert 0 < abs(exact["rudder 2 angle"]) < ANGLE_ROUND_OFF_DEG  # --json keeps the number


def test_trim_like_table_without_header_aligns_numbers():
    lines = table(None, [("speed", "85", "m/s"), ("rudder angle", "1.26945e-16", "deg")],
                  "<><", indent="  ", gap=1)
    assert lines[0].startswith("  speed ") and lines[0].index("85") + 2 == \
        lines[1].index("1.26945e-16") + len("1.26945e-16")


def maneuver_summary(steps, refinements, clearance_m=0.0, drift=0.0):
    """A dive summary as the library makes it (results.maneuver_summary; cf. `dive --json`)."""
    return {"family": "dive", "converged": True, "verified": True, "status": "Solve_Succeeded",
            "duration_s": 1.3367, "final_time_at_bound": None, "peak_thrust_N": 24583.7,
            "peak_alpha_p_deg": 1.5705, "alpha_p_critical_deg": 1.7139, "contact": False,
            "min_transom_clearance_m": clearance_m, "min_transom_clearance_delayed_m": 0.0214,
            "transcription": "radau degree 3, linear controls",
            "mesh": {"intervals": 1, "points": 4, "min_degree": 3, "max_degree": 3},
            "refinements": refinements, "iterations_final": 19, "iterations_total": 68,
            "continuation_steps": steps, "solve_time_s": 2.41, "build_time_s": 0.42,
            "final_depth_error_m": 1e-6,
            "verification": {"max_position_error": 0.0, "max_velocity_error": 0.048,
                             "max_rate_error": 0.0205, "max_attitude_error_deg": 0.039,
                             "quaternion_norm_drift": drift, "verified": True,
                             "tolerances": {"position": 0.05, "attitude_deg": 0.2,
                                            "velocity": 0.05, "rate": 0.05},
                             "end_condition": {"name": "final depth error", "value": 0.0,
                                               "limit": 0.05, "unit": "m", "ok": True}}}


def test_maneuver_summary_counts_in_agreeing_words_and_prints_zeros_as_0(capsys):
    cli._print_summary(maneuver_summary(steps=1, refinements=1), "d.h5")
    one = capsys.readouterr().out
    assert "over 1 step\n" in one and "(1 refinement)" in one
    assert "final mesh 1 interval, degree 3, 4 points" in one
    assert "0 mm with the model's cavity" in one and "0.0 mm" not in one
    assert re.search(r"\|q\| drift of the plan +0\n", one)
    assert "position 0 m" in one and "final depth error 0 m" in one
    cli._print_summary(maneuver_summary(steps=2, refinements=0, clearance_m=0.01,
                                        drift=1.8e-6), "d.h5")
    two = capsys.readouterr().out
    assert "over 2 steps\n" in two and "(0 refinements)" in two and "10.0 mm" in two
    assert "1.8e-06" in two
    # every value starts in one column (the families' summary_lines use it too)
    starts = {len(m.group(1)) for m in re.finditer(r"^(  \S.*?\s{2,})\S", two, re.M)}
    assert starts == {31}, two


def fly_summary(name, runs, ok, worst):
    return {"runs": runs, "successes": ok, "success_rate": ok / runs, "wilson_low": 0.0,
            "wilson_high": 1.0, "end_condition": "final depth error", "end_limit": 1.0,
            "end_unit": "m", "mean_miss": 0.0, "p95_miss": worst, "worst_miss": worst,
            "worst_clearance": 0.0072}


def test_fly_summary_is_a_table_that_holds_its_numbers():
    lines = cli.fly_summary_lines("d.h5", 1, "nominal.yaml", 4.4, {
        "open-loop": fly_summary("open-loop", 1, 1, 6.3e-05),
        "lqr": fly_summary("lqr", 1, 0, 123456789.0)})
    assert lines[0] == ("d.h5 flown 1 time in nominal.yaml (4.4 s); final depth error "
                        "allowed 1 m:")
    assert_aligned(lines[1:], "<>>>>>>>")
    cells = [re.split(r"\s{2,}", line.strip()) for line in lines[1:]]
    assert cells[1][1:5] == ["1/1", "100.0", "0-100.0", "0"]  # zero: "0", not "0.0"
    assert cells[2][6] == "1.23e+08"


# ------------------------------------------------------------------------------ figures


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    """A small dive (6 intervals) and a small intercept (40 nodes), as `supercav` writes them."""
    d = tmp_path_factory.mktemp("figures")
    # interpreted CasADi functions: compiling them would take longer than these small solves
    m = maneuver_file(d, "m.yaml", **{"grid.intervals": 6, "continuation.intervals": 10,
                                      "compiled_code.enabled": False})
    for args in (["dive", "--depth", "3", "-m", m, "-o", d / "dive.h5"],
                 ["track", "--angle", "10", "--nodes", "40", "--set",
                  "compiled_code.enabled=false", "-o", d / "track.h5"]):
        res = CliRunner().invoke(app, [str(a) for a in args] + ["-q"])
        assert res.exit_code == 0, res.output
    return d


def legend_handles(legend):
    return dict(zip([t.get_text() for t in legend.get_texts()], legend.legend_handles))


@pytest.mark.slow
def test_flown_figure_axes_start_near_the_tolerance_and_say_what_they_show(solved):
    data = read_result(solved / "dive.h5")
    fig = F.figure_flown([data])
    path_ax, *error_axes = fig.axes[:4]
    for ax, (key, unit) in zip(error_axes, (("position", "m"), ("attitude_deg", "deg"),
                                            ("rate", "rad/s"))):
        tol = data["verification"][f"tolerance_{key}"]
        assert ax.get_yscale() == "log"
        # no axis down to the 1e-12 of the exact zero at t = 0
        assert ax.get_ylim()[0] >= tol * 10.0 ** -(F.ERROR_DECADES + 1), key
        line = [ln for ln in ax.get_lines() if ln.get_gid() == f"{data['name']}:error_{key}"][0]
        assert line.get_xdata()[0] > 0 and np.min(line.get_ydata()) >= ax.get_ylim()[0]
        texts = legend_handles(ax.get_legend())
        assert list(texts) == [f"tolerance {tol:g} {unit}"], texts
        tol_line = [ln for ln in ax.get_lines() if ln.get_gid() == f"bound:{key}:max"][0]
        assert texts[f"tolerance {tol:g} {unit}"].get_linestyle() == tol_line.get_linestyle()
    handles = legend_handles(path_ax.get_legend())
    assert list(handles) == ["planned", "flown with the stored controls"]
    for label, kind in (("planned", "plan"), ("flown with the stored controls", "flown")):
        line = [ln for ln in path_ax.get_lines()
                if ln.get_gid() == f"{kind}:{data['name']}:path"][0]
        assert to_rgba(handles[label].get_color()) == to_rgba(line.get_color())
        assert handles[label].get_linestyle() == line.get_linestyle()


@pytest.mark.slow
def test_track_trajectory_states_its_aspect_and_has_a_depth_panel(solved):
    data = read_result(solved / "track.h5")
    fig = F.figure_trajectory([data])
    ax3 = [ax for ax in fig.axes if ax.name == "3d"][0]
    spans = [abs(hi - lo) for lo, hi in (ax3.get_xlim3d(), ax3.get_ylim3d(),
                                         ax3.get_zlim3d())]  # depth: inverted, hi < lo
    box = ax3.get_box_aspect()
    scale = box / np.array(spans)  # box length per metre along x, y, depth
    assert scale[0] == pytest.approx(scale[1], rel=1e-6)  # x and y to scale
    factor = scale[2] / scale[0]
    title = ax3.get_title()
    if factor == pytest.approx(1.0):
        assert "depth too" in title
    else:
        assert f"depth exaggerated {factor:.0f}x" in title, (factor, title)
    # the depth on its own axis against time, the data of the file
    name = data["name"]
    depth_ax, line = [(ax, ln) for ax in fig.axes for ln in ax.get_lines()
                      if ln.get_gid() == f"{name}:depth"][0]
    np.testing.assert_allclose(line.get_xdata(), data["time"])
    np.testing.assert_allclose(line.get_ydata(), -data["states"]["z"])
    assert depth_ax.name != "3d" and depth_ax.yaxis_inverted()
    assert "depth [m]" in depth_ax.get_ylabel() and depth_ax.get_xlabel() == "time [s]"
    # the plan view's legend: handles drawn as the lines they name
    plan_ax = [ax for ax in fig.axes if ax.get_legend() is not None][0]
    handles = legend_handles(plan_ax.get_legend())
    lines = {ln.get_gid(): ln for ln in plan_ax.get_lines()}
    for label, gid in (("vehicle", f"{name}:plan"), ("target path", f"target:{name}")):
        assert to_rgba(handles[label].get_color()) == to_rgba(lines[gid].get_color()), label
        assert handles[label].get_linestyle() == lines[gid].get_linestyle(), label


def figure_texts(fig):
    """Every text a reader sees in a figure: titles, axis labels, legends, annotations."""
    texts = [fig.get_suptitle()] + [leg_text.get_text() for leg in fig.legends
                                    for leg_text in leg.get_texts()]
    for ax in fig.axes:
        texts += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        texts += [ax.get_zlabel()] if ax.name == "3d" else []
        texts += [t.get_text() for t in ax.texts]
        if ax.get_legend() is not None:
            texts += [t.get_text() for t in ax.get_legend().get_texts()]
    return [t for t in texts if t]


@pytest.mark.slow
def test_a_control_has_one_spelling_in_every_figure(solved, tmp_path):
    data = read_result(solved / "track.h5")
    names = [n for n in data["controls"] if "_" in n] + [
        n.replace("immersion_", "") for n in data["outputs"] if n.startswith("immersion_")]
    assert "rudder_2" in names and "fin_1" in names
    figs = dict(F.figures_for(data))
    res = CliRunner().invoke(app, ["fly", str(solved / "track.h5"), "--runs", "1",
                                   "--controller", "open-loop", "-o", str(tmp_path / "f.h5"),
                                   "-q"])
    assert res.exit_code == 0, res.output
    figs.update({f"fly-{k}": f for k, f in fly_figures(read_result(tmp_path / "f.h5")).items()})
    shown = {k: " | ".join(figure_texts(f)) for k, f in figs.items()}
    for fig_name, text in shown.items():
        for name in names:
            assert name not in text, (fig_name, name, text)
    assert "rudder 2" in shown["controls"] and "rudder 2" in shown["fly-controls"]
    assert "fin 1" in shown["immersions"]


@pytest.mark.slow
def test_plot_of_altered_controls_warns_in_verify_s_words(solved, tmp_path, monkeypatch):
    path = tmp_path / "altered.h5"
    shutil.copy(solved / "dive.h5", path)
    with h5py.File(path, "a") as h5:  # half the thrust after the file was written
        h5["controls/thrust"][...] = 0.5 * h5["controls/thrust"][()]
    runner = CliRunner()
    verify = runner.invoke(app, ["verify", str(path)])
    assert verify.exit_code == cli.EXIT_NOT_VERIFIED, verify.output
    verdict = [ln for ln in verify.stdout.splitlines() if ln.startswith("NOT VERIFIED: ")]
    assert len(verdict) == 1
    drawn = {}

    def spy(cases):  # what the flown figure is given
        drawn.update(x=cases[0]["flown"]["x"], verified=cases[0]["verification"]["verified"])
        return F.figure_flown(cases)

    monkeypatch.setitem(F.MANEUVER_FIGURES, "flown", spy)
    res = runner.invoke(app, ["plot", str(path), "-o", str(tmp_path / "figs"), "-q"])
    assert res.exit_code == cli.EXIT_NOT_VERIFIED, res.output
    assert res.stderr.splitlines() == [f"supercav: warning: {path}: {verdict[0]}"]
    assert "Traceback" not in res.output
    assert len(list((tmp_path / "figs").glob("altered-*.png"))) == 7
    # the flown figure draws this flight of the altered controls, not the stored one
    with h5py.File(path, "r") as h5:
        stored_flight, planned = h5["verification/states/x"][()], h5["states/x"][()]
    assert np.max(np.abs(stored_flight - planned)) < 0.05  # written with the good controls
    assert np.max(np.abs(drawn["x"] - planned)) > 0.05 and drawn["verified"] is False
