"""Robustness (issue 7): failure diagnostics in plain words, NaN/Inf located, failed runs never
touch a good file, every output obeys --overwrite, rerun from the stored configs.

Deliberately failing problems: a 3-iteration IPOPT budget (maneuver file `solver.max_iter`), a
50 m dive in at most 0.3 s, and dynamics that give NaN below 2 m (monkeypatched: the kind of
failure a model extension with a square root of a negative number produces).
"""

import json

import casadi as ca
import h5py
import numpy as np
import pytest
import yaml

from supercav_cli import api
from supercav_cli.model.states import STATE
from supercav_cli.solve import diagnostics

from helpers.cli import digest, maneuver_file, run_cli


def one_error_line(stderr):
    lines = [line for line in stderr.strip().splitlines() if line.startswith("supercav:")]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


@pytest.fixture(scope="module")
def setup(model_config, model, trim85):
    return model_config, model, trim85


def failed(setup, model=None, **over):
    """The run's ManeuverNotConverged. These problems are solved once each: without compiled
    block code (its one-off C compile would take ~12 s per new problem, measured)."""
    cfg, base_model, tr = setup
    over = {"compiled_code.enabled": False, **over}
    mcfg, src = api.load_maneuver("dive", None, {k: (v, k) for k, v in over.items()})
    with pytest.raises(api.ManeuverNotConverged) as info:
        api.run_maneuver(cfg, model or base_model, mcfg, src, trim_result=tr)
    return info.value


# ----------------------------------------------------------------------------- diagnostics
@pytest.mark.slow  # solves through the CLI, several times
def test_max_iter_cli_reports_violations_and_keeps_good_file(tmp_path):
    # no compiled block code: its one-off compile of these new problems would dominate
    plain = maneuver_file(tmp_path, "plain.yaml", **{"compiled_code.enabled": False})
    good = run_cli(["dive", "--depth", 3, "--nodes", 20, "-m", plain, "-o", "d.h5", "-q"],
                   tmp_path)
    assert good.returncode == 0, good.stderr
    before = digest(tmp_path / "d.h5")
    bad = maneuver_file(tmp_path, "m3.yaml", **{"solver.max_iter": 3,
                                                "compiled_code.enabled": False})
    args = ["dive", "--depth", 3, "--nodes", 20, "-m", bad, "--json"]
    res = run_cli(args + ["-o", "d.h5", "--overwrite"], tmp_path)
    assert res.returncode == 3
    line = one_error_line(res.stderr)
    assert "Maximum_Iterations_Exceeded" in line and "dynamics defect" in line
    assert "d.not-converged.h5" in line
    report = json.loads(res.stdout)
    assert not report["converged"] and 1 <= len(report["diagnostics"]) <= 3
    assert report["diagnostics"][0].startswith("dynamics defect")
    assert digest(tmp_path / "d.h5") == before  # the good file is untouched
    with h5py.File(tmp_path / "d.not-converged.h5") as h5:
        assert not h5.attrs["converged"]
        stored = h5["solver"].attrs["diagnostics"].splitlines()
        assert stored[:len(report["diagnostics"])] == report["diagnostics"]
    # without --overwrite a failure must not replace an earlier .not-converged.h5 file:
    # refused at once (exit 4, one line), nothing changed
    res = run_cli(args + ["-o", "e.h5"], tmp_path)
    assert res.returncode == 3 and (tmp_path / "e.not-converged.h5").exists()
    first = digest(tmp_path / "e.not-converged.h5")
    again = run_cli(args + ["-o", "e.h5"], tmp_path)
    assert again.returncode == 4
    assert "e.not-converged.h5" in one_error_line(again.stderr)
    assert digest(tmp_path / "e.not-converged.h5") == first
    assert not (tmp_path / "e.h5").exists()
    assert digest(tmp_path / "d.h5") == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "d.h5", "d.not-converged.h5", "e.not-converged.h5", "m3.yaml", "plain.yaml"]


def test_unreachable_dive_names_the_final_time_bound(setup):
    exc = failed(setup, **{"grid.intervals": 20, "continuation.intervals": 20,
                           "dive.depth": 50.0, "final_time.max": 0.3, "final_time.guess": 0.3,
                           "solver.max_iter": 150, "continuation.min_step": 5.0})
    lines = exc.diagnostics
    assert any(line.startswith("final time at its upper bound 0.3 s") for line in lines[:3]), \
        lines
    assert any("dynamics defect" in line for line in lines)
    assert any("terminal depth is off by" in line for line in lines), lines
    assert exc.run.extra["diagnostics"] == lines


