"""Progress a person can follow (issue 29): a sweep's header, its [k/N] case lines with the
elapsed time and an ETA, the heartbeat of a long case (also from worker processes), and the
numbered steps of a single maneuver; on stderr only, plain lines where stderr is no terminal,
nothing with -q."""

import io
import json
import re

import pytest

from supercav_cli import progress
from supercav_cli.progress import ManeuverProgress, SweepPlan, SweepProgress
from supercav_cli.solve.continuation import Stage

from helpers.cli import run_cli


class Clock:
    """A hand-set clock (seconds) for the progress objects."""

    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def row(value, converged=True, verified=True, solve=4.2, iterations=45, **extra):
    return {"value": value, "converged": converged, "verified": verified, "duration_s": 1.25,
            "iterations_total": iterations, "solve_time_s": solve, **extra}


def plan(**changes):
    fields = dict(name="turns.yaml", family="turn", parameter="heading", unit="deg", cases=4,
                  chains=2, stored=0, workers=2,
                  values={"case_000": 10.0, "case_001": 20.0, "case_002": 30.0,
                          "case_003": 40.0})
    fields.update(changes)
    return SweepPlan(**fields)


def lines(stream):
    return stream.getvalue().splitlines()


@pytest.mark.parametrize("seconds, text", [(0.04, "0.0 s"), (4.24, "4.2 s"), (59.9, "59.9 s"),
                                           (60.0, "1:00"), (65.4, "1:05"), (3599.6, "1:00:00"),
                                           (3725.0, "1:02:05")])
def test_clock(seconds, text):
    assert progress.clock(seconds) == text


def test_eta_is_the_mean_time_per_solved_case_times_the_cases_left():
    assert progress.eta(solved=0, remaining=5, elapsed=12.0) is None  # no case yet: no guess
    assert progress.eta(solved=3, remaining=6, elapsed=12.0) == 24.0  # 4 s a case, 6 left
    assert progress.eta(solved=1, remaining=1, elapsed=7.5) == 7.5
    assert progress.eta(solved=4, remaining=0, elapsed=12.0) == 0.0


def test_header_names_cases_chains_and_workers():
    assert plan().header() == "sweep turns.yaml: turn over heading, 4 cases in 2 chains, " \
                              "2 workers"
    assert plan(cases=1, chains=1, workers=1).header().endswith("1 case in 1 chain, 1 worker")
    assert plan(scheduler="tcp://h:8786").header().endswith("on the Dask scheduler tcp://h:8786")
    assert plan(stored=3).header().endswith("2 workers, 1 to solve (3 stored)")


def test_sweep_lines_count_cases_and_estimate_the_time_left():
    clock, out = Clock(), io.StringIO()
    p = SweepProgress(stream=out, now=clock)
    p.start(plan())
    clock.t += 10.0
    p.case("case_000", row(10.0))
    clock.t += 5.0
    p.case("case_002", row(30.0, verified=False, failures=["attitude 0.3 deg"]))
    clock.t += 1.0
    p.case("case_001", row(20.0, converged=False, verified=False, solve=61.0, iterations=1,
                           diagnostics=["IPOPT Maximum_Iterations_Exceeded"]))
    clock.t += 2.0
    p.case("case_003", row(40.0))
    assert lines(out) == [
        "sweep turns.yaml: turn over heading, 4 cases in 2 chains, 2 workers",
        # 10 s for one case, three left: 30 s
        "[1/4] heading 10 deg: ok, 4.2 s (T = 1.2500 s, 45 iterations); elapsed 10.0 s, "
        "ETA 30.0 s",
        "[2/4] heading 30 deg: NOT VERIFIED, 4.2 s (T = 1.2500 s, 45 iterations) "
        "(attitude 0.3 deg); elapsed 15.0 s, ETA 15.0 s",
        "[3/4] heading 20 deg: FAILED, 61.0 s (T = 1.2500 s, 1 iteration) "
        "(IPOPT Maximum_Iterations_Exceeded); elapsed 16.0 s, ETA 5.3 s",
        "[4/4] heading 40 deg: ok, 4.2 s (T = 1.2500 s, 45 iterations); elapsed 18.0 s",
    ]


def test_a_resumed_sweep_counts_on_from_the_stored_cases():
    clock, out = Clock(), io.StringIO()
    p = SweepProgress(stream=out, now=clock)
    p.start(plan(stored=2))
    p.note("resume: 2 of 4 cases stored and kept (case_000, case_001)")
    clock.t += 8.0
    p.case("case_002", row(30.0))  # the ETA from this run's cases only: 8 s a case
    assert lines(out)[1:] == ["  resume: 2 of 4 cases stored and kept (case_000, case_001)",
                              "[3/4] heading 30 deg: ok, 4.2 s (T = 1.2500 s, 45 iterations); "
                              "elapsed 8.0 s, ETA 8.0 s"]


def stage(value, note="", success=True):
    return Stage(value, success, "Solve_Succeeded" if success else "Infeasible_Problem_Detected",
                 23, 3.14, 1.5, note)


def test_heartbeat_of_a_long_case_after_a_quiet_spell_only():
    clock, out = Clock(), io.StringIO()
    p = SweepProgress(stream=out, now=clock, heartbeat_s=5.0)
    p.start(plan())
    text = progress.stage_text(stage(5.0), "heading", "deg")
    assert text == "continuation heading 5 deg: ok Solve_Succeeded, 23 iterations, 3.14 s, " \
                   "T = 1.5000 s"
    clock.t += 3.0
    p.stage("case_000", text)  # 3 s after the header: no line yet
    clock.t += 3.0
    p.stage("case_000", text)  # 6 s of quiet: a heartbeat, step 2 of the case
    clock.t += 1.0
    p.stage("case_000", text)  # just printed
    clock.t += 4.0
    p.stage("case_002", "final solve, radau degree 3, 40 intervals: ok")  # 5 s: printed
    assert lines(out)[1:] == [f"  heading 10 deg, step 2: {text}; elapsed 6.0 s",
                              "  heading 30 deg, step 1: final solve, radau degree 3, "
                              "40 intervals: ok; elapsed 11.0 s"]


