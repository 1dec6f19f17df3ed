"""Running a sweep: its chains, each a continuation in the swept number, on local processes
or a Dask cluster; the output merged after every finished case (results/sweep.py).

Inside a chain each solution seeds the next case. A resumed sweep continues every chain from
its last stored case, seeded by that case's stored plan (read back from the output), so a
resume does not solve again what is saved.
"""

import json
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from supercav_cli import interrupt
from supercav_cli.errors import ConfigError, OutputError
from supercav_cli.progress import SweepPlan, stage_text
from supercav_cli.results import sweep as store
from supercav_cli.sweep.config import check_sweep, load_sweep, resolve, settings_overrides

# seconds to wait for a Dask scheduler before the sweep is refused (nothing written)
DASK_CONNECT_TIMEOUT = 10.0


def sweep_configs(sweep, sweep_path, resolved=None):
    """(cfg, model, maneuver config, source) of a sweep: from its files, or for `supercav
    rerun` from the resolved YAML texts {config, maneuver} stored in a sweep output."""
    from supercav_cli import api
    from supercav_cli.config.loader import maneuver_config_from_yaml, model_config_from_yaml

    if resolved:
        cfg = model_config_from_yaml(resolved["config"], "stored config")
        source = "stored maneuver_config"
        return (cfg, api.build_model(cfg), maneuver_config_from_yaml(resolved["maneuver"],
                                                                     source), source)
    cfg, model = api.load_model(resolve(sweep.config, sweep_path, "default.yaml"))
    mfile = resolve(sweep.maneuver, sweep_path, f"maneuvers/{sweep.family}.yaml")
    mcfg, source = api.load_maneuver(sweep.family, mfile,
                                     settings_overrides(sweep, sweep_path))
    return cfg, model, mcfg, source


def run_chain(sweep_path, chain_index, parts_dir, on_written=None, resolved=None, skip=0,
              seed_from=None, kept=(), on_stage=None, log_events=False):
    """Solve one chain (in whatever process runs it); write each case as a part file.

    ``skip``: the first cases of the chain are stored already; the chain continues from the
    last of them, ``seed_from`` = (output file, case name), seeded by its stored plan.
    ``kept``: names of later cases that are stored converged too (a resume after a failure
    that the chain went on past); they are not solved again.
    Returns the case names written. Everything is loaded from files, so the function can run
    in a fresh process or on a Dask worker. ``on_written(name)`` is called after each part
    (the serial sweep merges there: IPOPT holds the GIL, so a merging thread would starve).
    Progress: ``on_stage(name, text)`` hears each solver step of case ``name`` in this
    process; ``log_events`` appends the steps and the finished cases to the chain's event file
    in ``parts_dir`` instead, for the sweep's own process to read (a worker process)."""
    from supercav_cli import api

    sweep, _ = load_sweep(sweep_path)
    cfg, model, mcfg, source = sweep_configs(sweep, sweep_path, resolved)
    tr = api.trim(cfg, model)
    names = [(n, v) for n, i, v in sweep.cases() if i == chain_index]
    seed = None
    if skip and seed_from is not None:
        seed = _stored_seed(sweep, mcfg, model, seed_from, previous=names[skip - 1][1])
    kept = set(kept)
    names = [(n, v) for n, v in names[skip:] if n not in kept]
    by_value = {v: n for n, v in names}
    written = []
    events = events_path(parts_dir, chain_index) if log_events else None
    # the parameter the continuation steps march in: the family's own until a case of a sweep
    # over another number is reached (api.run_family), then the swept one
    swept, primary = sweep.swept(), api.family_of(sweep.family).primary
    marching = {"on": swept if swept is primary or (seed and len(seed) > 2) else primary}

    def stage(st):
        name = names[len(written)][0]  # the cases are solved in turn: the first unwritten
        text = stage_text(st, marching["on"].name, marching["on"].unit)
        if events is not None:
            _append_event(events, {"case": name, "stage": text})
        else:
            on_stage(name, text)

    def write(run):
        name = by_value[run.target]
        written.append(store.write_part(parts_dir, name, run.target, cfg, model, run))
        if abs(run.reached - run.target) < 1e-12:
            marching["on"] = swept
        if events is not None:  # after the part: a reader that sees the event finds it
            _append_event(events, {"case": name, "done": True})
        if on_written:
            on_written(name)

    try:
        api.run_family(cfg, model, mcfg, source, [v for _, v in names], trim_result=tr,
                       seed=seed, on_run=write, parameter=sweep.parameter,
                       keep_going=sweep.after_failure == "continue",
                       on_stage=stage if on_stage or events else None)
    except api.ManeuverNotConverged as exc:  # after_failure: stop; kept (flagged)
        write(exc.run)
    return written


