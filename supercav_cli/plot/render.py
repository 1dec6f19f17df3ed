"""Write figures to files: all targets are checked before anything is rendered, and each file
is written atomically (io/files.py: an interrupted run leaves no half file, the umask holds)."""

import os
from pathlib import Path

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


def plot_file(path, outdir=None, fmt="png", overwrite=False):
    """Figures of one maneuver or sweep file; returns the written paths."""
    from supercav_cli.plot.figures import MANEUVER_FIGURES, figures_for
    from supercav_cli.plot.readers import read_result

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
        return save_figures(figs, outdir, path.stem, fmt, overwrite)
    names = list(MANEUVER_FIGURES) + (["summary"] if data["kind"] == "sweep" else [])
    check_targets(figure_paths(names, outdir, path.stem, fmt).values(), overwrite)
    try:
        figs = figures_for(data)
    except (KeyError, ValueError, IndexError, TypeError) as exc:  # a file damaged otherwise
        raise ConfigError(f"{path}: damaged supercav result file ({exc})") from None
    return save_figures(figs, outdir, path.stem, fmt, overwrite)