def test_quiet_prints_nothing():
    out = io.StringIO()
    with SweepProgress(quiet=True, stream=out) as p:
        p.start(plan())
        p.note("resume: ...")
        p.stage("case_000", "continuation heading 5 deg: ok")
        p.case("case_000", row(10.0))
    ManeuverProgress("depth", "m", quiet=True, stream=out).on_stage(stage(3.0))
    assert out.getvalue() == ""


def test_maneuver_steps_are_numbered_with_the_elapsed_time():
    clock, out = Clock(), io.StringIO()
    m = ManeuverProgress("depth", "m", stream=out, now=clock)
    clock.t += 2.0
    m.on_stage(stage(3.0))
    clock.t += 65.0
    m.on_stage(stage(6.0, note="final solve, radau degree 3, 60 intervals", success=False))
    assert lines(out) == [
        "  step 1: continuation depth 3 m: ok Solve_Succeeded, 23 iterations, 3.14 s, "
        "T = 1.5000 s; elapsed 2.0 s",
        "  step 2: final solve, radau degree 3, 60 intervals: FAILED "
        "Infeasible_Problem_Detected, 23 iterations, 3.14 s, T = 1.5000 s; elapsed 1:07"]


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_on_a_terminal_rich_draws_the_lines_and_a_bar_it_removes():
    out = Terminal()
    with SweepProgress(stream=out) as p:
        p.start(plan())
        assert p.bar is not None  # a rich progress bar while the sweep runs
        p.stage("case_000", "continuation heading 5 deg: ok")
        p.case("case_000", row(10.0))
    assert p.bar is None
    text = out.getvalue()
    assert "sweep turns.yaml: turn over heading" in text and "[1/4] heading 10 deg: ok" in text
    assert "\x1b[" in text  # rich's terminal codes (colour, the bar), not plain lines


# ------------------------------------------------------------------- the real command line

SWEEP = """\
family: dive
parameter: depth
settings: {grid.intervals: 6, continuation.intervals: 10, compiled_code.enabled: false}
chains: [[2.0, 3.0], [4.0]]
"""


@pytest.fixture
def small_sweep(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(SWEEP)
    return path


def test_sweep_progress_is_on_stderr_and_the_json_on_stdout_stays_clean(tmp_path, small_sweep):
    res = run_cli(["sweep", small_sweep, "-o", "s.h5", "--json"], tmp_path)
    assert res.returncode == 0, res.stderr
    assert sorted(json.loads(res.stdout)["cases"]) == ["case_000", "case_001", "case_002"]
    err = res.stderr.splitlines()
    assert err[0] == "sweep small.yaml: dive over depth, 3 cases in 2 chains, 1 worker", err
    cases = [ln for ln in err if ln.startswith("[")]
    pattern = r"\[(\d)/3\] depth ([234]) m: ok, [\d.]+ s \(T = [\d.]+ s, \d+ iterations\); " \
              r"elapsed [\d.]+ s(, ETA [\d.]+ s)?$"
    found = [re.match(pattern, ln) for ln in cases]
    assert all(found) and len(found) == 3, err
    assert [m.group(1) for m in found] == ["1", "2", "3"]  # counted as they finish
    assert [m.group(2) for m in found] == ["2", "3", "4"]  # one chain after the other
    assert [bool(m.group(3)) for m in found] == [True, True, False]  # no ETA when done
    assert "\x1b[" not in res.stderr  # stderr is a pipe here: plain lines


def test_quiet_sweep_prints_nothing(tmp_path):
    one = tmp_path / "one.yaml"  # one case: -q has nothing to say about any of them
    one.write_text(SWEEP.replace("[[2.0, 3.0], [4.0]]", "[[2.0]]"))
    res = run_cli(["sweep", one, "-o", "s.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "s.h5").is_file()
    assert res.stdout == "" and res.stderr == ""


@pytest.mark.slow  # two worker processes start and import the solver
def test_the_heartbeat_travels_from_worker_processes(tmp_path, small_sweep):
    from supercav_cli.sweep import run_sweep

    heard, plans = [], []
    rows, _ = run_sweep(small_sweep, tmp_path / "p.h5", workers=2, on_start=plans.append,
                        on_stage=lambda name, text: heard.append(("stage", name, text)),
                        on_case=lambda name, row: heard.append(("case", name, row["value"])))
    assert len(plans) == 1 and plans[0].workers == 2 and plans[0].cases == 3
    cases = [h for h in heard if h[0] == "case"]
    assert sorted(cases) == [("case", "case_000", 2.0), ("case", "case_001", 3.0),
                             ("case", "case_002", 4.0)]  # each once
    for name, value in (("case_000", 2), ("case_001", 3), ("case_002", 4)):
        steps = [h[2] for h in heard if h[:2] == ("stage", name)]
        # its continuation step to its own depth, then the final solve; before its case line
        assert any(s.startswith(f"continuation depth {value} m: ok") for s in steps), heard
        assert any(s.startswith("final solve") for s in steps), heard
        last_step = max(i for i, h in enumerate(heard) if h[:2] == ("stage", name))
        assert last_step < heard.index(("case", name, float(value)))
    assert not list(tmp_path.glob("p.h5.parts"))  # the event files went with the parts folder