def _stored_seed(sweep, mcfg, model, seed_from, previous):
    """The seed of a resumed chain (api.run_family's ``seed``): the stored plan of case
    ``seed_from`` = (output file, case name), solved at the swept value ``previous``; None
    when the output does not hold it."""
    from supercav_cli import api

    base = store.read_solution(seed_from[0], seed_from[1], model)
    if base is None:
        return None
    if sweep.swept() is api.family_of(sweep.family).primary:
        return (previous, base)
    # the primary stays; the previous case's swept value is where to go on
    return (mcfg.section_value(), base, previous)


# ------------------------------------------------------------------- progress from the workers
# A chain that runs in another process (a local worker or a Dask worker, which writes its part
# files to the same folder) appends its progress to <output>.parts/chain_NNN.events, one JSON
# line per event: {"case", "stage": text} for a solver step, {"case", "done": true} after the
# case's part file is written. The sweep's watcher reads the new lines once a second. One
# writer per file, one short line per write: a reader sees whole lines or a partial last one,
# which it leaves for its next read. A line a killed worker left unfinished is skipped (a Dask
# chain that is run again after its worker died appends to the same file).

def events_path(parts_dir, chain_index):
    return Path(parts_dir) / f"chain_{chain_index:03d}.events"


def _append_event(path, event):
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps(event) + "\n")


class _EventReader:
    """The events the chains appended since the last read, from all their files."""

    def __init__(self, parts_dir):
        self.parts_dir = Path(parts_dir)
        self.offsets = {}

    def read(self):
        events = []
        for path in sorted(self.parts_dir.glob("chain_*.events")):
            start = self.offsets.get(path.name, 0)
            with open(path, "rb") as f:
                f.seek(start)
                data = f.read()
            whole = data[:data.rfind(b"\n") + 1]  # a line still being written waits
            self.offsets[path.name] = start + len(whole)
            for line in whole.decode("utf-8", errors="replace").splitlines():
                try:
                    events.append(json.loads(line))
                except ValueError:
                    continue
        return events

    def remove(self):
        for path in self.parts_dir.glob("chain_*.events"):
            path.unlink(missing_ok=True)


def new_pool(workers):
    """Spawned worker processes for chains; they die with this process (worker_init)."""
    import multiprocessing
    import os

    ctx = multiprocessing.get_context("spawn")
    # signals wait until every worker is up: a worker whose parent ends while it is being
    # spawned reads a truncated start-up message and prints a traceback (EOFError in
    # multiprocessing's spawn_main, seen in the random-kill test)
    pool = None
    try:
        with interrupt.deferred():
            pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                       initializer=interrupt.worker_init,
                                       initargs=(os.getpid(),))
            # start every worker now, from this thread: PR_SET_PDEATHSIG (worker_init) kills
            # a worker when the *thread* that started it ends, and the executor starts workers
            # lazily in whichever thread submits (measured: the report's per-sweep threads
            # lost their workers)
            for future in [pool.submit(os.getpid) for _ in range(workers)]:
                future.result()
    except BaseException:
        if pool is not None:
            _terminate_pool(pool)
        raise
    return pool


def terminate_pool(pool):
    with interrupt.deferred():
        _terminate_pool(pool)


def _terminate_pool(pool):
    procs = list((getattr(pool, "_processes", None) or {}).values())
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(5.0)
        if proc.is_alive():
            proc.kill()
            proc.join(5.0)
    pool.shutdown(wait=True, cancel_futures=True)


def _run_pool(pool, tasks, own):
    """Chains on local spawned processes. On any exception (Ctrl-C, SIGTERM, a failing chain)
    the workers of an ``own`` pool are terminated at once instead of being waited for; they
    also die with this process if it is killed (interrupt.worker_init)."""
    try:
        for future in [pool.submit(run_chain, *args, **kwargs) for args, kwargs in tasks]:
            future.result()
    except BaseException:
        if own:
            terminate_pool(pool)
        raise
    if own:
        pool.shutdown(wait=True)