def test_the_cpu_time_budget_ends_a_solve_and_is_named(setup):
    """solver.max_cpu_time is IPOPT's budget in CPU seconds of the process (all threads); a
    solve that uses it up is not converged, says so in the status and names the field."""
    exc = failed(setup, **{"grid.intervals": 20, "continuation.intervals": 20,
                           "dive.depth": 5.0, "solver.max_cpu_time": 1e-6})
    assert exc.run.stages[0].status == "Maximum_CpuTime_Exceeded", exc.run.stages
    assert not exc.run.converged
    assert any("CPU-time limit (solver.max_cpu_time)" in line for line in exc.diagnostics), \
        exc.diagnostics


def test_nan_in_dynamics_is_located(setup):
    cfg, model, tr = setup

    class Broken:  # the real model, with w' = NaN once the vehicle is below 2 m
        def __getattr__(self, name):
            return getattr(model, name)

    y, u = ca.MX.sym("y", model.n_states), ca.MX.sym("u", model.n_controls)
    f = model.dynamics(y, u)
    w, z = STATE.indices("w", "z")
    broken = ca.vertcat(f[:w], f[w] + 1e-12 * ca.sqrt(2.0 + y[z]), f[w + 1:])
    fake = Broken()
    fake.__dict__["dynamics"] = ca.Function("dynamics", [y, u], [broken])
    exc = failed(setup, model=fake, **{"grid.intervals": 20, "continuation.intervals": 20,
                                       "dive.depth": 5.0, "continuation.min_step": 1.0})
    first = exc.diagnostics[0]
    assert first.startswith("the dynamics give NaN for the derivative of w (w')"), first
    assert "interval" in first and "t = " in first
    assert not exc.run.converged


def test_nonfinite_iterate_is_named(setup):
    cfg, model, tr = setup
    from supercav_cli.problem import maneuvers
    from supercav_cli.solve.mesh import Mesh
    from supercav_cli.solve.transcription import TranscribedProblem

    mcfg, src = api.load_maneuver("dive", None, {"grid.intervals": (4, "x")})
    man = api.build_maneuver(model, tr, mcfg, src)
    tp = TranscribedProblem(man.ocp, Mesh.uniform(4), "midpoint")
    t, y, u = tp.guess_from(maneuvers.trim_guess(model, tr, tp.nodes, 1.0))
    x = tp.pack(t, y.T, u.T)
    x[1 + 2 * 13 + 2] = np.inf  # w at node 2
    lines = diagnostics.diagnose(tp, x, np.zeros(0), tp.bounds())
    assert lines == ["the solver returned Inf for state w at t = 0.5 s (node 2)"]
    # and a finite point: no NaN lines, a plain defect report in physical units
    x[1 + 2 * 13 + 2] = y[2, 2] / 10.0  # back to trim
    x[1 + 2 * 13 + 8] += 1.0 / 100.0  # z at node 2 one metre off (scale 100 m)
    lines = diagnostics.diagnose(tp, x, np.zeros(0), tp.bounds())
    assert lines[:2] == ["terminal depth off by 50 m",  # the guess ends at the start depth
                         "dynamics defect 1 m in z at t = 0.375 s (the dynamics are not met on "
                         "50% of the intervals)"], lines


def test_a_failed_delayed_cavity_iterate_is_diagnosed(delayed_model, trim85):
    """With the delayed cavity the decision vector ends with the memory unknowns: the report
    of a failed iterate reads the controls before them (it crashed on the 10 deg delayed
    intercept: 'cannot reshape array of size 4719'), and names the bounds it sits on."""
    from supercav_cli.problem import maneuvers
    from supercav_cli.solve.mesh import Mesh
    from supercav_cli.solve.transcription import TranscribedProblem

    mcfg, src = api.load_maneuver("dive")
    man = api.build_maneuver(delayed_model, trim85, mcfg, src)
    tp = TranscribedProblem(man.ocp, Mesh.uniform(4, 3), "radau", "linear")
    assert tp.layout.n_links > 0
    t, y, u = tp.guess_from(maneuvers.trim_guess(delayed_model, trim85, tp.nodes, 2.0))
    x = tp.pack(t, y.T, u.T)
    thrust = tp.layout.control_start + np.arange(1, tp.layout.n_values) * tp.layout.nu
    x[thrust] = tp.bounds()[1][thrust]  # the thrust at its upper bound after the start
    lines = diagnostics.diagnose(tp, x, np.zeros(0), tp.bounds())
    assert any(line.startswith("terminal depth off by 50 m") for line in lines), lines
    assert "thrust at its upper bound 3.3e+04 N on 100% of the grid" in lines, lines


