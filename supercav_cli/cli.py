"""The `supercav` command line: a thin Typer layer over supercav_cli.api.

Exit codes: 0 success; 2 invalid input (config, options, files); 3 no solution (trim does
not exist, solver did not converge); 4 output cannot be written; 130 interrupted.
"""

import shlex
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import Optional

import typer

from supercav_cli import __version__

EXIT_INPUT, EXIT_NO_SOLUTION, EXIT_OUTPUT, EXIT_INTERRUPTED = 2, 3, 4, 130

app = typer.Typer(add_completion=False, pretty_exceptions_enable=False,
                  help="Minimum-time maneuvers for supercavitating vehicles.")


def command_line():
    return " ".join(["supercav"] + [shlex.quote(a) for a in sys.argv[1:]])


def fail(message, code):
    typer.echo(f"supercav: error: {message}", err=True)
    raise typer.Exit(code)


@contextmanager
def handled_errors():
    """Map the library's exceptions to one-line messages and exit codes (no tracebacks)."""
    from supercav_cli.config import ConfigError
    from supercav_cli.io.hdf5 import OutputError
    from supercav_cli.problem.trim import TrimNotFound

    try:
        yield
    except ConfigError as exc:
        fail(str(exc), EXIT_INPUT)
    except TrimNotFound as exc:
        fail(str(exc), EXIT_NO_SOLUTION)
    except OutputError as exc:
        fail(str(exc), EXIT_OUTPUT)
    except KeyboardInterrupt:
        fail("interrupted; no output was written", EXIT_INTERRUPTED)


def version_callback(value: bool):
    if value:
        typer.echo(f"supercav {__version__}")
        raise typer.Exit()


@app.callback()
def main_options(version: bool = typer.Option(False, "--version", callback=version_callback,
                                              is_eager=True, help="Print the version.")):
    """supercav: trim, dives, turns and intercepts by direct transcription (CasADi + IPOPT)."""


ConfigOpt = typer.Option(None, "--config", "-c", help="Model config (vehicle, environment, "
                         "trim). Default: the shipped configs/default.yaml.")


@app.command()
def trim(
    speed: Optional[float] = typer.Option(None, help="Trim speed in m/s (config: trim.speed)."),
    sigma: Optional[float] = typer.Option(None, help="Cavitation number (config: "
                                          "environment.cavitation_number)."),
    config: Optional[Path] = ConfigOpt,
    output: Path = typer.Option(Path("outputs/trim.h5"), "--output", "-o", help="HDF5 file."),
    overwrite: bool = typer.Option(False, help="Replace an existing output file."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Print nothing on success."),
):
    """Level steady flight at the given speed; prints the trim table and writes HDF5."""
    with handled_errors():
        from supercav_cli import api
        from supercav_cli.io.hdf5 import check_writable

        start = time.perf_counter()
        check_writable(output, overwrite)
        cfg, model = api.load_model(config, speed=speed, sigma=sigma)
        result = api.trim(cfg, model)
        api.write_trim(output, cfg, model, result, command_line(), overwrite)
        if not quiet:
            typer.echo(f"trim at {result.speed:g} m/s ({cfg.trim.extra_condition}, "
                       f"sigma = {model.sigma:g})")
            for label, value, unit in api.trim_summary(model, result):
                text = f"{value:.6g}" if isinstance(value, float) else str(value)
                typer.echo(f"  {label:<40s} {text:>14s} {unit}")
            typer.echo(f"wrote {output} ({time.perf_counter() - start:.2f} s)")


def main():
    app()
