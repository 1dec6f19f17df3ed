"""Write figures to files: all targets are checked before anything is rendered, each file is
written to a temporary name and renamed into place (an interrupted run leaves no half file)."""

import os
import tempfile
from pathlib import Path

from supercav_cli.config.loader import ConfigError
from supercav_cli.io.hdf5 import OutputError

FORMATS = ("png", "svg", "pdf")
DPI = 110


def check_format(fmt):
    if fmt not in FORMATS:
        raise ConfigError(f"--format: must be one of {', '.join(FORMATS)} (got '{fmt}')")


def figure_paths(names, outdir, prefix, fmt):
    return {name: Path(outdir) / f"{prefix}-{name}.{fmt}" for name in names}


def check_targets(paths, overwrite):
    for path in paths:
        path = Path(path)
        if path.is_dir():
            raise OutputError(f"{path}: is a folder, expected a file name")
        if path.exists() and not overwrite:
            raise OutputError(f"{path}: file exists; pass --overwrite to replace it or choose "
                              f"another -o")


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
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    os.close(fd)
    try:
        fig.savefig(tmp, format=fmt, dpi=DPI)
        if not overwrite and path.exists():
            raise OutputError(f"{path}: file exists; pass --overwrite to replace it")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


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
    names = list(MANEUVER_FIGURES) + (["summary"] if data["kind"] == "sweep" else [])
    check_targets(figure_paths(names, outdir, path.stem, fmt).values(), overwrite)
    return save_figures(figures_for(data), outdir, path.stem, fmt, overwrite)
