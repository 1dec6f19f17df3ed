"""Random-kill trials (issue 7): real CLI runs killed at random moments.

Each trial starts ``python -m supercav_cli ...`` (a 10 m dive on 20 intervals, a trim, or a
sweep of four 10-interval dives in two chains, serial or on two worker processes), waits a seeded random
delay between start and the end measured for an uninterrupted run, sends SIGKILL, SIGTERM or
SIGINT, and checks what is left behind:

- exit status 128 + signal (143, 130) with one 'supercav: error: interrupted (...)' line and
  no traceback, or -9 for SIGKILL (0 if the run ended before the signal);
- every .h5 file opens and is a complete supercav file (root attribute ``converged`` and the
  datasets of docs/hdf5.md; sweep files: every case group complete, the summary consistent);
- whatever is marked converged really is: IPOPT success status, finite and small
  re-simulation errors, final depth at the requested value (each converged sweep case too);
- no temporary files; no worker process outlives the sweep.

Delays start at 0.3 s: a signal that arrives while the interpreter itself starts, before any
supercav code runs, gets Python's default action.
"""

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

pytestmark = pytest.mark.slow

SUCCESS = {"Solve_Succeeded", "Solved_To_Acceptable_Level"}
STATES = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "q0", "q1", "q2", "q3")
GROUPS = ("time", "states", "controls", "forces", "moments", "outputs", "solver")
SWEEP = """\
family: dive
parameter: depth
settings:
  grid.intervals: 10
chains:
  - [3.0, 6.0]
  - [4.0, 8.0]
"""
MIN_DELAY = 0.3


