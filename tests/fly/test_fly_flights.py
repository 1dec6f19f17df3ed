"""Flights of a small stored dive through `supercav fly`'s library and its command line:
the nominal world reproduces the plan's own flight check, a known current moves the open-loop
flight by exactly what the hand derivation says (and the LQR tracker cuts the miss), the runs
do not depend on the number of workers, bad scenarios are refused in one line."""

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from supercav_cli.cli import app
from supercav_cli.config.loader import load_scenario
from supercav_cli.config.scenario import Scenario
from supercav_cli.fly.study import Study, load_plan
from supercav_cli.model.states import STATE
from supercav_cli.results import verify_file
from supercav_cli.solve.verify import compare


Z = STATE.index("z")
VEL, POS, ATT = STATE.slices("velocity", "position", "attitude")


def scenario(**sections):
    base = load_scenario("nominal.yaml")[0].model_dump()
    for key, value in sections.items():
        if isinstance(value, dict):
            base[key].update(value)
        else:
            base[key] = value
    return Scenario.model_validate(base)


def at_nodes(run, plan):
    """The flown states at the plan's mesh nodes (breakpoints of every flight)."""
    t = plan.trajectory.nodes * plan.t_final
    idx = [int(np.argmin(np.abs(run.time - x))) for x in t]
    assert np.allclose(run.time[idx], t, atol=1e-9)
    return run.states[idx]


def test_nominal_world_reproduces_the_plans_flight_check(plan_file, plan):
    check = verify_file(plan_file)
    tol = plan.mcfg.verification.tolerances()
    r = Study(plan, scenario(), ["open-loop", "lqr"]).run(0, 0)
    # the flight is sampled at the breakpoints: mesh nodes, knots and controller samples; the
    # plan's interior collocation points are not among them, so compare at the nodes
    nodes = np.isin(np.round(plan.trajectory.time, 12),
                    np.round(plan.trajectory.nodes * plan.t_final, 12))
    plan_nodes = plan.trajectory.states[nodes]
    verified = compare(plan_nodes, check.states[nodes])
    for name in ("open-loop", "lqr"):
        flown = compare(plan_nodes, at_nodes(r[name], plan))
        assert r[name].success and r[name].finite
        for attr in ("max_position_error", "max_velocity_error", "max_rate_error",
                     "max_attitude_error_deg"):
            value, own = getattr(flown, attr), getattr(verified, attr)
            if name == "open-loop":  # the same flight, integrated in other pieces
                assert value == pytest.approx(own, rel=1e-3, abs=1e-7), (attr, value, own)
            else:  # the tracker may only make it better, and stays within the tolerances
                assert value <= max(own, 1e-7) * 1.5 + 1e-6, (attr, value, own)
        assert flown.max_position_error <= tol.position
    assert r["open-loop"].end_value == pytest.approx(check.end.value, abs=1e-6)
    assert r["open-loop"].saturation_time == 0.0  # the plan keeps its limits


def test_the_lead_makes_a_lagged_actuator_take_the_plan_s_positions(plan):
    """Hand derivation (fly/flight.py): a first-order lag driven by u + tau u' from u(0)
    follows u exactly, so with the lead the open-loop flight in a world with a 20 ms lag is
    the flight without one; without the lead the actuators run late by about tau u'."""
    t = plan.trajectory.control_time * plan.t_final
    u = plan.trajectory.controls
    late = 0.02 * np.max(np.abs(np.diff(u, axis=0)) / np.diff(t)[:, None], axis=0)
    still = Study(plan, scenario(), ["open-loop"]).run(0, 0)["open-loop"]
    runs = {lead: Study(plan, scenario(actuators={"time_constant": 0.02, "lead": lead}),
                        ["open-loop"]).run(0, 0)["open-loop"] for lead in (True, False)}
    lagging = np.max(np.abs(runs[False].applied - still.applied), axis=0)
    assert np.all(lagging[late > 0] > 0.5 * late[late > 0])  # the plain command runs late
    np.testing.assert_allclose(runs[True].applied, still.applied, rtol=0, atol=1e-6 * late.max())
    assert np.max(np.abs(runs[True].states - still.states)) < 1e-5
    assert np.max(np.abs(runs[False].states - still.states)) > 1e-3


def _delayed(**sections):
    base = scenario(**sections).model_dump()
    base["physics"]["cavity"] = "delayed"
    return Scenario.model_validate(base)