def dask_client(scheduler, timeout):
    """A connected Dask client, before anything is written; a one-line ConfigError for an
    address that is malformed or does not answer within ``timeout`` seconds."""
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError("--scheduler needs the dask extra: pip install 'supercav[dask]'") \
            from None
    import logging

    # distributed logs every failed connection attempt as a warning with a traceback
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise ConfigError(f"--scheduler: cannot reach the Dask scheduler {scheduler!r} within "
                          f"{timeout:g} s ({type(exc).__name__}; allowed: the address of a "
                          f"running scheduler, e.g. tcp://host:8786)") from None


def _run_dask(client, tasks):
    from distributed import as_completed

    with client:
        futures = [client.submit(run_chain, *args, **kwargs, pure=False)
                   for args, kwargs in tasks]
        try:
            for future in as_completed(futures):
                future.result()
        except BaseException:  # interrupted: do not leave the chains running
            with interrupt.deferred():
                client.cancel(futures)
            raise


def _saved_after_interrupt(collect, output, sweep):
    """Merge what the chains finished before the interrupt; describe it in one line."""
    try:
        with interrupt.deferred():
            rows = collect()
    except BaseException:  # a second signal, or the merge failed: report what is on disk
        try:
            rows = store.read_cases(output)
        except Exception:
            rows = {}
    return store.describe_saved(rows, len(sweep.cases()), output)


def saved_state(output, sweep_path):
    """What an interrupted sweep command has on disk, from the files alone (nothing merged)."""
    sweep, _ = load_sweep(sweep_path)
    return store.describe_saved(store.read_cases(output), len(sweep.cases()), output)


def run_sweep(sweep_path, output, workers=1, scheduler=None, resume=False, overwrite=False,
              command_line="", on_case=None, resolved=None, extra=None, pool=None,
              on_resume=None, dask_timeout=DASK_CONNECT_TIMEOUT, on_start=None, on_stage=None):
    """Run (or complete) a sweep; returns ({case: summary row} of the whole output, wall s).

    ``resolved`` ({config, maneuver} YAML texts) replaces the configs the sweep file names
    (supercav rerun); ``extra`` are further root attributes of the output. ``pool`` (see
    new_pool) runs the chains on worker processes shared with other sweeps: its owner
    terminates it on failure. Progress (supercav_cli/progress.py words it):
    ``on_start(SweepPlan)`` before the first solve, once the inputs are checked;
    ``on_resume(text)`` what a resume reuses; ``on_stage(name, text)`` each solver step of
    case ``name``; ``on_case(name, row)`` each case solved by this run, once it is in the
    output (a case kept by --resume is not reported again)."""
    sweep, sweep_path = load_sweep(sweep_path)
    output = _checked_inputs(sweep, sweep_path, output, resume, overwrite)
    parts_dir = output.with_name(output.name + ".parts")
    plan = chain_progress(sweep, output, parts_dir) if resume else {}
    client = dask_client(scheduler, dask_timeout) if scheduler else None
    # --overwrite: the old file stays in place until the first new case replaces it, so an
    # interrupted or failing restart does not destroy it for nothing
    replace_old = bool(overwrite and not resume and output.exists())
    events = _prepared_parts_dir(parts_dir, resume)
    tasks, reused = _chain_tasks(sweep, sweep_path, output, parts_dir, plan, resolved)
    serial = client is None and pool is None and not (workers > 1 and len(tasks) > 1)
    if not serial and (on_case or on_stage):  # the workers tell through the event files
        for _, kwargs in tasks:
            kwargs["log_events"] = True
    if on_start:
        on_start(SweepPlan(
            name=Path(sweep_path).name, family=sweep.family, parameter=sweep.parameter,
            unit=sweep.swept().unit, cases=len(sweep.cases()), chains=len(sweep.chains),
            stored=len(reused), workers=(1 if serial else pool._max_workers if pool else
                                         min(workers, len(tasks))),
            scheduler=scheduler, values={n: v for n, _, v in sweep.cases()}))
    if resume and on_resume:
        on_resume(_resume_text(sweep, tasks, reused))
    start = time.perf_counter()
    merger = _OutputMerger(output, sweep, sweep_path, parts_dir, events, command_line, extra,
                           replace_old, on_case, on_stage)

    def run_chains():
        if client is not None:
            _run_dask(client, tasks)
        elif pool is not None:
            _run_pool(pool, tasks, own=False)
        elif not serial:
            _run_pool(new_pool(min(workers, len(tasks))), tasks, own=True)
        else:  # merged after each case, in this thread (run_chain's on_written)
            for args, kwargs in tasks:
                run_chain(*args, on_written=merger.case_written, on_stage=on_stage, **kwargs)

    rows = _merge_while_running(merger, run_chains, resume)
    return rows, time.perf_counter() - start