def start(cwd, *args):
    return subprocess.Popen([sys.executable, "-m", "supercav_cli", *map(str, args)], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def children_of(pid):
    """Pids of all descendants of ``pid`` (from /proc)."""
    parents = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            parents[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    out, frontier = set(), {pid}
    while frontier:
        frontier = {c for c, p in parents.items() if p in frontier} - out
        out |= frontier
    return out


def alive(pid):
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


# ----------------------------------------------------------------------------- file checks
def check_converged_maneuver(g, where):
    """A group (file root or sweep case) marked converged really is."""
    solver = g["solver"].attrs
    assert solver["status"] in SUCCESS, (where, solver["status"])
    ver = g["verification"].attrs
    for key, limit in (("max_position_error", 0.5), ("max_velocity_error", 5.0),
                       ("max_attitude_error_deg", 5.0), ("quaternion_norm_drift", 1e-4)):
        assert np.isfinite(ver[key]) and ver[key] < limit, (where, key, ver[key])
    assert bool(ver["verified"]) == bool(g.attrs["verified"]), where
    depth = g["outputs/depth"][()]
    assert np.all(np.isfinite(depth))
    target = float(g.attrs["parameter_value"])
    assert abs(depth[-1] - target) < 1e-4, (where, depth[-1], target)


def check_maneuver_group(g, where):
    for name in GROUPS + ("verification",):
        assert name in g, (where, name)
    n = len(g["time"])
    for s in STATES:
        assert len(g[f"states/{s}"]) == n and len(g[f"verification/states/{s}"]) == n
    assert len(g["controls/thrust"]) == len(g["controls/control_time"])  # the stored layout
    assert g["controls/control_time"][-1] <= g["time"][-1]
    assert "continuation" in g["solver"]
    assert "converged" in g.attrs and "maneuver_config" in g.attrs
    if g.attrs["converged"]:
        check_converged_maneuver(g, where)


def check_file(path):
    """Complete supercav file (or sweep part file); returns its kind."""
    with h5py.File(path, "r") as h5:
        assert "converged" in h5.attrs, path
        kind = h5.attrs.get("kind", "part")
        if kind == "trim":
            for name in GROUPS:
                assert name in h5, (path, name)
            assert h5.attrs["converged"] and h5["solver"].attrs["status"] in SUCCESS
            assert h5["solver"].attrs["residual_force"] < 1e-6
        elif kind == "sweep":
            cases = sorted(n for n in h5 if n.startswith("case_"))
            assert int(h5.attrs["cases_done"]) == len(cases) and "sweep" in h5.attrs
            assert len(h5["summary/case"]) == len(cases)
            for name in cases:
                check_maneuver_group(h5[name], f"{path}/{name}")
            if h5.attrs["converged"]:
                assert len(cases) == int(h5.attrs["cases_total"])
                assert all(h5[n].attrs["converged"] for n in cases)
        else:  # a single maneuver file, or a sweep part file
            for name in ("supercav_version", "command_line", "config", "solver_status"):
                assert kind == "part" or name in h5.attrs, (path, name)
            check_maneuver_group(h5, str(path))
        return kind


def check_folder(root):
    files = [p for p in Path(root).rglob("*") if p.is_file()]
    temps = [p for p in files if p.name.endswith(".tmp") or ".tmp" in p.suffixes]
    assert not temps, temps
    return {str(p.relative_to(root)): check_file(p) for p in files if p.suffix == ".h5"}


def check_exit(proc, sig, finished, stderr):
    if finished or proc.returncode == 0:  # the run ended before the signal reached it
        assert proc.returncode in (0, 128 + sig), (proc.returncode, stderr)
        return
    if sig == signal.SIGKILL:
        assert proc.returncode == -signal.SIGKILL, (proc.returncode, stderr)
        return
    assert proc.returncode == 128 + sig, (proc.returncode, stderr)
    assert "Traceback" not in stderr, stderr
    last = stderr.strip().splitlines()[-1]
    name = "SIGTERM" if sig == signal.SIGTERM else "SIGINT"
    assert last.startswith(f"supercav: error: interrupted ({name})"), stderr
    errors = [line for line in stderr.splitlines() if "error" in line.lower()]
    assert errors == [last], stderr


# ----------------------------------------------------------------------------- trials
TARGETS = {
    "dive": lambda d: ("dive", "--depth", 10, "--nodes", 20, "-o", d / "dive.h5"),
    "trim": lambda d: ("trim", "-o", d / "trim.h5", "-q"),
    "sweep": lambda d: ("sweep", d / "s.yaml", "-o", d / "s.h5"),
    "sweep2": lambda d: ("sweep", d / "s.yaml", "-o", d / "s.h5", "--workers", 2),
}
PLAN = ([("dive", s) for s in ("KILL", "TERM", "INT") for _ in range(3)]
        + [("trim", s) for s in ("KILL", "TERM", "INT") for _ in range(2)]
        + [("sweep", s) for s in ("KILL", "TERM", "INT")]
        + [("sweep2", s) for s in ("KILL", "TERM", "INT")])


@pytest.fixture(scope="module")
def durations(tmp_path_factory):
    """Wall time of an uninterrupted run of each target (and the files it leaves are
    complete and converged)."""
    out = {}
    for target in ("dive", "trim", "sweep"):
        for _attempt in range(2):  # the second run: the first compiles the session's code
            d = tmp_path_factory.mktemp(f"ref_{target}")
            (d / "s.yaml").write_text(SWEEP)
            t0 = time.perf_counter()
            proc = start(d, *TARGETS[target](d))
            stdout, stderr = proc.communicate(timeout=300)
            out[target] = time.perf_counter() - t0
            assert proc.returncode == 0, stderr
            kinds = check_folder(d)
            assert sorted(kinds.values()) == [{"dive": "dive", "trim": "trim",
                                               "sweep": "sweep"}[target]]
    out["sweep2"] = out["sweep"]  # two chains on two workers: at most as long
    return out


def run_trial(root, target, sig, delay):
    root.mkdir()
    (root / "s.yaml").write_text(SWEEP)
    proc = start(root, *TARGETS[target](root))
    deadline = time.perf_counter() + delay
    descendants = set()
    while time.perf_counter() < deadline and proc.poll() is None:
        time.sleep(0.05)
        if target == "sweep2":
            descendants |= children_of(proc.pid)
    finished = proc.poll() is not None
    if not finished:
        if target == "sweep2":
            descendants |= children_of(proc.pid)
        os.kill(proc.pid, sig)
    _, stderr = proc.communicate(timeout=120)
    check_exit(proc, sig, finished, stderr)
    kinds = check_folder(root)
    # a file is left only as a whole: the trial's own output or a sweep's (and its parts)
    assert set(kinds.values()) <= {"dive", "trim", "sweep", "part"}
    t_end = time.perf_counter() + 10
    while time.perf_counter() < t_end and any(alive(p) for p in descendants):
        time.sleep(0.1)
    assert not [p for p in descendants if alive(p)], "sweep workers outlived the sweep"
    if sig != signal.SIGKILL and target.startswith("sweep") and not finished:
        if kinds.get("s.h5") == "sweep":
            with h5py.File(root / "s.h5") as h5:
                done, total = int(h5.attrs["cases_done"]), int(h5.attrs["cases_total"])
            if 0 < done < total:  # something to resume (a complete sweep has nothing)
                assert "--resume" in stderr, stderr
    return "finished" if finished else "killed"


def test_random_kills(tmp_path, durations):
    rng = random.Random(20261213)
    outcome = {}
    for k, (target, signame) in enumerate(PLAN):
        sig = getattr(signal, f"SIG{signame}")
        delay = rng.uniform(MIN_DELAY, max(durations[target], MIN_DELAY + 0.1))
        result = run_trial(tmp_path / f"trial_{k:02d}_{target}_{signame}", target, sig, delay)
        outcome.setdefault((target, signame, result), 0)
        outcome[(target, signame, result)] += 1
    print("kill trials:", outcome, "durations:", durations)
    assert len(PLAN) >= 20
    killed = sum(v for (t, s, r), v in outcome.items() if r == "killed")
    assert killed >= 14, outcome  # most signals land while the run is working


def test_concurrent_writers_leave_one_complete_file(tmp_path):
    """Two dives (3 m and 4 m) written to the same path with --overwrite at the same time:
    the file is one of the two complete results, never a mix. One of them holds the output's
    lock (io/files.lock_output); the other is refused with exit code 4 (or, started after
    the first ended, replaces its file whole)."""
    procs = [start(tmp_path, "dive", "--depth", depth, "--nodes", 20, "-o", "same.h5",
                   "--overwrite", "-q") for depth in (3, 4)]
    codes = []
    for proc in procs:
        _, stderr = proc.communicate(timeout=300)
        codes.append(proc.returncode)
        assert proc.returncode in (0, 4), stderr
        if proc.returncode == 4:
            assert "another supercav run is writing this output" in stderr, stderr
    assert 0 in codes
    assert check_folder(tmp_path) == {"same.h5": "dive"}
    with h5py.File(tmp_path / "same.h5") as h5:
        assert h5.attrs["converged"]
        assert float(h5.attrs["parameter_value"]) in (3.0, 4.0)
        assert h5.attrs["command_line"].endswith(
            f"--depth {int(h5.attrs['parameter_value'])} --nodes 20 -o same.h5 --overwrite -q")


def _hammer(path, value, count):
    from supercav_cli.results.conventions import atomic_h5

    for _ in range(count):
        with atomic_h5(path, overwrite=True) as h5:
            h5.attrs["converged"] = True
            h5.attrs["writer"] = value
            h5["data"] = np.full(20000, float(value))


def test_atomic_writes_race(tmp_path):
    """Many overwriting writes of one path from two processes: always one whole file."""
    import multiprocessing

    ctx = multiprocessing.get_context("spawn")
    path = tmp_path / "race.h5"
    procs = [ctx.Process(target=_hammer, args=(path, v, 40)) for v in (1, 2)]
    for p in procs:
        p.start()
    seen, reads = set(), 0
    while any(p.is_alive() for p in procs):
        if path.exists():
            with h5py.File(path, "r") as h5:  # every version ever visible is complete
                data = h5["data"][()]
                assert np.all(data == h5.attrs["writer"]) and len(data) == 20000
                seen.add(int(h5.attrs["writer"]))
                reads += 1
    for p in procs:
        p.join()
        assert p.exitcode == 0
    assert [p.name for p in tmp_path.iterdir()] == ["race.h5"]
    # the reader really read files while both wrote (80 writes), and only whole ones of theirs
    assert reads >= 5 and seen <= {1, 2} and seen, (reads, seen)
    with h5py.File(path, "r") as h5:
        assert int(h5.attrs["writer"]) in (1, 2) and np.all(h5["data"][()] == h5.attrs["writer"])


@pytest.mark.parametrize("anonymous", [True, False])
@pytest.mark.parametrize("error", [KeyboardInterrupt, SystemExit, RuntimeError])
def test_atomic_h5_leaves_nothing_on_any_exception(tmp_path, monkeypatch, anonymous, error):
    """Ctrl-C, SystemExit (e.g. from a signal handler) or any error inside the write: no
    temporary file and no output, with the anonymous (O_TMPFILE) and the named temp file."""
    from supercav_cli.errors import OutputError
    from supercav_cli.results.conventions import atomic_h5

    if not anonymous:
        monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    with pytest.raises(error):
        with atomic_h5(tmp_path / "x.h5") as h5:
            h5["data"] = np.zeros(10)
            if not anonymous:
                assert [p.name.endswith(".tmp") for p in tmp_path.iterdir()] == [True]
            raise error()
    assert list(tmp_path.iterdir()) == []
    with atomic_h5(tmp_path / "x.h5") as h5:  # and a normal write still works
        h5.attrs["converged"] = True
    with pytest.raises(OutputError):
        with atomic_h5(tmp_path / "x.h5") as h5:
            h5.attrs["converged"] = False
    assert [p.name for p in tmp_path.iterdir()] == ["x.h5"]
    with h5py.File(tmp_path / "x.h5") as h5:
        assert h5.attrs["converged"]


def test_stale_named_temp_of_a_dead_writer_is_removed(tmp_path):
    from supercav_cli.results.conventions import atomic_h5

    proc = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True)
    dead = int(proc.stdout)
    stale = tmp_path / f".x.h5.{dead}.0123abcd.tmp"
    stale.write_bytes(b"half a file")
    mine = tmp_path / f".y.h5.{os.getpid()}.0123abcd.tmp"  # a live writer's: kept
    mine.write_bytes(b"")
    with atomic_h5(tmp_path / "x.h5") as h5:
        h5.attrs["converged"] = True
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["x.h5", mine.name])
