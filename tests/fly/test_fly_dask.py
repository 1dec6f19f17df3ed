"""`supercav fly --scheduler`: the runs as tasks on a Dask cluster give the same runs as
local processes (run k's world depends only on (seed, k)); an unreachable scheduler is
refused in one line before anything is written."""

import distributed
import h5py
import numpy as np
from typer.testing import CliRunner

from supercav_cli.cli import app


def fly(plan_file, out, *extra):
    res = CliRunner().invoke(app, ["fly", str(plan_file), "-s", "dispersed.yaml", "--runs", "3",
                                   "--seed", "5", "-o", str(out), "-q", *extra])
    assert res.exit_code == 0, res.output
    return out


def test_runs_on_a_dask_cluster_equal_the_local_ones(plan_file, tmp_path):
    local = fly(plan_file, tmp_path / "local.h5")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        remote = fly(plan_file, tmp_path / "dask.h5", "--scheduler", cluster.scheduler_address)
        assert "fly_runs" in cluster.scheduler.task_prefixes  # flown there, not locally
    with h5py.File(local) as a, h5py.File(remote) as b:
        for group in ("open-loop", "lqr", "lqr/states", "parameters"):
            for name, ds in a[group].items():
                if isinstance(ds, h5py.Dataset):
                    assert np.array_equal(ds[()], b[group][name][()], equal_nan=True), name


def test_an_unreachable_scheduler_is_refused_before_anything_is_written(plan_file, tmp_path):
    res = CliRunner().invoke(app, ["fly", str(plan_file), "--runs", "2", "-o",
                                   str(tmp_path / "x.h5"), "--scheduler", "tcp://127.0.0.1:9",
                                   "--connect-timeout", "0.5"])
    assert res.exit_code == 2, res.output
    assert "--scheduler: cannot reach the Dask scheduler 'tcp://127.0.0.1:9'" in res.stderr
    assert list(tmp_path.iterdir()) == []