def _checked_inputs(sweep, sweep_path, output, resume, overwrite):
    """Every input error before anything is written: the sweep, and the output (a folder, a
    non-regular file, an unwritable folder, an existing file without --resume or
    --overwrite). Returns the output as a Path."""
    from supercav_cli.io.files import check_output

    check_sweep(sweep, sweep_path)
    check_output(output, True)
    output = Path(output)
    if output.exists() and not (resume or overwrite):
        raise OutputError(f"{output}: file exists; pass --resume to complete it or "
                          f"--overwrite to start again")
    return output


def _prepared_parts_dir(parts_dir, resume):
    """The folder the chains write their parts and events to, created; the parts of an
    earlier run removed unless resumed, and its events in any case (a killed run's progress
    is no news). Returns the reader of the new events."""
    parts_dir.mkdir(parents=True, exist_ok=True)
    if not resume:
        for p in parts_dir.glob("case_*.h5"):
            p.unlink()
    events = _EventReader(parts_dir)
    events.remove()
    return events


def _chain_tasks(sweep, sweep_path, output, parts_dir, plan, resolved):
    """([(run_chain's args, kwargs)] of every chain with cases left to solve, [names of the
    stored cases kept]); ``plan`` is chain_progress's (empty: nothing stored)."""
    tasks, reused = [], []
    for i, names in sweep.chain_names().items():
        done, last, kept = plan.get(i, (0, None, []))
        reused += names[:done] + kept
        if done + len(kept) < len(names):
            kwargs = {"resolved": resolved, "skip": done, "kept": kept,
                      "seed_from": (str(output.resolve()), last) if last else None}
            # absolute paths: a Dask worker runs in its own folder (it must see this one:
            # docs/commands.md, "A Dask cluster")
            tasks.append(((str(Path(sweep_path).resolve()), i, str(parts_dir.resolve())),
                          kwargs))
    return tasks, reused


def _resume_text(sweep, tasks, reused):
    """What a resume keeps and where its chains go on, in one line."""
    return (f"resume: {len(reused)} of {len(sweep.cases())} cases stored and kept"
            f"{' (' + ', '.join(reused) + ')' if reused else ''}; "
            + ("1 chain continues from its last stored case" if len(tasks) == 1 else
               f"{len(tasks)} chains continue from their last stored case"))


class _OutputMerger:
    """Merges the part files of the finished cases into the sweep's output and reports the
    cases: called by the watcher thread once a second and, in a serial sweep, after each
    case. Hold ``lock`` around ``collect`` while another thread may call it."""

    def __init__(self, output, sweep, sweep_path, parts_dir, events, command_line, extra,
                 replace_old, on_case, on_stage):
        self.output, self.sweep, self.sweep_path = output, sweep, sweep_path
        self.parts_dir, self.events = parts_dir, events
        self.command_line, self.extra = command_line, extra
        self.on_case, self.on_stage = on_case, on_stage
        self.replace_old = replace_old  # the old output is not merged into (--overwrite)
        self.rows = None  # {case: row} of the output after the last merge
        self.appended = False  # the output holds appended parts (compacted by the final merge)
        self.finished = []  # cases this run solved, to report once their row is in the output
        self.reported = set()  # each once (a Dask chain run again solves its cases again)
        self.lock = threading.Lock()

    def case_written(self, name):
        """A serial sweep's chain wrote the part of case ``name``: merge it now."""
        with self.lock:
            self.finished.append(name)
            self.collect()

    def collect(self, final=False):
        """Hear the workers' progress, merge, report the cases solved since the last call."""
        for event in self.events.read():
            if "done" in event:
                self.finished.append(event["case"])
            elif self.on_stage:
                self.on_stage(event["case"], event["stage"])
        rows = self.merge_parts(final)
        for name in [n for n in self.finished if n in rows]:
            self.finished.remove(name)
            if self.on_case and name not in self.reported:
                self.reported.add(name)
                self.on_case(name, rows[name])
        return rows

    def merge_parts(self, final):
        """Merge the parts written since the last call into the output; {case: row} of all.
        Without a new part the output is not rewritten (the watcher calls this every second:
        rewriting the whole file each time was 16 % of `supercav report`'s CPU, measured).
        The parts are appended to a copy of the output; the ``final`` merge rewrites it case
        by case (store.merge), so the finished file holds no space left by the appends."""
        new_parts = any(self.parts_dir.glob("case_*.h5"))
        compact = final and self.appended
        if not new_parts and self.rows is not None and not compact:
            return self.rows
        if self.replace_old:
            if not new_parts:
                return {}
            rows = store.merge(self.output, self.sweep, self.sweep_path, self.parts_dir,
                               self.command_line, ignore_old=True, extra=self.extra)
            self.replace_old = False
        else:
            rows = store.merge(self.output, self.sweep, self.sweep_path, self.parts_dir,
                               self.command_line, extra=self.extra, append=not final)
            self.appended = not final
        self.rows = rows
        return rows


