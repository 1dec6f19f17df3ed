"""Progress of the solving commands, on stderr: what a person watching a sweep or a long
maneuver reads while it runs.

A sweep prints a header (cases, chains, workers), one line per finished case with the elapsed
time and an estimate of the time left (ETA), and, while a long case runs, its solver steps as a
heartbeat. A single maneuver prints each solver step with the step number and the elapsed time.

Where stderr is a terminal the lines are drawn with rich (colours, and for a sweep a progress
bar that the heartbeat updates in place); elsewhere (a batch log, CI, a test) they are plain
lines, and a heartbeat line is printed only after a quiet spell (HEARTBEAT_S), so a log holds
one line per short case. Nothing here is printed on stdout, which --json keeps for its JSON.

The library (model, problem, solve, api) prints nothing; it calls back with what happened
(continuation.Stage, a sweep's summary rows) and this module words it.
"""

import sys
import time
from dataclasses import dataclass

from supercav_cli.tables import plural

# plain lines: a heartbeat is printed only when nothing was printed for this many seconds
HEARTBEAT_S = 5.0


def clock(seconds):
    """A duration for people: '4.2 s' under a minute, else 'm:ss' or 'h:mm:ss'."""
    if seconds < 59.95:
        return f"{seconds:.1f} s"
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes}:{secs:02d}"


def eta(solved, remaining, elapsed):
    """Seconds left: the mean time per case solved so far times the cases left (a rough
    estimate: the first case of a chain, which starts from the trim, takes longest). None
    before the first case is solved; 0 when nothing is left."""
    if remaining <= 0:
        return 0.0
    if solved <= 0:
        return None
    return elapsed / solved * remaining


def case_label(parameter, value, unit):
    """'heading 60 deg': the swept parameter at a case's value."""
    return f"{parameter} {value:g}{' ' + unit if unit and unit != '1' else ''}"


def case_state(row):
    """'ok', 'NOT VERIFIED' (converged, the plan does not fly) or 'FAILED' of a summary row."""
    return "ok" if row.get("verified") else "NOT VERIFIED" if row["converged"] else "FAILED"


def stage_text(stage, name, unit):
    """One solver step (continuation.Stage) in words: what was solved and how it ended.
    ``name``/``unit``: the parameter the continuation marches in (e.g. depth, m)."""
    what = stage.note or f"continuation {case_label(name, stage.value, unit)}"
    return (f"{what}: {'ok' if stage.success else 'FAILED'} {stage.status}, "
            f"{plural(stage.iterations, 'iteration')}, {stage.wall_time:.2f} s, "
            f"T = {stage.t_final:.4f} s")


@dataclass
class SweepPlan:
    """What a sweep is about to do (sweep/runner.py tells it before the first solve)."""

    name: str  # the sweep file's name
    family: str
    parameter: str
    unit: str
    cases: int  # in the sweep file
    chains: int  # chains with a case to solve
    stored: int  # cases kept from the output (--resume)
    workers: int  # processes solving at once
    scheduler: str = None  # a Dask scheduler's address, when the chains run there
    values: dict = None  # {case name: its value}: the label of a case's heartbeat

    def header(self):
        where = (f"on the Dask scheduler {self.scheduler}" if self.scheduler else
                 plural(self.workers, "worker"))
        todo = self.cases - self.stored
        left = f", {todo} to solve ({self.stored} stored)" if self.stored else ""
        return (f"sweep {self.name}: {self.family} over {self.parameter}, "
                f"{plural(self.cases, 'case')} in {plural(self.chains, 'chain')}, "
                f"{where}{left}")


def case_line(done, total, label, row, elapsed, left):
    """'[7/18] heading 60 deg: ok, 4.2 s (T = 1.2345 s, 45 iterations); elapsed 31.0 s, ETA
    48.0 s' (``left``: seconds, None before an estimate exists, 0 when the sweep is done)."""
    why = "; ".join((row.get("diagnostics") or row.get("failures") or [])[:1])
    timing = f"elapsed {clock(elapsed)}"
    if left is None:
        timing += ", ETA after the first case"
    elif left > 0:
        timing += f", ETA {clock(left)}"
    return (f"[{done}/{total}] {label}: {case_state(row)}, {row['solve_time_s']:.1f} s "
            f"(T = {row['duration_s']:.4f} s, {plural(row['iterations_total'], 'iteration')})"
            f"{' (' + why + ')' if why else ''}; {timing}")


def heartbeat_line(label, step, text, elapsed):
    """'  heading 60 deg, step 3: continuation heading 35 deg: ok ...; elapsed 1:05'."""
    return f"  {label}, step {step}: {text}; elapsed {clock(elapsed)}"


STYLES = {"ok": "green", "NOT VERIFIED": "yellow", "FAILED": "bold red"}


