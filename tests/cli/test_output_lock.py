"""One run writes an output at a time (issue 29): a second run asking for an output that
another process is writing is refused at once, with exit code 4 and one line naming the
running one; a killed holder never blocks the next run. Two real processes in each test."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from supercav_cli.io import files

from helpers.cli import run_cli

HOLD = textwrap.dedent("""
    import sys, time
    from supercav_cli.io.files import lock_output
    lock_output(sys.argv[1])
    print("locked", flush=True)
    time.sleep(600)
""")


@pytest.fixture
def locks(tmp_path, monkeypatch):
    folder = tmp_path / "locks"
    monkeypatch.setenv("SUPERCAV_LOCKS", str(folder))
    return folder


def hold(path, cwd):
    """A process that holds the lock of ``path`` until it is killed."""
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(path)], cwd=cwd,
                            stdout=subprocess.PIPE, text=True, env=os.environ.copy())
    assert proc.stdout.readline().strip() == "locked"
    return proc


@pytest.mark.parametrize("command", [
    ["dive", "--depth", "5", "-o", "{out}"],
    ["trim", "-o", "{out}"],
    ["sweep", "s.yaml", "-o", "{out}"],
    ["sweep", "s.yaml", "-o", "{out}", "--resume"],
])
def test_a_second_writer_is_refused_at_once(tmp_path, locks, command):
    (tmp_path / "s.yaml").write_text("family: dive\nparameter: depth\nchains:\n  - [5.0]\n")
    holder = hold(tmp_path / "out.h5", tmp_path)
    try:
        # another spelling of the same file is the same output
        args = [a.format(out="./sub/../out.h5") for a in command]
        (tmp_path / "sub").mkdir()
        res = run_cli(args, tmp_path, timeout=120)
    finally:
        holder.kill()
        holder.wait()
    assert res.returncode == 4, (res.returncode, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    assert "another supercav run is writing this output" in lines[0], lines[0]
    assert f"pid {holder.pid}" in lines[0], lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["locks", "s.yaml", "sub"]


def test_the_lock_of_a_killed_run_is_free_and_a_finished_run_leaves_none(tmp_path, locks):
    holder = hold(tmp_path / "t.h5", tmp_path)
    holder.send_signal(signal.SIGKILL)
    holder.wait()
    res = run_cli(["trim", "-o", "t.h5", "-q"], tmp_path, timeout=120)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "t.h5").is_file()
    assert list(locks.iterdir()) == []  # released and removed at the end of the command
    # and the next writer of the same output (refused: the file exists) is not blocked
    res = run_cli(["trim", "-o", "t.h5", "-q"], tmp_path, timeout=120)
    assert res.returncode == 4 and "file exists" in res.stderr, res.stderr


def test_lock_is_reentrant_in_one_process_and_released(tmp_path, locks):
    out = tmp_path / "x.h5"
    files.lock_output(out)
    files.lock_output(tmp_path / "." / "x.h5")  # the same output: held already
    assert len(list(locks.iterdir())) == 1
    files.release_outputs()
    assert list(locks.iterdir()) == []
    holder = hold(out, tmp_path)  # free again for another process
    try:
        with pytest.raises(files.OutputError, match=f"pid {holder.pid}"):
            files.lock_output(out)
    finally:
        holder.kill()
        holder.wait()


def test_a_second_report_on_one_folder_is_refused(tmp_path, locks):
    holder = hold(tmp_path / "rep", tmp_path)
    try:
        res = run_cli(["report", "-o", "rep", "--sweeps", "nosuch"], tmp_path, timeout=120)
    finally:
        holder.kill()
        holder.wait()
    assert res.returncode == 4 and f"pid {holder.pid}" in res.stderr, res.stderr
    assert not (tmp_path / "rep").exists()
