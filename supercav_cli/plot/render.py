"""Write figures to files: all targets are checked before anything is rendered, and each file
is written atomically (io/files.py: an interrupted run leaves no half file, the umask holds).
A maneuver file is flown as `supercav verify` flies it before it is drawn (flight_problem)."""

import os
from pathlib import Path

import numpy as np

from supercav_cli.errors import ConfigError, OutputError
from supercav_cli.io.files import atomic_output, check_output

FORMATS = ("png", "svg", "pdf")
DPI = 110


def check_format(fmt):
    if fmt not in FORMATS:
        raise ConfigError(f"--format: must be one of {', '.join(FORMATS)} (got '{fmt}')")


def figure_paths(names, outdir, prefix, fmt):
    return {name: Path(outdir) / f"{prefix}-{name}.{fmt}" for name in names}


def check_targets(paths, overwrite):
    for path in paths:
        check_output(path, overwrite, what="-o")


def make_dir(path):
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{path}: cannot create the folder ({exc.strerror})") from None
    if not os.access(path, os.W_OK):
        raise OutputError(f"{path}: folder is not writable")


def save_figure(fig, path, fmt, overwrite=False):
    with atomic_output(path, overwrite) as fobj:
        fig.savefig(fobj, format=fmt, dpi=DPI)
    return Path(path)


def save_figures(figs, outdir, prefix, fmt="png", overwrite=False):
    """Write {name: Figure} as ``<outdir>/<prefix>-<name>.<fmt>``; returns the paths."""
    check_format(fmt)
    paths = figure_paths(figs, outdir, prefix, fmt)
    check_targets(paths.values(), overwrite)
    make_dir(outdir)
    return [save_figure(figs[name], path, fmt, overwrite) for name, path in paths.items()]


def flight_problem(path, data):
    """What `supercav verify` says of a file it does not accept, in its words (None if it
    accepts it), and its flight (None without one).

    A maneuver file is flown as verify flies it (results.verify_file); a sweep file, which
    verify does not take, is checked for NaN or Inf in each case's plan (its cases were
    flown when they were solved, see /case_NNN/verification)."""
    from supercav_cli import results

    if data["kind"] == "sweep":
        for case in data["cases"]:
            values = list(case["states"].values()) + list(case["controls"].values())
            if not all(np.all(np.isfinite(v)) for v in values):
                return (f"{path}[/{case['name']}]: the stored plan holds NaN or Inf values "
                        f"(nothing to fly)"), None
        return None, None
    try:
        check = results.verify_file(path)
    except ConfigError as exc:
        return str(exc), None
    if not check.verified:
        return f"{path}: NOT VERIFIED: {'; '.join(check.failures())}", check
    return None, check


def plot_file(path, outdir=None, fmt="png", overwrite=False):
    """Figures of one maneuver, sweep or fly file: (the written paths, a problem or None).

    The problem is what `supercav verify` says of a maneuver file it does not accept (see
    flight_problem): the figures are still drawn, as the file stores the plan, and the
    ``flown`` figure shows this flight of the stored controls (the stored one if there is
    none)."""
    from supercav_cli.plot.figures import MANEUVER_FIGURES, figures_for
    from supercav_cli.results.plot_data import read_result

    check_format(fmt)
    path = Path(path)
    outdir = Path(outdir) if outdir is not None else path.parent
    data = read_result(path)
    if data["kind"] == "fly":
        from supercav_cli.plot.fly_figures import FLY_FIGURES, fly_figures

        check_targets(figure_paths(list(FLY_FIGURES), outdir, path.stem, fmt).values(),
                      overwrite)
        try:
            figs = fly_figures(data)
        except (KeyError, ValueError, IndexError, TypeError) as exc:
            raise ConfigError(f"{path}: damaged supercav fly file ({exc})") from None
        return save_figures(figs, outdir, path.stem, fmt, overwrite), None
    if data["kind"] == "design":
        from supercav_cli.plot.design_figures import design_figure_names, design_figures

        check_targets(figure_paths(design_figure_names(data), outdir, path.stem,
                                   fmt).values(), overwrite)
        try:
            figs = design_figures(data)
        except (KeyError, ValueError, IndexError, TypeError) as exc:
            raise ConfigError(f"{path}: damaged supercav design file ({exc})") from None
        return save_figures(figs, outdir, path.stem, fmt, overwrite), None
    names = list(MANEUVER_FIGURES) + (["summary"] if data["kind"] == "sweep" else [])
    check_targets(figure_paths(names, outdir, path.stem, fmt).values(), overwrite)
    problem, check = flight_problem(path, data)  # after the targets: nothing flown in vain
    if check is not None:
        from supercav_cli.model.states import STATE

        data["flown"] = {n: check.states[:, i] for i, n in enumerate(STATE.names)}
    if data["kind"] == "maneuver":
        data["verification"] = {**data["verification"],
                                "verified": problem is None and check is not None}
    try:
        figs = figures_for(data)
    except (KeyError, ValueError, IndexError, TypeError) as exc:  # a file damaged otherwise
        raise ConfigError(f"{path}: damaged supercav result file ({exc})") from None
    return save_figures(figs, outdir, path.stem, fmt, overwrite), problem
