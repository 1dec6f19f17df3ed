"""A sweep on a Dask cluster started the way a user starts one: `dask scheduler` and two
`dask worker` processes from the command line, talking over TCP. One worker is killed in the
middle of the sweep; the sweep finishes on the other, and every case is in the output once."""

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import h5py
import pytest

pytestmark = pytest.mark.slow

BIN = Path(sys.executable).parent
SWEEP = """\
family: dive
parameter: depth
settings: {grid.intervals: 10, continuation.intervals: 20, compiled_code.enabled: false}
chains: [[2.0, 3.0, 4.0], [5.0, 6.0, 7.0], [8.0, 9.0, 10.0], [11.0, 12.0, 13.0]]
"""


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(args, cwd, log):
    return subprocess.Popen([str(BIN / "dask"), *args], cwd=cwd, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)


def wait_for_workers(address, n, timeout=60):
    from distributed import Client

    with Client(address, timeout=timeout) as client:
        client.wait_for_workers(n, timeout=timeout)
        return list(client.scheduler_info()["workers"])


def test_sweep_survives_a_killed_worker(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "cluster.log", "w")
    procs = [start(["scheduler", "--host", "127.0.0.1", "--port", str(port),
                    "--no-dashboard"], tmp_path, log)]
    try:
        for k in range(2):
            # each worker in a folder of its own: the sweep passes absolute paths
            d = tmp_path / f"worker{k}"
            d.mkdir()
            procs.append(start(["worker", address, "--nthreads", "1", "--nworkers", "1",
                                "--no-dashboard", "--name", f"w{k}"], d, log))
        wait_for_workers(address, 2)
        (tmp_path / "s.yaml").write_text(SWEEP)
        sweep = subprocess.Popen([sys.executable, "-m", "supercav_cli", "sweep", "s.yaml",
                                  "-o", "s.h5", "--scheduler", address, "--json"],
                                 cwd=tmp_path, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True)
        # kill worker 0 (its whole process group: nanny and worker) once a case is merged
        deadline = time.time() + 300
        while time.time() < deadline and sweep.poll() is None:
            time.sleep(0.3)
            if (tmp_path / "s.h5").exists():
                with h5py.File(tmp_path / "s.h5", "r") as h5:
                    if int(h5.attrs["cases_done"]) >= 1:
                        break
        assert sweep.poll() is None, "the sweep ended before a worker could be killed"
        os.killpg(procs[1].pid, signal.SIGKILL)
        out, err = sweep.communicate(timeout=600)
        assert sweep.returncode == 0, err
        assert "Traceback" not in err
        with h5py.File(tmp_path / "s.h5", "r") as h5:
            names = sorted(n for n in h5 if n.startswith("case_"))
            assert names == [f"case_{k:03d}" for k in range(12)]  # none lost
            cases = [c.decode() if isinstance(c, bytes) else c for c in h5["summary/case"][()]]
            assert sorted(cases) == names and len(set(cases)) == len(cases)  # none twice
            assert h5.attrs["converged"] and h5.attrs["verified"]
            assert list(h5["summary/value"][()]) == [float(v) for v in range(2, 14)]
        assert not (tmp_path / "s.h5.parts").exists()
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=30)
        log.close()


def test_unreachable_scheduler_is_one_line_and_writes_nothing(tmp_path):
    (tmp_path / "s.yaml").write_text(SWEEP)
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "sweep", "s.yaml", "-o",
                          "s.h5", "--scheduler", f"tcp://127.0.0.1:{free_port()}",
                          "--connect-timeout", "2"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot reach the Dask scheduler" in lines[0], res.stderr
    assert "within 2 s" in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]  # no output, no .parts
    res = subprocess.run([sys.executable, "-m", "supercav_cli", "sweep", "s.yaml", "-o",
                          "s.h5", "--scheduler", "not an address"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]