def test_the_delayed_truth_flight_is_verify_s_delayed_flight(plan):
    """Two integrations of the same delay-differential flight: the fly loop's, stepped piece
    by piece (fly/delayed.py), and verify's flight of a stored plan (solve/flight_memory.py),
    both with the quasi-steady plan's controls as stored in the delayed cavity of its vehicle.
    The delayed cavity moves the flight by centimetres, the two agree to 1e-6 m."""
    from dataclasses import replace

    from supercav_cli.model.vehicle import VehicleModel
    from supercav_cli.solve.flight_memory import MemorySimulator

    params = plan.model.params
    model = VehicleModel(replace(params, environment=replace(params.environment,
                                                             memory="delayed")))
    mem, traj = model.memory, plan.trajectory
    reference = MemorySimulator(mem.dynamics, mem.delays, mem.quantities,
                                traj.controls_at([0.0])[0]).fly(traj)
    run = Study(plan, _delayed(), ["open-loop"]).run(0, 0)["open-loop"]
    nodes = np.isin(np.round(traj.time, 12), np.round(traj.nodes * plan.t_final, 12))
    flown = at_nodes(run, plan)
    assert np.max(np.abs(flown - reference[nodes])) < 1e-6
    still = Study(plan, scenario(), ["open-loop"]).run(0, 0)["open-loop"]
    assert np.max(np.abs(still.states[-1, POS] - run.states[-1, POS])) > 0.01
    assert run.min_clearance != still.min_clearance  # judged with the delayed cavity


def test_in_a_steady_current_the_delayed_cavity_drifts_with_the_water(plan):
    """The hand derivation of the quasi-steady test below holds for the delayed cavity only
    if its sections move with the water: relative to the water the flight is the still-water
    one, so over ground every position moves by w t and the clearance is the same."""
    w = np.array([0.3 * np.cos(np.radians(30.0)), 0.3 * np.sin(np.radians(30.0)), 0.2])
    current = {"speed": 0.3, "direction_deg": 30.0, "vertical": 0.2}
    still = Study(plan, _delayed(), ["open-loop"]).run(0, 0)["open-loop"]
    moved = Study(plan, _delayed(current=current), ["open-loop"]).run(0, 0)["open-loop"]
    t = moved.time[:, None]
    assert np.allclose(moved.states[:, POS], still.states[:, POS] + w * t, atol=1e-6)
    assert np.allclose(moved.states[:, ATT], still.states[:, ATT], atol=1e-9)
    assert moved.min_clearance == pytest.approx(still.min_clearance, abs=1e-7)


@pytest.mark.parametrize("current", [{"vertical": 0.2}, {"speed": 0.3, "direction_deg": 30.0}])
def test_a_steady_current_moves_the_open_loop_flight_by_w_times_t(plan, current):
    """Hand derivation (fly/flight.py): relative to the water the flight is the still-water
    one, so over ground every position moves by w t: the final depth by -w_z T, the final
    horizontal position by (w_x, w_y) T."""
    still = Study(plan, scenario(), ["open-loop"]).run(0, 0)["open-loop"]
    moved = Study(plan, scenario(current=current), ["open-loop"]).run(0, 0)["open-loop"]
    speed, direction = current.get("speed", 0.0), np.radians(current.get("direction_deg", 0.0))
    w = np.array([speed * np.cos(direction), speed * np.sin(direction),
                  current.get("vertical", 0.0)])
    t = moved.time[:, None]
    assert np.allclose(moved.states[:, POS], still.states[:, POS] + w * t, atol=1e-6)
    # the attitude and the velocity over ground are the still-water ones (v_rel + R^T w)
    assert np.allclose(moved.states[:, ATT], still.states[:, ATT], atol=1e-9)
    assert moved.states[-1, Z] - still.states[-1, Z] == pytest.approx(
        w[2] * plan.t_final, abs=1e-6)
    if current.get("vertical"):
        tracked = Study(plan, scenario(current=current), ["lqr"]).run(0, 0)["lqr"]
        assert tracked.end_value < 0.75 * moved.end_value  # the tracker cuts the miss (by ~half)


@pytest.mark.parametrize("current", [{"speed": 0.3, "direction_deg": 30.0},
                                     {"speed": 1.0, "direction_deg": 90.0}])