def _merge_while_running(merger, run_chains, resume):
    """Run the chains while a watcher thread merges their parts once a second, whichever
    process solved them; returns the rows of the final merge. Interrupted: what was saved
    is merged and described in the exception's ``detail``. The parts folder is removed at
    the end unless it still holds a part (then --resume merges it)."""
    if resume:  # parts a killed run left behind go into the output first
        merger.collect()
    stop = threading.Event()

    def watch():
        while not stop.wait(1.0):
            with merger.lock:
                merger.collect()

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    try:
        run_chains()
        with merger.lock:  # the watcher may be merging too
            rows = merger.collect(final=True)
    except interrupt.Interrupted as exc:
        stop.set()
        watcher.join()
        exc.detail = _saved_after_interrupt(merger.collect, merger.output, merger.sweep)
        raise
    finally:
        stop.set()
        watcher.join()
        merger.events.remove()
        try:  # empty unless a part was written and not merged (then --resume merges it)
            merger.parts_dir.rmdir()
        except OSError:
            pass
    return rows


def chain_progress(sweep, output, parts_dir):
    """{chain: (cases stored, the last of them, later stored cases)}: a chain goes on after
    its longest prefix of stored converged cases; a case that did not converge is solved
    again, and so is every case after it that is not stored converged (a chain that went on
    past a failure, sweep file ``after_failure``, keeps its later converged cases)."""
    rows = store.read_cases(output)
    parts = {p.stem for p in Path(parts_dir).glob("case_*.h5")} if parts_dir.exists() else set()
    progress = {}
    for i, names in sweep.chain_names().items():
        stored = [(n in rows and rows[n]["converged"]) or n in parts for n in names]
        done = stored.index(False) if False in stored else len(names)
        progress[i] = (done, names[done - 1] if done else None,
                       [n for n, s in zip(names[done:], stored[done:]) if s])
    return progress


def dry_run_sweep(sweep_path, output, resume=False, overwrite=False, resolved=None):
    """What `supercav sweep --dry-run` shows, nothing solved but a trim: the sweep and its
    output checked as a run checks them (_checked_inputs), its cases, the resolved configs
    and the NLPs of its first case ({"family", "parameter", "chains", "cases"}, cfg, first
    case's maneuver config, [NlpSize])."""
    from supercav_cli import api

    sweep, sweep_path = load_sweep(sweep_path)
    _checked_inputs(sweep, sweep_path, output, resume, overwrite)
    cfg, model, mcfg, source = sweep_configs(sweep, sweep_path, resolved)
    swept = sweep.swept()
    first = api.with_value(mcfg, swept.key, float(sweep.chains[0][0]), source)
    about = {"family": sweep.family,
             "parameter": {"name": sweep.parameter, "key": swept.key, "unit": swept.unit},
             "chains": [[float(v) for v in chain] for chain in sweep.chains],
             "cases": len(sweep.cases())}
    return about, cfg, first, api.nlp_sizes(cfg, model, first, source)