class _Output:
    """Lines on stderr: rich where it is a terminal, plain otherwise; nothing when quiet."""

    def __init__(self, quiet=False, stream=None, now=time.perf_counter):
        self.stream = stream if stream is not None else sys.stderr
        self.quiet = quiet or self.stream is None  # no stderr (closed at start): say nothing
        self.now = now
        self.console = None
        isatty = getattr(self.stream, "isatty", None)
        if not quiet and isatty is not None and isatty():
            from rich.console import Console

            self.console = Console(file=self.stream, highlight=False)

    def line(self, text, style=None):
        if self.quiet:
            return
        if self.console is not None:
            # soft_wrap: a long line is wrapped by the terminal, not broken by rich
            self.console.print(text, style=style, markup=False, soft_wrap=True)
        else:
            print(text, file=self.stream, flush=True)


class SweepProgress(_Output):
    """The progress of one sweep. Use as a context manager around run_sweep (the bar, on a
    terminal, is removed at the end), and pass its methods as run_sweep's callbacks:
    on_start=start, on_case=case, on_stage=stage, on_resume=note."""

    def __init__(self, quiet=False, stream=None, now=time.perf_counter, heartbeat_s=HEARTBEAT_S):
        super().__init__(quiet, stream, now)
        self.heartbeat_s = heartbeat_s
        self.plan = None
        self.start_time = self.last_line = now()
        self.solved = 0
        self.steps = {}  # case name -> solver steps heard of so far
        self.labels = {}  # case name -> its label
        self.bar = self.task = self.showing = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.stop()
            self.bar = None

    def line(self, text, style=None):
        if self.bar is not None:  # above the bar
            self.bar.console.print(text, style=style, markup=False, soft_wrap=True)
        else:
            super().line(text, style)
        self.last_line = self.now()

    def start(self, plan):
        self.plan = plan
        self.labels = {n: case_label(plan.parameter, v, plan.unit)
                       for n, v in (plan.values or {}).items()}
        self.start_time = self.now()
        self.line(plan.header())
        if self.console is not None and not self.quiet:
            from rich.progress import (BarColumn, MofNCompleteColumn, Progress, SpinnerColumn,
                                       TextColumn, TimeElapsedColumn)
            from rich.table import Column

            # the heartbeat takes the width the bar leaves, cut short with an ellipsis
            heartbeat = Column(ratio=1, no_wrap=True, overflow="ellipsis")
            self.bar = Progress(SpinnerColumn(), BarColumn(bar_width=20), MofNCompleteColumn(),
                                TimeElapsedColumn(), TextColumn("{task.fields[eta]}"),
                                TextColumn("{task.description}", table_column=heartbeat),
                                console=self.console, expand=True, transient=True,
                                redirect_stdout=False, redirect_stderr=False)
            self.bar.start()
            self.task = self.bar.add_task("", total=plan.cases, completed=plan.stored, eta="")

    def note(self, text):
        self.line(f"  {text}")

    def case(self, name, row):
        """A case finished (its summary row, results/sweep.py)."""
        if self.plan is None:
            return
        self.solved += 1
        elapsed = self.now() - self.start_time
        todo = self.plan.cases - self.plan.stored
        left = eta(self.solved, todo - self.solved, elapsed)
        label = case_label(self.plan.parameter, row["value"], self.plan.unit)
        text = case_line(self.plan.stored + self.solved, self.plan.cases, label, row, elapsed,
                         left)
        self.line(text, STYLES[case_state(row)])
        if self.bar is not None:
            self.bar.update(self.task, advance=1, eta=f"ETA {clock(left)}" if left else "")
            if self.showing == name:  # its heartbeat is over
                self.bar.update(self.task, description="")

    def stage(self, name, text):
        """A solver step of case ``name`` ended (``text``: stage_text); the heartbeat."""
        if self.plan is None:
            return
        self.steps[name] = step = self.steps.get(name, 0) + 1
        label = self.labels.get(name, name)
        if self.bar is not None:
            self.showing = name
            self.bar.update(self.task, description=f"{label}, step {step}: {text}")
        elif self.now() - self.last_line >= self.heartbeat_s:
            self.line(heartbeat_line(label, step, text, self.now() - self.start_time))


class ManeuverProgress(_Output):
    """The solver steps of one maneuver: '  step 3: continuation depth 6 m: ok ...; elapsed
    4.1 s'. Pass ``on_stage`` to api.run_maneuver."""

    def __init__(self, name, unit, quiet=False, stream=None, now=time.perf_counter):
        super().__init__(quiet, stream, now)
        self.name, self.unit = name, unit
        self.start_time = now()
        self.step = 0

    def on_stage(self, stage):
        self.step += 1
        self.line(f"  step {self.step}: {stage_text(stage, self.name, self.unit)}; elapsed "
                  f"{clock(self.now() - self.start_time)}",
                  None if stage.success else STYLES["FAILED"])
