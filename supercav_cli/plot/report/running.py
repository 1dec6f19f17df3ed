"""Running the report: its sweeps into the report folder (on one shared pool of workers),
then the claims and the rendering."""

import json
import time
from pathlib import Path
from typing import NamedTuple

from supercav_cli.errors import ConfigError, OutputError
from supercav_cli.io.files import lock_output, write_text
from supercav_cli.plot import figures as F
from supercav_cli.results.plot_data import read_result
from supercav_cli.plot.render import make_dir, save_figures
from supercav_cli.plot.report.claims import COMPARISON, check_claims, trim_controls
from supercav_cli.plot.report.flying import DEFAULT_SCENARIO, fly_plans
from supercav_cli.plot.report.rendering import (_up_to_date, draw_family, family_figure_names,
                                                render_markdown)

WALL_TIMES = "wall_times.json"  # measured sweep wall times, kept for --resume
SHIPPED = ("dives", "dives-fixed-thrust", "dive-alpha", "turns", "tracking")
# beyond the paper (issue 14): each beside the paper's case of the same value
PHYSICS = ("delayed-dives", "ventilated-dives", "ventilated-turns", "ventilated-tracking",
           "planing-dives")

# ------------------------------------------------------------------------ sweep files

def sweep_files(sweeps_dir=None, physics=True):
    from supercav_cli.config.loader import package_config

    if sweeps_dir is None:
        return [package_config(f"sweeps/{name}.yaml")
                for name in SHIPPED + (PHYSICS if physics else ())]
    sweeps_dir = Path(sweeps_dir)
    if not sweeps_dir.is_dir():
        raise ConfigError(f"--sweeps {sweeps_dir}: not a folder")
    files = sorted(sweeps_dir.glob("*.yaml")) + sorted(sweeps_dir.glob("*.yml"))
    if not files:
        raise ConfigError(f"--sweeps {sweeps_dir}: no sweep files (*.yaml) in the folder")
    return files


def classify(sweep):
    """The role of a sweep file in the paper's section 4; a sweep with its own model config or
    maneuver file is a variant shown beside the paper's families ("physics")."""
    if sweep.config is not None or sweep.maneuver is not None:
        return "physics"
    if sweep.family == "dive":
        if sweep.parameter == "alpha":
            return "alpha"
        if "fixed_controls.thrust" in sweep.settings:
            return "dives_fixed"
        return "dives"
    # the paper's turns and intercepts; a family the paper does not have is its own role
    return {"turn": "turns", "track": "tracking"}.get(sweep.family, sweep.family)



# relative cost of the shipped sweeps (measured wall times, s), to queue long chains first
SWEEP_COST = {"tracking": 22.0, "turns": 20.0, "dive-alpha": 3.7, "dives-fixed-thrust": 3.4,
              "dives": 2.7, "ventilated-turns": 30.0, "ventilated-tracking": 20.0,
              "ventilated-dives": 6.0, "planing-dives": 4.0, "delayed-dives": 12.0}


def planned_sweeps(outdir, sweeps_dir=None, resume=False, overwrite=False, physics=True,
                   check=False):
    """[(name, path, SweepFile, role)] a report into ``outdir`` runs, once the folder is
    locked (one report run per folder, io/files.py) and found usable; ``check``: every sweep
    checked as its run would check it (report --dry-run; a run checks each when it starts)."""
    from supercav_cli.sweep import check_sweep, load_sweep

    lock_output(outdir)  # before the folder is read
    sweeps = []
    for path in sweep_files(sweeps_dir, physics):
        sweep, path = load_sweep(path)
        if check:
            check_sweep(sweep, path)
        sweeps.append((path.stem, path, sweep, classify(sweep)))
    if outdir.exists() and not outdir.is_dir():
        raise OutputError(f"{outdir}: exists and is not a folder")
    if outdir.exists() and any(outdir.iterdir()) and not (overwrite or resume):
        raise OutputError(f"{outdir}: folder is not empty; pass --overwrite to replace its "
                          f"report, --resume to complete it, or choose another -o")
    return sweeps


# ------------------------------------------------------------------------ running the sweeps

class SweepOptions(NamedTuple):
    """How the report runs each of its sweeps (run_sweep's arguments)."""

    workers: int
    resume: bool
    overwrite: bool  # start a sweep's output again (--overwrite without --resume)
    command_line: str