# ----------------------------------------------------------------------------- --overwrite
def test_trim_and_rerun_obey_overwrite(tmp_path):
    res = run_cli(["trim", "-o", "t.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    res = run_cli(["rerun", "t.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    before = digest(tmp_path / "t.rerun.h5")
    res = run_cli(["rerun", "t.h5", "-q"], tmp_path)
    assert res.returncode == 4 and "t.rerun.h5" in one_error_line(res.stderr)
    assert digest(tmp_path / "t.rerun.h5") == before
    with h5py.File(tmp_path / "t.h5") as a, h5py.File(tmp_path / "t.rerun.h5") as b:
        assert b.attrs["kind"] == "trim" and b.attrs["converged"]
        assert b.attrs["config"] == a.attrs["config"]
        assert b.attrs["rerun_of_command_line"] == a.attrs["command_line"]
        for name in a["states"]:
            np.testing.assert_allclose(b["states"][name][()], a["states"][name][()],
                                       rtol=0, atol=1e-9)
    res = run_cli(["rerun", "missing.h5"], tmp_path)
    assert res.returncode == 2 and "missing.h5" in one_error_line(res.stderr)


# ----------------------------------------------------------------------------- rerun
@pytest.mark.slow  # solves through the CLI, several times
def test_rerun_reproduces_a_dive_from_stored_configs(tmp_path):
    sub = tmp_path / "elsewhere"
    sub.mkdir()
    # 20 continuation intervals as on the grid: with the file's 80 the step took 659
    # iterations (17 s) instead of 42
    m = maneuver_file(sub, "mine.yaml", **{"cost.rate_weight": 0.02,
                                           "continuation.intervals": 20,
                                           "compiled_code.enabled": False})
    res = run_cli(["dive", "--depth", 4, "--nodes", 20, "-m", m, "-o", "d.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    m.unlink()  # the maneuver file named on the command line is gone: the stored one counts
    sub.rmdir()
    res = run_cli(["rerun", "d.h5", "-o", "again.h5", "--json", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["converged"]
    with h5py.File(tmp_path / "d.h5") as a, h5py.File(tmp_path / "again.h5") as b:
        assert b.attrs["maneuver_config"] == a.attrs["maneuver_config"]
        assert yaml.safe_load(b.attrs["maneuver_config"])["cost"]["rate_weight"] == 0.02
        ta, tb = a["solver"].attrs["final_time"], b["solver"].attrs["final_time"]
        assert abs(ta - tb) < 1e-9
        for group in ("states", "controls"):
            for name in a[group]:
                xa, xb = a[group][name][()], b[group][name][()]
                np.testing.assert_allclose(xb, xa, rtol=0, atol=1e-9)
                # same machine, same operations: bit-identical
                np.testing.assert_array_equal(xb, xa)
        assert ta == tb


@pytest.mark.slow  # solves through the CLI, several times
def test_sweep_file_stores_sweep_text_and_reruns(tmp_path):
    text = ("family: dive\nparameter: depth\nsettings:\n  grid.intervals: 20\n"
            "  compiled_code.enabled: false\n"
            "chains:\n  - [2.0]\n")
    (tmp_path / "one.yaml").write_text(text)
    res = run_cli(["sweep", "one.yaml", "-o", "one.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "one.h5") as h5:
        assert h5.attrs["sweep"] == text
        assert "config" in h5.attrs and "maneuver_config" in h5["case_000"].attrs
    (tmp_path / "one.yaml").unlink()  # rerun needs only the output
    res = run_cli(["rerun", "one.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    with h5py.File(tmp_path / "one.h5") as a, h5py.File(tmp_path / "one.rerun.h5") as b:
        assert b.attrs["sweep"] == text and b.attrs["rerun_of"] == str((tmp_path / "one.h5").resolve())
        assert b.attrs["converged"] and b.attrs["config"] == a.attrs["config"]
        ca_, cb = a["case_000"], b["case_000"]
        assert cb.attrs["maneuver_config"] == ca_.attrs["maneuver_config"]
        assert cb["solver"].attrs["final_time"] == ca_["solver"].attrs["final_time"]
        np.testing.assert_array_equal(cb["states/z"][()], ca_["states/z"][()])