def test_the_water_tracker_finds_a_steady_current_and_misses_less(plan_file, plan, tmp_path,
                                                                 current):
    """In a steady horizontal current (ideal actuators and sensors) lqr-water's filter ends
    within 5 mm/s of the true current, and the dive, tracked against the water, misses less
    than the LQR that fights the current's ground velocity. The command line writes the
    estimate per run."""
    speed, direction = current["speed"], np.radians(current["direction_deg"])
    w = np.array([speed * np.cos(direction), speed * np.sin(direction), 0.0])
    r = Study(plan, scenario(current=current), ["lqr", "lqr-water"]).run(0, 0)
    water = r["lqr-water"]
    estimate = [water.extra[f"current_estimate_{axis}"] for axis in "xyz"]
    assert np.allclose(estimate, w, atol=5e-3), estimate
    assert water.success and water.end_value < r["lqr"].end_value
    text = (f"current: {{speed: {speed}, direction_deg: {current['direction_deg']}}}\n"
            "integration: {method: rk4, step: 0.001}\n")
    (tmp_path / "s.yaml").write_text(text)
    res = CliRunner().invoke(app, ["fly", str(plan_file), "-s", str(tmp_path / "s.yaml"),
                                   "--controller", "lqr-water", "-o", str(tmp_path / "f.h5"),
                                   "-q"])
    assert res.exit_code == 0, res.output
    with h5py.File(tmp_path / "f.h5") as f:
        stored = [f[f"lqr-water/current_estimate_{axis}"][0] for axis in "xyz"]
        assert f["lqr-water/current_estimate_y"].attrs["units"] == "m/s"
    assert np.allclose(stored, w, atol=5e-3), stored


def test_the_success_rule_is_the_end_condition_at_its_boundary(plan):
    """A vertical current chosen to end the dive exactly 0.9 m off (the still-water flight's
    own final error e and w_z T add: |e - w_z T| = 0.9) passes a rule of 0.901 m and fails
    one of 0.899 m: the rule is the family's end condition on the truth-model flight."""
    still = Study(plan, scenario(), ["open-loop"]).run(0, 0)["open-loop"]
    signed = plan.y0[Z] - still.states[-1, Z] - plan.value  # the dive's signed depth error
    w = (signed - 0.9) / plan.t_final
    for limit, ok in ((0.901, True), (0.899, False)):
        r = Study(plan, scenario(current={"vertical": w}, success={"position": limit}),
                  ["open-loop"]).run(0, 0)["open-loop"]
        assert r.end_value == pytest.approx(0.9, abs=1e-5)
        assert r.success is ok, (limit, r.end_value)


def test_same_seed_same_runs_with_one_and_two_workers(plan_file, tmp_path):
    def fly(workers, name):
        res = CliRunner().invoke(app, ["fly", str(plan_file), "-s", "dispersed.yaml", "--runs",
                                       "3", "--seed", "7", "--workers", str(workers), "-o",
                                       str(tmp_path / name), "-q"])
        assert res.exit_code == 0, res.output
        return tmp_path / name

    one, two = fly(1, "one.h5"), fly(2, "two.h5")
    with h5py.File(one) as a, h5py.File(two) as b:
        for group in ("open-loop/states", "lqr/states", "parameters", "lqr"):
            for name, ds in a[group].items():
                if isinstance(ds, h5py.Dataset):
                    assert np.array_equal(ds[()], b[group][name][()], equal_nan=True), name
        assert a["lqr/success"].shape == (3,) and a["lqr/states/z"].shape[0] == 3
        assert a.attrs["kind"] == "fly"
        # the stored gains are the ones the tracker flew with (computed again here)
        from supercav_cli.fly.study import tracker_gains

        gains = tracker_gains(load_plan(plan_file), load_scenario("dispersed.yaml")[0])
        assert np.array_equal(a["lqr_gains/gains"][()], gains.gains)
        assert np.allclose(a["lqr_gains/sample"][()], gains.times)


@pytest.mark.parametrize("text,needles", [
    ("parameters:\n  mass_scale: {normal: 1.0, three_sigma: -0.1}\n",
     ["bad.yaml:2", "parameters.mass_scale.three_sigma"]),
    ("sensors:\n  rate_hz: 0.5\n", ["bad.yaml:2", "sensors.rate_hz"]),
    ("current:\n  speed: {uniform: [2.0, 1.0]}\n",
     ["bad.yaml:2", "current.speed.uniform: low 2 is above high 1"]),
    ("actuators:\n  lag: 0.1\n", ["bad.yaml:2", "lag"]),
    ("physics: {cavity: delayed, gas: inventory}\n",
     ["gas: inventory with the delayed cavity is not offered"]),
    ("physics: {cavity: remembered}\n", ["bad.yaml:1", "physics.cavity"]),
])
def test_bad_scenarios_are_refused_in_one_line(plan_file, tmp_path, text, needles):
    (tmp_path / "bad.yaml").write_text(text)
    res = CliRunner().invoke(app, ["fly", str(plan_file), "-s", str(tmp_path / "bad.yaml"),
                                   "-o", str(tmp_path / "out.h5")])
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("supercav: error: "), res.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert not (tmp_path / "out.h5").exists()


