"""Sweeps (issue 4): the same results serially, on local processes and on a real Dask
LocalCluster; a sweep killed with SIGKILL leaves a readable file that --resume completes."""

import json
import os
import signal
import subprocess
import sys
import time

import h5py
import pytest
import numpy as np

from supercav_cli.sweep import run_sweep

pytestmark = pytest.mark.slow

SMALL = """\
family: dive
parameter: depth
settings:
  grid.intervals: 20
chains:
  - [3.0, 6.0]
  - [9.0]
"""


def write_sweep(tmp_path, text=SMALL, name="small.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def case_arrays(path):
    with h5py.File(path, "r") as h5:
        return {name: (h5[name]["solver"].attrs["final_time"], h5[name]["states/z"][()],
                       h5[name]["controls/thrust"][()])
                for name in h5 if name.startswith("case_")}, summary(h5)


def summary(h5):
    """The /summary table: {column: values} on its case dimension."""
    table = h5["summary"]
    assert table["value"].dims[0][0] == table["case"]  # each column on the case scale
    return {name: table[name][()] for name in table}


def test_serial_process_pool_and_dask_agree(tmp_path):
    from distributed import Client, LocalCluster

    sweep = write_sweep(tmp_path)
    rows, _ = run_sweep(sweep, tmp_path / "serial.h5")
    assert len(rows) == 3 and all(r["converged"] for r in rows.values())
    run_sweep(sweep, tmp_path / "pool.h5", workers=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster):
        run_sweep(sweep, tmp_path / "dask.h5", scheduler=cluster.scheduler_address)
    serial, table = case_arrays(tmp_path / "serial.h5")
    assert list(table["case"].astype(str)) == ["case_000", "case_001", "case_002"]
    np.testing.assert_array_equal(table["value"], [3.0, 6.0, 9.0])
    assert table["converged"].dtype == bool and table["verified"].all()
    for other in ("pool.h5", "dask.h5"):
        cases, other_table = case_arrays(tmp_path / other)
        assert cases.keys() == serial.keys()
        for name, (t, z, thrust) in serial.items():
            assert cases[name][0] == t  # same machine, same operations: identical numbers
            np.testing.assert_array_equal(cases[name][1], z)
            np.testing.assert_array_equal(cases[name][2], thrust)
        for column in ("value", "converged", "verified", "duration_s"):
            np.testing.assert_array_equal(other_table[column], table[column])


def test_the_output_is_rewritten_only_when_a_case_is_new(tmp_path, monkeypatch):
    """The watcher looks for new cases every second; a look that finds none must not rewrite
    the whole file (that was 16 % of `supercav report`'s CPU). A new case is appended to a
    copy of the output (a readable sweep file each time); the last merge rewrites the file
    case by case, leaving no space the appends freed."""
    from supercav_cli.results import sweep as store
    from supercav_cli.sweep import runner

    found, merge = [], store.merge

    def counting_merge(output, sweep, sweep_path, parts_dir, *args, **kwargs):
        new = len(list(parts_dir.glob("case_*.h5")))
        rows = merge(output, sweep, sweep_path, parts_dir, *args, **kwargs)
        with h5py.File(output, "r") as h5:
            cases = [n for n in h5 if n.startswith("case_")]
            assert h5.attrs["cases_done"] == len(cases) == len(rows)
            for name in cases:  # each case's data on its own time axis, in this file
                assert h5[name]["states/z"].dims[0][0].name == f"/{name}/states/time"
            summary(h5)
        found.append((new, kwargs.get("append", False), output.stat().st_size))
        return rows

    monkeypatch.setattr(runner.store, "merge", counting_merge)
    sweep = write_sweep(tmp_path, SMALL.replace("  - [9.0]\n", ""))
    start = time.perf_counter()
    rows, _ = run_sweep(sweep, tmp_path / "s.h5")
    assert len(rows) == 2 and all(r["converged"] for r in rows.values())
    # the first look writes the (empty) file at once; every later merge but the last has a
    # new case, and appends it
    assert 3 <= len(found) <= 4, f"{found} in {time.perf_counter() - start:.1f} s"
    assert all(new > 0 and append for new, append, _ in found[1:-1]), found
    assert not found[-1][1] and found[-1][2] < found[-2][2], found
    with h5py.File(tmp_path / "s.h5") as h5:
        assert h5.attrs["cases_done"] == 2


def test_sigkill_leaves_readable_file_and_resume_completes(tmp_path):
    values = [float(v) for v in range(2, 25, 2)]  # 80 intervals: slow enough to be caught
    sweep = write_sweep(tmp_path, SMALL.replace("  - [3.0, 6.0]\n  - [9.0]\n",
                                                f"  - {values}\n").replace("intervals: 20", "intervals: 80"))
    out = tmp_path / "k.h5"
    proc = subprocess.Popen([sys.executable, "-m", "supercav_cli", "sweep", str(sweep), "-o",
                             str(out), "-q"], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    done = 0
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.5)
        if out.exists():
            with h5py.File(out, "r") as h5:
                done = int(h5.attrs["cases_done"])
            if done >= 2:
                break
    assert proc.poll() is None, "the sweep finished before it could be killed"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    with h5py.File(out, "r") as h5:  # readable, with the cases merged before the kill
        killed_done = int(h5.attrs["cases_done"])
        assert 2 <= killed_done < len(values) and not h5.attrs["converged"]
        for name in (n for n in h5 if n.startswith("case_")):
            assert h5[name].attrs["converged"]
            assert len(h5[name]["states/z"]) == len(h5[name]["time"]) >= 241
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "sweep", str(sweep), "-o",
                          str(out), "--resume", "--json"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    # the resume says what it keeps, and the chain goes on from its last stored case
    assert f"resume: {killed_done} of {len(values)} cases stored and kept" in res.stderr
    report = json.loads(res.stdout)
    assert report["converged"] and report["verified"] and len(report["cases"]) == len(values)
    with h5py.File(out, "r") as h5:
        assert h5.attrs["converged"] and int(h5.attrs["cases_done"]) == len(values)
        table = summary(h5)
        np.testing.assert_array_equal(table["value"], values)
        assert np.all(np.diff(table["duration_s"]) > 0)
        # seeded by the stored plan of the last kept case: one continuation step of 2 m
        # (from the trim it would take first_step 10 m steps and more of them)
        first_new = h5[f"case_{killed_done:03d}/solver/continuation"][()]
        assert first_new.shape[0] == 1 and first_new[0, 0] == values[killed_done], first_new


def test_sweep_refuses_existing_output_and_bad_parameter(tmp_path):
    sweep = write_sweep(tmp_path)
    out = tmp_path / "x.h5"
    out.write_bytes(b"")
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "sweep", str(sweep), "-o",
                          str(out)], cwd=tmp_path, capture_output=True, text=True)
    assert res.returncode == 4 and "--resume" in res.stderr
    bad = write_sweep(tmp_path, SMALL.replace("parameter: depth", "parameter: heading"), "b.yaml")
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "sweep", str(bad), "-o",
                          str(tmp_path / "y.h5")], cwd=tmp_path, capture_output=True, text=True)
    assert res.returncode == 2 and "b.yaml" in res.stderr and "parameter" in res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.parametrize("parameter,values", [("time_weight", [1.0, 4.0]),
                                              ("alpha", [0.01, 1.0])])
def test_a_cost_weight_sweeps_on_one_nlp_build(parameter, values, model_config, model):
    """A number the NLP reads at each solve (the time weight, the paper's alpha) is swept by
    re-solving the same NLPs: one build for the whole chain; more weight on T^2 never
    lengthens T, more weight on the control rates never shortens it."""
    from supercav_cli import api

    cfg = model_config
    mcfg, src = api.load_maneuver("dive", None, {"grid.intervals": (20, "x"),
                                                 "dive.depth": (6.0, "x")})
    runs = api.run_family(cfg, model, mcfg, src, values, parameter=parameter)
    assert [r.target for r in runs] == values and all(r.verified for r in runs)
    assert [r.extra["builds"] for r in runs] == [1, 1]
    assert all(r.value == 6.0 for r in runs)  # the depth stays
    t0, t1 = (r.solution.t_final for r in runs)
    assert (t1 <= t0 + 1e-9) if parameter == "time_weight" else (t1 >= t0 - 1e-9), (t0, t1)
