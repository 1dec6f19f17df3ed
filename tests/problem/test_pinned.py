"""The shipped families against their pinned optima (tests/reference/shipped_results.json,
regenerated only by scripts/pin_results.py), every case checked from its file, and the
paper's qualitative claims (Fig. 8, 11, 17) asserted on the same data.

One `supercav report --workers 1 --no-figures` run of the shipped sweeps feeds every test
here (the suite's longest fixture; tests/cli/test_plot.py checks the report's figures), its
fly section on a budget of FLY_RUNS runs per plan.
"""

import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from helpers.pinned import known_optima, matches
from supercav_cli import results
from supercav_cli.cli import app
from supercav_cli.config.loader import maneuver_config_from_yaml, model_config_from_yaml
from supercav_cli.config.physics import build_model
from supercav_cli.results.plot_data import read_result
from supercav_cli.solve.verify import fly

# the report behind every test here can take longer than the suite's 900 s per-test guard on
# a busy 2-core machine: a longer guard (no wall time is asserted, a hang still fails)
pytestmark = [pytest.mark.slow, pytest.mark.timeout(2700)]
REFERENCE = json.loads((Path(__file__).parents[1] / "reference" /
                        "shipped_results.json").read_text())
SWEEPS = tuple(REFERENCE["sweeps"])
FLY_RUNS = 2  # the report's fly section, on a budget (the shipped default: 20)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("pinned") / "report"
    res = CliRunner().invoke(app, ["report", "-o", str(out), "--workers", "1", "-q",
                                   "--fly-runs", str(FLY_RUNS), "--no-figures"])
    assert res.exit_code == 0, res.output
    assert not (out / "figures").exists()
    return out, {stem: read_result(out / f"{stem}.h5") for stem in SWEEPS}


def _cases(data, stem):
    return {c["name"]: c for c in data[stem]["cases"]}


@pytest.mark.parametrize("stem", SWEEPS)
def test_optima_are_the_pinned_ones(report, stem):
    _, data = report
    tol = REFERENCE["tolerance"]
    cases = _cases(data, stem)
    assert set(cases) == set(REFERENCE["sweeps"][stem])
    for name, ref in REFERENCE["sweeps"][stem].items():
        c = cases[name]
        assert c["value"] == ref["value"]
        t, obj = c["solver"]["final_time"], c["solver"]["objective"]
        # the pinned optimum, or another local optimum this case was seen to reach on another
        # processor (recorded by scripts/pin_results.py --alternatives, which says why)
        assert matches(t, obj, ref, tol), \
            (f"{stem} {name} ({ref['value']:g}): T = {t:.6f} s, objective {obj:.6f}; pinned "
             + ", ".join(f"{k['duration_s']:.6f} s / {k['objective']:.6f}"
                         for k in known_optima(ref)))


@pytest.mark.parametrize("stem", SWEEPS)
def test_every_case_flies_and_meets_its_constraints(report, stem):
    """From the file alone: verified, the flight re-done by `verify`'s code path, rate bounds
    from the stored controls, no contact, the end condition."""
    out, data = report
    with h5py.File(out / f"{stem}.h5", "r") as h5:
        cfg = model_config_from_yaml(h5.attrs["config"], "pinned")
        mcfg = maneuver_config_from_yaml(h5[data[stem]["cases"][0]["name"]]
                                         .attrs["maneuver_config"], "pinned")
    # contact is checked against the cavity the plan was solved with (the delayed one with
    # the 1 mm by which the NLP's section differs from the exact one, model/memory.py)
    delayed = cfg.environment.cavitation.memory == "delayed"
    h_p, slack = ("h_p_delayed", 1e-3) if delayed else ("h_p", 1e-7)
    for c in data[stem]["cases"]:
        where = f"{stem} {c['name']} ({c['value']:g})"
        v = c["verification"]
        assert c["converged"] and v["verified"], f"{where}: {v.get('failures')}"
        for key, limit in (("max_position_error", "tolerance_position"),
                           ("max_attitude_error_deg", "tolerance_attitude_deg"),
                           ("max_velocity_error", "tolerance_velocity"),
                           ("max_rate_error", "tolerance_rate")):
            assert v[key] <= v[limit], f"{where}: {key} {v[key]:.3g} > {v[limit]:g}"
        t, u = np.asarray(c["control_time"]), c["controls"]
        for name, bound in c["rates"].items():
            if name in c["fixed"]:
                continue
            rates = np.abs(np.diff(u[name]) / np.diff(t))  # linear controls: exact rates
            assert rates.max() <= bound * (1 + 1e-6), f"{where}: {name} rate {rates.max():g}"
        if mcfg.no_contact.enabled:
            assert c["outputs"][h_p].max() <= -mcfg.no_contact.margin + slack, \
                f"{where}: contact margin"
        assert c["verification"]["end_condition_ok"], where
    # the stored flight of one case is what flying the stored controls gives
    case = data[stem]["cases"][-1]
    with h5py.File(out / f"{stem}.h5", "r") as h5:
        g = h5[case["name"]]
        model = build_model(model_config_from_yaml(h5.attrs["config"], "pinned"))
        traj = results.read_trajectory(g, model)
    flown = fly(traj, results.simulator_for(model, traj))
    stored = np.column_stack([case["flown"][n] for n in model.state_names])
    # Not bitwise: the file's normalized times (stored time / T) differ from the solver's by
    # an ulp, and CVODES' adaptive steps (tol 1e-9, on positions of ~900 m) turn that into
    # differences at its tolerance: moving the control times of the ventilated intercept by
    # one ulp moves its flight by 2.9e-7 m (measured); the stored and re-done flights of the
    # shipped files differ by up to 1.2e-7 m
    np.testing.assert_allclose(flown, stored, rtol=1e-7, atol=1e-6)