def test_fly_refuses_a_trim_file_and_an_existing_output(plan_file, tmp_path):
    res = CliRunner().invoke(app, ["trim", "-o", str(tmp_path / "t.h5"), "-q"])
    assert res.exit_code == 0
    res = CliRunner().invoke(app, ["fly", str(tmp_path / "t.h5"), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 2 and "a trim file" in res.stderr, res.stderr
    (tmp_path / "o.h5").write_text("keep")
    res = CliRunner().invoke(app, ["fly", str(plan_file), "-o", str(tmp_path / "o.h5")])
    assert res.exit_code == 4 and "file exists" in res.stderr, res.stderr
    assert (tmp_path / "o.h5").read_text() == "keep"
    res = CliRunner().invoke(app, ["fly", str(plan_file), "--controller", "pid", "-o",
                                   str(tmp_path / "p.h5")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert res.stderr.strip().splitlines() == [
        "supercav: error: --controller: unknown controller 'pid' (allowed: open-loop, lqr, "
        "lqr-water, replan)"]


@pytest.mark.parametrize("lead,position,end", [(False, 1e-4, 5e-5), (True, 3e-4, 1e-4)])
def test_runge_kutta_truth_flight_agrees_with_cvodes(plan, lead, position, end):
    """The two integrations of one dispersed world (lag, noise, current, drawn parameters)
    give the same flight: Runge-Kutta's 1 ms substeps against CVODES at 1e-10. With the
    lead, the lag's rate is the plan's, and this plan rides its rate limits: the rate clip's
    kink is crossed all along the ramps, where RK4 is less accurate (measured: 1.3e-4 m; 5e-8 m
    without the clip, 4.5e-6 m with 0.5 ms substeps; the success rules are 0.05 m and up)."""
    dispersed = load_scenario("dispersed.yaml")[0].model_dump()
    dispersed["actuators"]["lead"] = lead
    out = {}
    for integration in ({"method": "rk4", "step": 1e-3},
                        {"method": "cvodes", "tolerance": 1e-10}):
        sc = Scenario.model_validate({**dispersed, "integration": integration})
        out[integration["method"]] = Study(plan, sc, ["lqr"]).run(3, 1)["lqr"]
    rk, cv = out["rk4"], out["cvodes"]
    assert np.abs(rk.states[:, POS] - cv.states[:, POS]).max() < position  # m
    assert rk.end_value == pytest.approx(cv.end_value, abs=end)  # m
    assert rk.min_clearance == pytest.approx(cv.min_clearance, abs=1e-5)


def test_replan_never_applies_a_plan_before_its_solve_time(plan):
    """Every re-plan is used only from a sample at or after its request time plus its
    measured solve time and the stated latency (whichever is longer); in the nominal world
    the re-planned flight still meets the end condition."""
    sc = scenario(replan={"rate_hz": 3.0, "intervals": 6, "latency": 0.25, "max_iter": 40,
                          "stop_before_end": 0.2})
    r = Study(plan, sc, ["replan"]).run(0, 0)["replan"]
    log = r.extra["replan_log"]
    assert log, "no re-plan was requested"
    applied = [e for e in log if np.isfinite(e["applied"])]
    for e in log:
        assert e["ready"] >= e["requested"] + max(e["solve_time"], 0.25) - 1e-12
        if np.isfinite(e["applied"]):
            assert e["applied"] >= e["ready"] - 1e-12, e
            assert e["outcome"] == "ok"
        if e["outcome"] != "ok":
            assert not np.isfinite(e["applied"])  # a failed or late solve is never used
    assert r.extra["replans_applied"] == len(applied) >= 1, log
    assert r.success, r.end_value


def test_a_resumed_study_keeps_its_finished_runs(plan_file, tmp_path, monkeypatch):
    import supercav_cli.fly.study as study

    args = ["fly", str(plan_file), "-s", "dispersed.yaml", "--runs", "4", "--seed", "3", "-q"]
    res = CliRunner().invoke(app, args + ["-o", str(tmp_path / "whole.h5")])
    assert res.exit_code == 0, res.output
    real, flown = study.fly_runs, []

    def interrupted_after_two(plan_path, scenario_yaml, controllers, seed, runs):
        if len(flown) == 2:
            raise KeyboardInterrupt
        flown.extend(runs)
        return real(plan_path, scenario_yaml, controllers, seed, runs)

    monkeypatch.setattr(study, "fly_runs", interrupted_after_two)
    out = tmp_path / "resumed.h5"
    res = CliRunner().invoke(app, args + ["-o", str(out)])
    assert res.exit_code == 130 and not out.exists(), res.output
    assert sorted(p.name for p in (tmp_path / "resumed.h5.parts").iterdir()) == [
        "manifest.json", "run_000000.pkl", "run_000001.pkl"]
    # another seed is another study: refused, the parts stay
    res = CliRunner().invoke(app, args[:-2] + ["9", "-o", str(out), "--resume"])
    assert res.exit_code == 2 and "seed" in res.stderr, res.output
    monkeypatch.setattr(study, "fly_runs", lambda *a: (flown.extend(a[-1]), real(*a))[1])
    flown.clear()
    res = CliRunner().invoke(app, args + ["-o", str(out), "--resume"])
    assert res.exit_code == 0, res.output
    assert sorted(flown) == [2, 3]  # only the runs that were missing
    assert not (tmp_path / "resumed.h5.parts").exists()
    with h5py.File(tmp_path / "whole.h5") as a, h5py.File(out) as b:
        for group in ("lqr/states", "open-loop/states", "parameters"):
            for name, ds in a[group].items():
                if isinstance(ds, h5py.Dataset):
                    assert np.array_equal(ds[()], b[group][name][()]), (group, name)


def test_plot_of_a_fly_file_draws_the_runs_the_misses_and_the_commands(plan_file, tmp_path):
    from supercav_cli.plot.fly_figures import fly_figures
    from supercav_cli.results.plot_data import read_result

    out = tmp_path / "f.h5"
    res = CliRunner().invoke(app, ["fly", str(plan_file), "-s", "dispersed.yaml", "--runs", "3",
                                   "-o", str(out), "-q"])
    assert res.exit_code == 0, res.output
    data = read_result(out)
    figs = fly_figures(data)
    lines = {ln.get_gid(): ln for ax in figs["fan"].axes for ln in ax.lines}
    with h5py.File(out) as h5:
        for c in ("open-loop", "lqr"):
            for k in range(3):  # every run drawn, depth down (a dive)
                ln = lines[f"{c}:run:{k}"]
                assert np.allclose(ln.get_xdata(), h5[f"{c}/states/x"][k])
                assert np.allclose(ln.get_ydata(), -h5[f"{c}/states/z"][k])
            ecdf = next(ln for ax in figs["miss"].axes for ln in ax.lines
                        if ln.get_gid() == f"{c}:ecdf")
            assert np.allclose(np.sort(ecdf.get_xdata()), np.sort(h5[f"{c}/end_value"][()]))
            assert ecdf.get_ydata().max() == pytest.approx(1.0)
        assert np.allclose(lines["plan"].get_ydata(), -h5["plan/states/z"][()])
    bounds = {ln.get_gid() for ax in figs["controls"].axes for ln in ax.lines}
    assert {"bound:thrust:max", "bound:elevator:min"} <= bounds
    res = CliRunner().invoke(app, ["plot", str(out), "-o", str(tmp_path / "figs")])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "f-controls.png", "f-fan.png", "f-miss.png"]


def test_a_fixed_sigma_plan_flown_where_sigma_follows_depth(plan):
    """physics.sigma: ambient. Hand derivation: with the cavity pressure fixed so that the
    trim flies at sigma_0, sigma = sigma_0 + rho g (depth - depth_0) / (rho V^2 / 2), so the
    3 m dive ends at sigma_0 + 2 g 3 / V^2 (V: the cavitator's speed, ~ the trim's 85 m/s:
    +0.0081, past the band's 0.025)."""
    sc = scenario(physics={"sigma": "ambient"})
    study = Study(plan, sc, ["open-loop"])
    r = study.run(0, 0)["open-loop"]
    truth = study.truth(r.parameters).model
    assert truth.cavitation is not None and plan.model.cavitation is None
    y_end, u_end = plan.trajectory.states[-1], plan.trajectory.controls[-1]
    sigma = float(truth.sigma_function(y_end, u_end))
    speed = float(np.linalg.norm(y_end[VEL]))  # level trim at the end: ~ the cavitator's
    sigma_0 = plan.model.sigma
    expected = sigma_0 + 2 * 9.81 * (plan.y0[Z] - y_end[Z]) / speed**2
    assert sigma == pytest.approx(expected, rel=2e-3)
    assert sigma > truth.cavitation.sigma_max and r.sigma_out_of_band_time > 0
    still = Study(plan, scenario(), ["open-loop"]).run(0, 0)["open-loop"]
    assert still.sigma_out_of_band_time == 0.0
    assert abs(r.end_value - still.end_value) > 1e-3  # the larger sigma changes the flight