def _sweeps_to_run(sweeps, outdir, workers, resume, say):
    """({stem: None} of the sweeps a --resume finds complete and reuses, [(stem, sweep path,
    output)] of those to run), each announced."""
    from supercav_cli.sweep import read_cases

    runs, todo = {}, []
    for stem, path, sweep, _ in sweeps:
        out = outdir / f"{stem}.h5"
        done = read_cases(out) if resume else {}
        if resume and len(done) == len(sweep.cases()) and all(r["converged"]
                                                               for r in done.values()):
            say(f"{stem}: complete in {out}, reused")
            runs[stem] = None
            continue
        n, k = len(sweep.cases()), len(sweep.chains)
        say(f"{stem}: {n} {sweep.family} case{'s' if n != 1 else ''}, {k} "
            f"chain{'s' if k != 1 else ''}, "
            f"{workers} worker{'s' if workers > 1 else ''}")
        todo.append((stem, path, out))
    return runs, todo


def _run_one_sweep(stem, path, out, options, say, pool=None):
    """Run one sweep into ``out``, each case reported as it is stored; its wall time (s)."""
    from supercav_cli.sweep import run_sweep

    def on_case(name, row):
        say(f"  {stem} {name} {row['value']:g}: "
            f"{'ok' if row['converged'] else 'FAILED'} T = {row['duration_s']:.3f} s, "
            f"{row['solve_time_s']:.1f} s")

    _, wall = run_sweep(path, out, options.workers, None, options.resume, options.overwrite,
                        options.command_line, on_case, pool=pool)
    say(f"{stem}: {wall:.1f} s")
    return wall


def _run_on_shared_pool(todo, options, figdir, say, draw=True):
    """All sweeps' chains on one pool, so that a worker never idles while another sweep's
    long chain runs (measured: 51 s of sweeps one after the other, see wall_times.json).
    Each sweep is merged by its own thread (the work is in the worker processes) and its
    figures are drawn on the pool while the other sweeps still run (~3 s each; none without
    ``draw``). Returns ({stem: wall time}, the longest families first; {stem: future of its
    figure names})."""
    from concurrent.futures import ThreadPoolExecutor

    from supercav_cli.sweep import new_pool, terminate_pool

    def run_then_draw(stem, path, out):
        wall = _run_one_sweep(stem, path, out, options, say, pool)
        if draw:
            drawn[stem] = pool.submit(draw_family, str(out), str(figdir), stem)
        return wall

    runs, drawn = {}, {}
    pool = new_pool(options.workers)
    try:
        with ThreadPoolExecutor(max_workers=len(todo)) as threads:
            # the longest families first: their chains are queued before the short ones
            order = sorted(todo, key=lambda t: -SWEEP_COST.get(t[0], 0))
            walls = {t[0]: threads.submit(run_then_draw, *t) for t in order}
            for stem, future in walls.items():
                runs[stem] = future.result()
        for future in drawn.values():
            future.result()
    except BaseException:
        terminate_pool(pool)
        raise
    pool.shutdown(wait=True)
    return runs, drawn


def _record_wall_times(timings_path, todo, runs, workers, resume):
    """Add the wall times of the sweeps this run ran to the kept ones (for --resume);
    returns them all."""
    try:
        timings = json.loads(timings_path.read_text()) if timings_path.exists() else {}
    except ValueError:
        timings = {}
    for stem, _, _ in todo:
        timings[stem] = {"wall_time_s": runs[stem], "workers": workers,
                         "resumed": bool(resume), "shared_pool": workers > 1 and len(todo) > 1}
    write_text(timings_path, json.dumps(timings, indent=2))
    return timings


# ------------------------------------------------------------------------ reading and drawing

def _read_and_draw(sweeps, outdir, figdir, runs, drawn, say, draw=True):
    """Each sweep's output read back, and its figures: those a worker drew, those still up
    to date (a reused sweep), the others drawn now (none without ``draw``). Returns (data
    {stem: sweep dict}, fam {role: the first sweep of each of the paper's roles}, figures
    {stem: file names})."""
    data, fam, figures = {}, {}, {}
    for stem, _, _, role in sweeps:
        d = read_result(outdir / f"{stem}.h5")
        data[stem] = d
        if role != "physics":  # the paper's claims are about the paper's families
            fam.setdefault(role, d)
        if not draw:
            figures[stem] = []
            continue
        if stem in drawn:  # drawn by a worker process while other sweeps were running
            figures[stem] = drawn[stem].result()
            continue
        names = family_figure_names(d)
        paths = [figdir / f"{stem}-{n}.png" for n in names]
        if runs[stem] is None and _up_to_date(paths, outdir / f"{stem}.h5"):
            say(f"{stem}: figures up to date")  # --resume of a complete sweep
            figures[stem] = [p.name for p in paths]
            continue
        say(f"{stem}: drawing {len(names)} figures")
        figures[stem] = draw_family(outdir / f"{stem}.h5", figdir, stem, d)
    return data, fam, figures