def test_free_thrust_dives_are_faster_fig8(report):
    _, data = report
    free = {c["value"]: c["solver"]["final_time"] for c in data["dives"]["cases"]}
    fixed = {c["value"]: c["solver"]["final_time"] for c in data["dives-fixed-thrust"]["cases"]}
    assert free.keys() == fixed.keys()
    assert all(free[d] < fixed[d] for d in free), (free, fixed)


def test_larger_alpha_gives_a_longer_dive_fig11(report):
    _, data = report
    cases = sorted(data["dive-alpha"]["cases"], key=lambda c: c["value"])
    durations = [c["solver"]["final_time"] for c in cases]
    distance = [c["states"]["x"][-1] for c in cases]
    assert np.all(np.diff(durations) > 0) and np.all(np.diff(distance) > 0)


def test_intercept_duration_rises_with_the_angle_fig17(report):
    _, data = report
    cases = sorted(data["tracking"]["cases"], key=lambda c: c["value"])
    durations = [c["solver"]["final_time"] for c in cases]
    assert np.all(np.diff(durations) > 0), durations
    for c in cases:  # and every flown intercept ends inside the sphere, near its plan
        a = math.radians(c["value"])
        end = (1000.0 + 12.0 * c["time"][-1]) * np.array([math.cos(a), -math.sin(a), 0.0])
        flown = np.array([c["flown"][n][-1] for n in ("x", "y", "z")])
        planned = np.array([c["states"][n][-1] for n in ("x", "y", "z")])
        assert np.linalg.norm(flown - end) <= 2.0
        assert np.linalg.norm(flown - planned) <= 0.5


def test_report_says_the_plans_fly(report):
    out, _ = report
    text = (out / "report.md").read_text()
    rows = [ln for ln in text.splitlines() if "the plans fly" in ln and ln.startswith("| ")]
    assert len(rows) == 5 and all("| agrees |" in r for r in rows), rows


def test_the_report_flies_the_paper_s_dive_turn_and_intercept(report):
    """The fly section (issue 27): the shipped 50 m dive, 90 deg turn and 90 deg intercept,
    as shipped and planned with the actuator margin, each flown open loop and with the LQR
    in the shipped dispersed scenario; every run's result in the fly file, the table's
    success counts from them."""
    out, data = report
    section = (out / "report.md").read_text().split(
        "## Beyond the paper: the plans flown in `dispersed.yaml`")[1].split("\n## ")[0]
    for stem, value, label in (("dives", 50.0, "dive 50 m"), ("turns", 90.0, "turn 90 deg"),
                               ("tracking", 90.0, "track 90 deg")):
        case = [c for c in data[stem]["cases"] if c["value"] == value][0]
        for planned, end in (("as shipped", ""), ("with margin", "-margin")):
            with h5py.File(out / "fly" / f"{stem}-{case['name']}{end}-fly.h5", "r") as h5:
                for controller in ("open-loop", "lqr"):
                    ok = h5[controller]["success"][()]
                    assert ok.shape == (FLY_RUNS,)
                    row = [ln for ln in section.splitlines()
                           if ln.startswith(f"| {label} | {planned} |")
                           and f"| {controller} |" in ln]
                    assert len(row) == 1 and f"| {int(ok.sum())} / {FLY_RUNS} |" in row[0], row


def test_the_cavity_physics_variants_beside_the_paper(report):
    """The report's 'Beyond the paper' table (issue 14): each variant beside the paper's case
    of the same value, and the physics each one adds, read back from the files."""
    out, data = report
    text = (out / "report.md").read_text()
    section = text.split("## Beyond the paper: cavity physics")[1].split("\n## ")[0]
    rows = [ln.split(" | ") for ln in section.splitlines() if ln.startswith("| ")][2:]
    variants = {r[0][2:] for r in rows}
    assert variants == {"delayed-dives", "ventilated-dives", "ventilated-turns",
                        "ventilated-tracking", "planing-dives"}
    assert sum(r[2] == "paper" for r in rows) == 5  # every variant has its paper case
    assert all(r[4] == "yes" for r in rows), rows  # and every plan in the table flies

    def summary(stem):
        (c,) = data[stem]["cases"]
        return c["summary"]

    vent = summary("ventilated-dives")
    assert vent["peak_ventilation_m3_s"] > 0.4175  # more gas than the trim's to go deeper
    assert 0.01 - 1e-6 <= vent["sigma_range"][0] <= vent["sigma_range"][1] <= 0.025 + 1e-6
    plane = summary("planing-dives")
    assert plane["contact"] and plane["peak_planing_force_N"] > 100.0
    paper50 = [c for c in data["dives"]["cases"] if c["value"] == 50.0][0]["summary"]
    # the maneuvers' final times T (the optimum of the plan)
    t_plane, t_vent, t_paper = (s["duration_s"] for s in (plane, vent, paper50))
    assert t_plane < t_vent + 1.0
    assert t_plane < t_paper  # planing lets the dive cut corners
    delayed = summary("delayed-dives")
    assert delayed["min_transom_clearance_delayed_m"] == pytest.approx(0.01, abs=1e-3)
    assert not delayed["contact"]