def _comparison_figure(fam, figdir, figures):
    """The durations of the free and the fixed-thrust dives in one figure, when both ran."""
    if "dives" in fam and "dives_fixed" in fam:
        fig = F.figure_duration_comparison([("free thrust", fam["dives"]),
                                            ("thrust fixed at 0.5 T_max", fam["dives_fixed"])])
        figures[COMPARISON] = [p.name for p in save_figures(
            {"durations": fig}, figdir, COMPARISON, "png", overwrite=True)]


# ------------------------------------------------------------------------ the report

def read_design_result(path):
    """The design dict of a design result file (results.plot_data), or a ConfigError naming
    the file and what it is instead."""
    data = read_result(path)
    if data["kind"] != "design":
        raise ConfigError(f"--design: {path}: a {data['kind']} file (allowed: the result "
                          f"file of supercav design)")
    return data


def run_report(outdir, workers=1, sweeps_dir=None, resume=False, overwrite=False,
               command_line="", progress=None, physics=True, fly_runs=0,
               fly_scenario=DEFAULT_SCENARIO, fly_margin=True, draw=True, design=None):
    """Run the sweeps into ``outdir``, write the figures (only with ``draw``: without, the
    report's tables and claims alone) and report.md, with the section of the design result
    file ``design`` when given; ``fly_runs`` > 0:
    the dive, turn and intercept also flown that many times in ``fly_scenario``, and with
    ``fly_margin`` also planned with an actuator margin and flown (plot/report/flying.py).
    Returns a dict (report path, claims, wall time, converged, the flown plans)."""
    say = progress or (lambda m: None)
    start = time.perf_counter()
    outdir = Path(outdir)
    sweeps = planned_sweeps(outdir, sweeps_dir, resume, overwrite, physics)
    scenario = None
    if fly_runs:  # a bad scenario is refused before anything is solved
        from supercav_cli.config.loader import load_scenario

        scenario, _ = load_scenario(fly_scenario)
    design_data = read_design_result(design) if design is not None else None
    make_dir(outdir)
    figdir = outdir / "figures"
    if draw:
        make_dir(figdir)

    runs, todo = _sweeps_to_run(sweeps, outdir, workers, resume, say)
    options = SweepOptions(workers, resume, overwrite and not resume, command_line)
    drawn = {}  # stem -> future of its figure names (shared pool only)
    if workers > 1 and len(todo) > 1:
        walls, drawn = _run_on_shared_pool(todo, options, figdir, say, draw)
        runs.update(walls)
    else:
        for stem, path, out in todo:
            runs[stem] = _run_one_sweep(stem, path, out, options, say)
    timings = _record_wall_times(outdir / WALL_TIMES, todo, runs, workers, resume)

    data, fam, figures = _read_and_draw(sweeps, outdir, figdir, runs, drawn, say, draw)
    if draw:
        _comparison_figure(fam, figdir, figures)
    trims = {}
    if "dives" in fam:
        trims["dives"] = trim_controls(fam["dives"]["config"])
    claims = check_claims(fam, trims)
    flown = fly_plans(fam, sweeps, outdir, figdir if draw else None, fly_runs, scenario,
                      Path(fly_scenario).name, workers, command_line=command_line, say=say,
                      margin=fly_margin)
    design_section = None
    if design_data is not None:
        names = []
        if draw:
            from supercav_cli.plot.design_figures import design_figures

            names = [p.name for p in save_figures(design_figures(design_data, legs=False),
                                                  figdir, f"design-{Path(design).stem}",
                                                  "png", overwrite=True)]
        design_section = (design, design_data, names)
    wall = time.perf_counter() - start
    text = render_markdown(sweeps, data, fam, runs, figures, claims, wall, command_line,
                           timings, flown, Path(fly_scenario).name, design_section)
    report = outdir / "report.md"
    write_text(report, text)
    converged = all(c["converged"] for d in data.values() for c in d["cases"]) and all(
        d["cases_done"] == d["cases_total"] for d in data.values())
    return {"report": report, "claims": claims, "wall_time_s": wall, "converged": converged,
            "sweep_wall_times": runs, "flown": flown}
