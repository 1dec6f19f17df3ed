"""The `supercav` command line: a thin Typer layer over supercav_cli.api.

Exit codes (EXIT_CODES, shown by `supercav --help`; docs/commands.md: "Exit codes and error
behaviour"). With --json every outcome prints one JSON object on stdout, a refused input
too: {"command": NAME, "exit_code": CODE, "output": null, "error": MESSAGE} (echo_json).
"""

import shlex
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from typing import List, Optional

import typer

from supercav_cli import __version__

EXIT_INPUT, EXIT_NO_SOLUTION, EXIT_OUTPUT, EXIT_NOT_VERIFIED, EXIT_AT_BOUND = 2, 3, 4, 5, 6
EXIT_INTERRUPTED = 130
EXIT_CODES = (
    (0, "success (a maneuver: converged, and its plan flies)"),
    (2, "invalid input (config, option, file)"),
    (3, "no solution (no trim, the solver did not converge, NaN/Inf)"),
    (4, "the output cannot be written (exists, another run writes it, not writable)"),
    (5, "converged, but the plan does not fly (written as <name>.not-verified.h5); verify "
        "and plot: the stored plan does not fly"),
    (6, "converged and flies, but the final time is held at its bound (final_time.min or "
        ".max): not a minimum-time result (written as usual)"),
    (130, "interrupted by SIGINT (Ctrl-C); 143: terminated by SIGTERM"),
)
# --json of the running command and its name: a refused input is printed as JSON too (fail)
_JSON = {"on": False, "command": None}

def Flag(*names, help):
    """An on/off option: one name (no --no-X form)."""
    return typer.Option(False, *names, help=help)


def _flags_without_placeholder():
    """Typer 0.29 writes a type column ``<bool>`` beside every flag in --help (--help itself
    too), as if the flag took a value; show nothing there for flags."""
    from typer import core

    shown = getattr(core.TyperOption, "display_type_rich", None)
    if shown is not None:
        core.TyperOption.display_type_rich = \
            lambda self, ctx: None if getattr(self, "is_flag", False) else shown(self, ctx)


_flags_without_placeholder()


app = typer.Typer(add_completion=False, pretty_exceptions_enable=False,
                  help="Minimum-time maneuvers for supercavitating vehicles.\n\nExit codes: "
                  + "; ".join(f"{code} {text}" for code, text in EXIT_CODES) + ".")


def command_line():
    return " ".join(["supercav"] + [shlex.quote(a) for a in sys.argv[1:]])


def echo_json(doc, exit_code=0):
    """The one JSON object of a --json run on stdout. Every command's object starts with the
    same keys (docs/commands.md, "JSON output"): ``command``, ``exit_code`` (what the
    process exits with), then ``input`` (the file read, where there is one) and ``output``
    (the file written: null if none); a refused input adds ``error``."""
    import json

    typer.echo(json.dumps({"command": _JSON["command"], "exit_code": exit_code, **doc},
                          indent=2, default=float))


def fail(message, code):
    if _JSON["on"]:
        echo_json({"output": None, "error": str(message)}, code)
    typer.echo(f"supercav: error: {message}", err=True)
    raise typer.Exit(code)


def interrupted_message(exc):
    """The one line for an interrupted run: what was saved (sweeps) or that nothing was."""
    from supercav_cli import interrupt

    name = exc.name if isinstance(exc, interrupt.Interrupted) else "SIGINT"
    detail = getattr(exc, "detail", None) or interrupt.describe()
    if detail:
        return f"interrupted ({name}); {detail}"
    written = interrupt.written()
    if written:
        return f"interrupted ({name}) after {', '.join(written)} was written"
    return f"interrupted ({name}); no output was written"


def exit_interrupted(exc):
    from supercav_cli import interrupt

    code = exc.exit_code if isinstance(exc, interrupt.Interrupted) else EXIT_INTERRUPTED
    try:
        typer.echo(f"supercav: error: {interrupted_message(exc)}", err=True)
    except BaseException:  # a closed stderr or a second signal: still exit with the code
        pass
    raise SystemExit(code)


@contextmanager
def handled_errors(json_out=False, command=None):
    """Map the library's exceptions to one-line messages and exit codes (no tracebacks);
    ``json_out``: the command's --json (a refused input is printed as JSON too);
    ``command``: its name, for the JSON object (echo_json)."""
    from supercav_cli.errors import ConfigError, OutputError
    from supercav_cli.api import ManeuverNotConverged
    from supercav_cli.problem.trim import TrimNotFound
    from supercav_cli import interrupt
    from supercav_cli.io.files import release_outputs

    _JSON["on"], _JSON["command"] = bool(json_out), command
    try:
        yield
    except ConfigError as exc:
        fail(str(exc), EXIT_INPUT)
    except TrimNotFound as exc:
        fail(str(exc), EXIT_NO_SOLUTION)
    except ManeuverNotConverged as exc:
        fail(str(exc), EXIT_NO_SOLUTION)
    except OutputError as exc:
        fail(str(exc), EXIT_OUTPUT)
    except (interrupt.Interrupted, KeyboardInterrupt) as exc:
        exit_interrupted(exc)
    except Exception:
        if interrupt.pending() is None:
            raise
        # a signal that a library (CasADi, HDF5) turned into its own error
        exit_interrupted(interrupt.Interrupted(interrupt.pending()))
    finally:
        _JSON["on"], _JSON["command"] = False, None
        release_outputs()  # the outputs this command locked (io/files.py)


def version_callback(value: bool):
    if value:
        typer.echo(f"supercav {__version__}")
        raise typer.Exit()


@app.callback()
def main_options(version: bool = typer.Option(False, "--version", callback=version_callback,
                                              is_eager=True, help="Print the version.")):
    """supercav: trim, dives, turns and intercepts by direct transcription (CasADi + IPOPT)."""


def _shipped_text(name, key):
    """The number at the dotted ``key`` of a shipped config as --help shows it ("?": none)."""
    from supercav_cli.config.loader import shipped_number

    number = shipped_number(name, key)
    return "?" if number is None else f"{number:g}"


SHIPPED_SPEED = _shipped_text("default.yaml", "trim.speed")
SHIPPED_SIGMA = _shipped_text("environment.yaml", "cavitation_number")

ConfigOpt = typer.Option(None, "--config", "-c", help="Model config (vehicle, environment, "
                         "trim). Default: the shipped configs/default.yaml.")
OverwriteOpt = Flag("--overwrite", help="Replace an existing output file.")


@app.command()
def trim(
    speed: Optional[float] = typer.Option(None, help="Trim speed, m/s, 40 <= V <= 200 "
                                          f"(config: trim.speed; shipped {SHIPPED_SPEED})."),
    sigma: Optional[float] = typer.Option(None, help="Cavitation number, 0 < S <= 0.1, small "
                                          "enough for the cavity to enclose the body (config: "
                                          "environment.cavitation_number; shipped "
                                          f"{SHIPPED_SIGMA})."),
    config: Optional[Path] = ConfigOpt,
    output: str = typer.Option("outputs/trim.h5", "--output", "-o", help="HDF5 file."),
    overwrite: bool = OverwriteOpt,
    quiet: bool = Flag("--quiet", "-q", help="Print nothing on success."),
    json_out: bool = Flag("--json", help="Print the trim as JSON."),
    dry_run: bool = Flag("--dry-run", help="Check the config and the output, print the "
                         "resolved config and the trim NLP's size, and exit (nothing solved)."),
):
    """Level steady flight at the given speed; prints the trim table and writes HDF5."""
    with handled_errors(json_out, "trim"):
        from supercav_cli import api, results
        from supercav_cli.io.files import check_output

        start = time.perf_counter()
        cfg = api.load_model_config(config, speed=speed, sigma=sigma)
        check_output(output, overwrite, result_file=True)
        output = Path(output)
        model = api.build_model(cfg)
        if dry_run:
            print_trim_dry_run(output, cfg, api.trim_nlp_size(cfg, model), json_out)
            return
        result = api.trim(cfg, model)
        results.write_trim(output, cfg, model, result, command_line(), overwrite)
        if json_out:
            rows = results.trim_summary(model, result)
            echo_json({"output": str(output), "speed_m_s": result.speed, "sigma": model.sigma,
                       "extra_condition": cfg.trim.extra_condition,
                       "trim": [{"name": label, "value": value, "unit": unit}
                                for label, value, unit in rows],
                       "wall_time_s": time.perf_counter() - start})
        elif not quiet:
            typer.echo(f"trim at {result.speed:g} m/s ({cfg.trim.extra_condition}, "
                       f"sigma = {model.sigma:g})")
            from supercav_cli.tables import angle, number, table

            rows = [(label, angle(value, ".6g") if unit == "deg" else number(value, ".6g"), unit)
                    for label, value, unit in results.trim_summary(model, result)]
            typer.echo("\n".join(table(None, rows, "<><", indent="  ", gap=1)))
            typer.echo(f"wrote {output} ({time.perf_counter() - start:.2f} s)")


def _progress(quiet, unit, name):
    """The on_stage callback of a maneuver: each solver step with its number and the elapsed
    time, on stderr (supercav_cli/progress.py)."""
    from supercav_cli.progress import ManeuverProgress

    return ManeuverProgress(name, unit, quiet).on_stage


def _print_summary(summary, path):
    from supercav_cli.families import family as family_of
    from supercav_cli.tables import number, plural

    def line(label, text):
        """A label in the 29-character column the families' summary_lines use too."""
        return f"  {label:<28} {text}"

    v = summary["verification"]
    t = v["tolerances"]
    state = ("converged and verified" if summary["verified"] else
             "converged, NOT VERIFIED (the plan does not fly)" if summary["converged"] else
             "NOT CONVERGED")
    mesh = summary["mesh"]
    degrees = (f"degree {mesh['min_degree']}" if mesh["min_degree"] == mesh["max_degree"] else
               f"degrees {mesh['min_degree']}-{mesh['max_degree']}")
    lines = [
        f"{summary['family']} {state} ({summary['status']})",
        line("duration", f"{number(summary['duration_s'], '.4f')} s")
        + (f"  (HELD AT final_time.{summary['final_time_at_bound']}: not a minimum-time "
           f"result)" if summary.get("final_time_at_bound") else ""),
        line("transcription", f"{summary['transcription']}; final mesh "
             f"{plural(mesh['intervals'], 'interval')}, {degrees}, "
             f"{plural(mesh['points'], 'point')} "
             f"({plural(summary['refinements'], 'refinement')})"),
        *family_of(summary["family"]).summary_lines(summary),
        line("peak thrust", f"{number(summary['peak_thrust_N'], '.0f')} N"),
        line("peak alpha_p / critical", f"{number(summary['peak_alpha_p_deg'], '.3f')} / "
             f"{summary['alpha_p_critical_deg']:.3f} deg"
             f"{'  (CAVITY CONTACT)' if summary['contact'] else ''}"),
        line("transom clearance (min)",
             f"{number(1e3 * summary['min_transom_clearance_m'], '.1f')} mm with the model's "
             f"cavity, {number(1e3 * summary['min_transom_clearance_delayed_m'], '.1f')} mm "
             f"with the delayed cavity of the plan's past"),
        *([line("sigma / peak ventilation", f"{summary['sigma_range'][0]:.4f}-"
                f"{summary['sigma_range'][1]:.4f} / "
                f"{number(summary['peak_ventilation_m3_s'], '.3g')} m^3/s")]
          if "peak_ventilation_m3_s" in summary else
          [line("sigma", f"{summary['sigma_range'][0]:.4f}-{summary['sigma_range'][1]:.4f}")]
          if "sigma_range" in summary else []),
        line("iterations (final / total)", f"{summary['iterations_final']} / "
             f"{summary['iterations_total']} over "
             f"{plural(summary['continuation_steps'], 'step')}"),
        line("solve time / NLP build", f"{number(summary['solve_time_s'], '.2f')} s / "
             f"{number(summary['build_time_s'], '.2f')} s"),
        line("flown (stored controls)",
             f"position {number(v['max_position_error'], '.3g')} m (tol {t['position']:g}), "
             f"attitude {number(v['max_attitude_error_deg'], '.3g')} deg "
             f"(tol {t['attitude_deg']:g}), velocity {number(v['max_velocity_error'], '.3g')} "
             f"m/s (tol {t['velocity']:g}), rates {number(v['max_rate_error'], '.3g')} rad/s "
             f"(tol {t['rate']:g})"),
    ]
    if "end_condition" in v:
        e = v["end_condition"]
        lines.append(line("flown end condition", f"{e['name']} {number(e['value'], '.3g')} "
                          f"{e['unit']} (allowed {e['limit']:g}): "
                          f"{'met' if e['ok'] else 'MISSED'}"))
    lines += [line("|q| drift of the plan", number(v["quaternion_norm_drift"], ".1e")),
              f"wrote {path}"]
    typer.echo("\n".join(lines))


def check_outputs(output, overwrite):
    """Every file a maneuver run may write, refused before any work: the output, and the
    <name>.not-converged.h5 / <name>.not-verified.h5 a failed or non-flying run writes (the
    converged <name>.h5 is never touched by those)."""
    from supercav_cli import results
    from supercav_cli.errors import OutputError
    from supercav_cli.io.files import check_output

    check_output(output, overwrite, result_file=True)
    output = Path(output)
    for path, what in ((results.not_converged_path(output), "the best iterate of an earlier "
                        "failed run"), (results.not_verified_path(output), "a plan of an "
                        "earlier run that did not fly")):
        try:
            check_output(path, overwrite)
        except OutputError as exc:
            if not path.exists() or not path.is_file():
                raise
            raise OutputError(f"{path}: file exists ({what}), and such a run would replace "
                              f"it; pass --overwrite or remove it") from exc


def solve_and_write(family, values, options, config, maneuver, speed, output, overwrite,
                    quiet, json_out, dry_run=False):
    """The work every maneuver command shares: validate everything, trim, continuation,
    final solve and refinement, write, report. ``values``: {maneuver-file key: (value,
    option)}; ``options``: the family's own options {name: value}; ``dry_run``: stop after
    the checks and print what would be solved (print_dry_run)."""
    from supercav_cli import api

    # every input is validated (YAML only), then the outputs are checked, before the vehicle's
    # CasADi functions are built
    cfg = api.load_model_config(config, speed=speed)
    mcfg, source = api.load_maneuver(family.name, maneuver, values, cfg)
    check_outputs(output, overwrite)
    output = Path(output)
    model = api.build_model(cfg)
    mcfg = api.apply_options(mcfg, model, options)
    if dry_run:
        print_dry_run(output, cfg, mcfg, api.nlp_sizes(cfg, model, mcfg, source), json_out)
        return
    p = family.primary
    if not quiet:
        typer.echo(f"{family.name} to {p.name} {mcfg.section_value():g} {p.unit}: trim, "
                   f"continuation, {mcfg.grid.intervals} intervals ({mcfg.transcription.label()})",
                   err=True)
    try:
        run = api.run_maneuver(cfg, model, mcfg, source, _progress(quiet, p.unit, p.name))
    except api.ManeuverNotConverged as exc:
        report_not_converged(exc, output, cfg, model, overwrite, json_out)
    finish_run(run, output, cfg, model, overwrite, quiet, json_out)


def print_trim_dry_run(output, cfg, size, json_out):
    """trim --dry-run: the resolved model config and the trim NLP's size."""
    from supercav_cli.config.loader import dump_config

    if json_out:
        echo_json({"output": str(output), "dry_run": True, "nlps": [size],
                   "config": cfg.model_dump(mode="json")})
        return
    typer.echo(f"# dry run: trim at {cfg.trim.speed:g} m/s, nothing solved, nothing written "
               f"(the output would be {output})")
    typer.echo(f"# trim NLP: {size['variables']} variables (pitch, roll, controls), "
               f"{size['constraints']} constraints")
    typer.echo("# ---- model config (resolved) ----")
    typer.echo(dump_config(cfg).rstrip())


def print_dry_run(output, cfg, mcfg, sizes, json_out, head=None, about=None, source=None):
    """--dry-run: the resolved configs, the NLPs' sizes and the output that a run would
    write; nothing is solved but the trim, nothing written. ``head``: lines about the run
    (a sweep's cases); ``about``: their JSON keys; ``source``: the file read."""
    from supercav_cli.config.loader import dump_config

    if json_out:
        echo_json({**({"input": str(source)} if source is not None else {}),
                   "output": str(output), "dry_run": True, **(about or {}),
                   "nlps": [s.as_dict() for s in sizes],
                   "config": cfg.model_dump(mode="json"),
                   "maneuver_config": mcfg.model_dump(mode="json")})
        return
    typer.echo(f"# dry run: {mcfg.family}, nothing solved but the trim, nothing written "
               f"(the output would be {output})")
    for line in head or ():
        typer.echo(f"# {line}")
    for s in sizes:
        typer.echo(f"# {s.role + ' NLP':<22s} {s.transcription}, {s.intervals} intervals: "
                   f"{s.variables} variables, {s.constraints} constraints, "
                   f"{s.jacobian_nonzeros} Jacobian and {s.hessian_nonzeros} Hessian "
                   f"nonzeros")
    typer.echo("# ---- model config (resolved) ----")
    typer.echo(dump_config(cfg).rstrip())
    typer.echo("# ---- maneuver config (resolved) ----")
    typer.echo(dump_config(mcfg).rstrip())


def finish_run(run, output, cfg, model, overwrite, quiet, json_out, extra=None,
               source=None):
    """Write a converged run: to ``output`` when its plan flies; otherwise to
    <name>.not-verified.h5 (flagged verified = false) with exit code 5. ``source``: the file
    a rerun read (the JSON's ``input``)."""
    from supercav_cli import results

    path = output if run.verified else results.not_verified_path(output)
    summary = results.write_maneuver(path, cfg, model, run, command_line(), overwrite, extra)
    if json_out:
        code = (EXIT_NOT_VERIFIED if not run.verified else
                EXIT_AT_BOUND if summary.get("final_time_at_bound") else 0)
        echo_json({**({"input": str(source)} if source is not None else {}),
                   "output": str(path), **summary}, code)
    elif not quiet:
        _print_summary(summary, path)
    if not run.verified:
        why = "; ".join(run.verification.failures()[:3])
        typer.echo(f"supercav: error: {run.family} converged but the plan does not fly "
                   f"({why}) after {summary['refinements']} mesh refinements; written to "
                   f"{path} (flagged verified = false){_split_only_hint(run)}", err=True)
        raise typer.Exit(EXIT_NOT_VERIFIED)
    if summary.get("final_time_at_bound"):
        bound = summary["final_time_at_bound"]
        typer.echo(f"supercav: warning: the final time {summary['duration_s']:.4g} s is held "
                   f"at its bound final_time.{bound}: not a minimum-time result (written to "
                   f"{path}, /@final_time_at_bound = {bound})", err=True)
        raise typer.Exit(EXIT_AT_BOUND)


def _split_only_hint(run):
    """When a collocation mesh was refined by splitting only (min_degree = max_degree), the
    way to let it raise degrees: what made the (c) intercept fly (docs/cavity-physics.md 3.1:
    split meshes flew 1.11 m off, the first p-refined one 0.25 m)."""
    from supercav_cli.solve.schemes import SCHEMES

    mcfg = run.maneuver_config
    mesh = mcfg.mesh
    if (not SCHEMES[mcfg.transcription.scheme].uses_degrees or len(run.refinement) < 2
            or mesh.max_degree > mesh.min_degree):
        return ""
    return (f"; the refinement only split intervals (mesh.max_degree = {mesh.max_degree}): "
            f"--set mesh.max_degree=6 lets it raise their degree instead (docs/solver.md)")


def report_not_converged(exc, output, cfg, model, overwrite, json_out):
    """Write the best iterate flagged converged = false next to ``output``; one message line
    with the top three diagnostics; exit 3."""
    from supercav_cli import results

    bad = results.not_converged_path(output)
    summary = results.write_maneuver(bad, cfg, model, exc.run, command_line(), overwrite)
    lines = list(getattr(exc, "diagnostics", []) or [])[:3]
    why = f" ({'; '.join(lines)})" if lines else ""
    if json_out:
        echo_json({"output": str(bad), "error": str(exc), **summary, "diagnostics": lines},
                  EXIT_NO_SOLUTION)
    typer.echo(f"supercav: error: {exc}{why}; best iterate written to {bad} (flagged "
               f"converged = false)", err=True)
    raise typer.Exit(EXIT_NO_SOLUTION)


QuietOpt = Flag("--quiet", "-q", help="No progress or summary.")
JsonOpt = Flag("--json", help="Print the summary as JSON.")


def set_values(items, named):
    """{key: (value, "--set KEY")} from --set KEY=VALUE items (VALUE read as YAML); a key
    that a named option (``named``: {key: (value, option)}) also sets is refused."""
    from supercav_cli.config.loader import option_value
    from supercav_cli.errors import ConfigError

    out = {}
    for item in items or ():
        key, eq, text = item.partition("=")
        key = key.strip()
        if not eq or not key:
            raise ConfigError(f"--set {item}: expected KEY=VALUE with a dotted maneuver-file "
                              f"key (e.g. --set mesh.max_degree=6)")
        if key in named:
            raise ConfigError(f"--set {key}: also set by {named[key][1]} (allowed: one of "
                              f"the two)")
        out[key] = (option_value(text, f"--set {key}"), f"--set {key}")
    return out


def maneuver_command(family):
    """The command of a registered maneuver family: an option per family parameter that has
    one (with the shipped maneuver file's value as its default in --help), the family's own
    options, and the options every maneuver command has."""
    import inspect

    def opt(default, *flags, help, metavar=None):
        return inspect.Parameter(flags[0].lstrip("-").replace("-", "_") if flags else "x",
                                 inspect.Parameter.KEYWORD_ONLY,
                                 default=typer.Option(default, *flags, help=help,
                                                      metavar=metavar))

    def flag(*flags, help):
        return inspect.Parameter(flags[0].lstrip("-").replace("-", "_"),
                                 inspect.Parameter.KEYWORD_ONLY, default=Flag(*flags, help=help))

    from supercav_cli.config.loader import shipped_number

    params, annotations, numbers = [], {}, {}
    for p in family.all_parameters():
        if p.option is None:
            continue
        shipped = shipped_number(f"maneuvers/{family.name}.yaml", p.key)
        unit = "" if p.unit in ("", "1") else f", {p.unit}"
        text = (f"{p.help.rstrip('.')} (maneuver file: {p.key}{unit}"
                f"{f'; shipped {shipped:g}' if shipped is not None else ''})")
        name = p.option.lstrip("-").replace("-", "_")
        numbers[name] = p
        params.append(opt(None, p.option, help=text))
        annotations[name] = Optional[float]
    for o in family.options:
        params.append(opt(None, o.flag, help=o.help))
        annotations[o.flag.lstrip("-").replace("-", "_")] = Optional[float]
    common = [
        (opt(None, "--nodes", help="Number of grid intervals, 3 <= N <= 1000 (maneuver file: "
             f"grid.intervals; shipped "
             f"{_shipped_text(f'maneuvers/{family.name}.yaml', 'grid.intervals')})."),
         Optional[int]),
        (opt(None, "--config", "-c", help="Model config (vehicle, environment, trim). Default: "
             "the shipped configs/default.yaml."), Optional[Path]),
        (opt(None, "--maneuver", "-m", help=f"Maneuver file. Default: the shipped configs/"
             f"maneuvers/{family.name}.yaml."), Optional[Path]),
        (opt(None, "--speed", help=f"Trim speed, m/s, 40 <= V <= 200 (config: trim.speed; "
             f"shipped {SHIPPED_SPEED})."), Optional[float]),
        (opt(None, "--set", help="KEY=VALUE: set a maneuver-file value by its dotted key "
             "(a YAML value), e.g. --set mesh.max_degree=6; repeatable.", metavar="KEY=VALUE"),
         Optional[List[str]]),
        (opt(f"outputs/{family.name}.h5", "--output", "-o", help="HDF5 file."), str),
        (inspect.Parameter("overwrite", inspect.Parameter.KEYWORD_ONLY, default=OverwriteOpt),
         bool),
        (flag("--quiet", "-q", help="No progress or summary."), bool),
        (flag("--json", help="Print the summary as JSON."), bool),
        (flag("--dry-run", help="Check every input and the output, print the resolved "
              "configs and the NLPs' sizes, and exit (only the trim is solved)."), bool),
    ]
    for param, annotation in common:
        params.append(param)
        annotations[param.name] = annotation

    def command(**kwargs):
        with handled_errors(kwargs["json"], family.name):
            values = {numbers[k].key: (v, numbers[k].option) for k, v in kwargs.items()
                      if k in numbers and v is not None}
            if kwargs["nodes"] is not None:
                values["grid.intervals"] = (kwargs["nodes"], "--nodes")
            values = {**set_values(kwargs["set"], values), **values}
            options = {o.name: kwargs[o.flag.lstrip("-").replace("-", "_")]
                       for o in family.options}
            solve_and_write(family, values, options, kwargs["config"], kwargs["maneuver"],
                            kwargs["speed"], kwargs["output"], kwargs["overwrite"],
                            kwargs["quiet"], kwargs["json"], kwargs["dry_run"])

    command.__signature__ = inspect.Signature(params)
    command.__annotations__ = annotations
    command.__name__ = family.name
    command.__doc__ = f"{family.description[0].upper()}{family.description[1:]}."
    return command


def _register_families():
    from supercav_cli.families import FAMILIES

    for name, fam in FAMILIES.items():
        app.command(name=name)(maneuver_command(fam))


_register_families()


@app.command()
def sweep(
    file: Path = typer.Argument(..., help="Sweep file (e.g. the shipped configs/sweeps/"
                                "dives.yaml; a bare name is looked up there)."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="HDF5 file. Default: "
                                         "outputs/<sweep name>.h5."),
    workers: int = typer.Option(1, min=1, max=256, help="Local processes, one chain each."),
    scheduler: Optional[str] = typer.Option(None, help="Dask scheduler address, e.g. "
                                            "tcp://host:8786 (needs pip install "
                                            "'supercav\\[dask]'; docs/commands.md: \"A Dask "
                                            "cluster\")."),
    connect_timeout: float = typer.Option(10.0, min=0.1, max=600.0, help="Seconds to wait "
                                          "for the Dask scheduler before giving up."),
    resume: bool = Flag("--resume", help="Keep the cases stored in the output and continue "
                        "each chain from its last stored case (a failed case is solved "
                        "again)."),
    overwrite: bool = OverwriteOpt,
    quiet: bool = QuietOpt,
    json_out: bool = JsonOpt,
    dry_run: bool = Flag("--dry-run", help="Check the sweep, its configs, every value and the "
                         "output; print the cases, the resolved configs and the first case's "
                         "NLP sizes, and exit (only its trim is solved)."),
):
    """Solve a maneuver family (chains of continuation), in parallel or on a Dask cluster."""
    with handled_errors(json_out, "sweep"):

        from supercav_cli.config.loader import find_config
        from supercav_cli.sweep import run_sweep

        file = find_config(file, "sweeps/")  # a path, or a shipped name: dives, dives.yaml
        out = output if output is not None else str(Path("outputs") / f"{file.stem}.h5")
        from supercav_cli.io.files import check_output

        check_output(out, True, result_file=True)  # the sweep checks an existing one itself
        if dry_run:
            _sweep_dry_run(file, out, resume, overwrite, json_out)
            return

        from supercav_cli import interrupt
        from supercav_cli.progress import SweepProgress
        from supercav_cli.sweep import saved_state

        # a signal that lands outside the sweep's own handler (e.g. just after a merge, or
        # while the table is printed) still says what is saved and whether --resume goes on
        with interrupt.describing(lambda: saved_state(out, file)):
            # on stderr (stdout is the table or the JSON); the progress bar of a terminal is
            # gone before the table is printed
            with SweepProgress(quiet) as progress:
                rows, wall = run_sweep(file, out, workers, scheduler, resume, overwrite,
                                       command_line(), progress.case,
                                       on_resume=progress.note, dask_timeout=connect_timeout,
                                       on_start=progress.start, on_stage=progress.stage)
            _report_sweep(rows, out, wall, quiet, json_out, source=file)


def _sweep_dry_run(file, out, resume, overwrite, json_out, resolved=None, source=None):
    """sweep --dry-run (and rerun --dry-run of a sweep output: ``resolved`` its stored
    configs, ``source`` the output read)."""
    from supercav_cli.sweep.runner import dry_run_sweep
    from supercav_cli.tables import plural

    about, cfg, first, sizes = dry_run_sweep(file, out, resume, overwrite, resolved)
    p = about["parameter"]
    unit = "" if p["unit"] in ("", "1") else f" {p['unit']}"
    head = [f"{about['family']} over {p['name']} ({p['key']}): "
            f"{plural(about['cases'], 'case')} in {plural(len(about['chains']), 'chain')}"]
    head += [f"chain {i}: {', '.join(f'{v:g}' for v in chain)}{unit}"
             for i, chain in enumerate(about["chains"])]
    head.append(f"the NLPs and the maneuver config below are the first case's "
                f"({p['name']} {about['chains'][0][0]:g}{unit})")
    print_dry_run(out, cfg, first, sizes, json_out, head, about,
                  source=file if source is None else source)


def _report_sweep(rows, out, wall, quiet, json_out, head=None, source=None):
    """The sweep table (or JSON); exit 3 if a case did not converge, 5 if one does not fly.
    ``source``: the sweep file (or the rerun's sweep output) read."""
    converged = all(r["converged"] for r in rows.values())
    verified = converged and all(r.get("verified") for r in rows.values())
    if json_out:
        from supercav_cli.results.sweep import swept

        echo_json({"input": str(source), "output": str(out), **swept(out),
                   "wall_time_s": wall, "converged": converged, "verified": verified,
                   "cases": rows},
                  EXIT_NO_SOLUTION if not converged else EXIT_NOT_VERIFIED if not verified
                  else 0)
    elif not quiet:
        if head:
            typer.echo(head)
        from supercav_cli.tables import number, table

        cells = [[name, number(r["value"]),
                  ("verified" if r.get("verified") else "NOT VERIFIED" if r["converged"]
                   else "FAILED") + (f", T at {r['final_time_at_bound']}"
                                     if r.get("final_time_at_bound") else ""),
                  number(r["duration_s"], ".4f"), str(r["iterations_total"]),
                  number(r["solve_time_s"], ".2f"), number(r["max_position_error_m"], ".3g"),
                  number(r.get("max_attitude_error_deg", float("nan")), ".3g"),
                  number(r.get("max_rate_error_rad_s", float("nan")), ".3g")]
                 for name, r in rows.items()]
        # the last three: the largest errors of the plan flown with its stored controls
        typer.echo("\n".join(table(("case", "value", "status", "T [s]", "iterations",
                                     "solve [s]", "flown error [m]", "[deg]", "[rad/s]"),
                                    cells, "<><>>>>>>")))
        typer.echo(f"wrote {out} ({wall:.1f} s)")
    if not converged:
        raise typer.Exit(EXIT_NO_SOLUTION)
    if not verified:
        raise typer.Exit(EXIT_NOT_VERIFIED)


@app.command()
def rerun(
    file: Path = typer.Argument(..., help="A trim, maneuver or sweep HDF5 file written by "
                                "supercav."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="HDF5 file. Default: "
                                         "<name>.rerun.h5 next to FILE."),
    workers: int = typer.Option(1, min=1, max=256, help="Sweeps: local processes, one chain "
                                "each."),
    overwrite: bool = OverwriteOpt,
    quiet: bool = QuietOpt,
    json_out: bool = JsonOpt,
    dry_run: bool = Flag("--dry-run", help="Check the stored configs and the output, print "
                         "them and the NLPs' sizes, and exit (only the trim is solved)."),
):
    """Compute a stored result again from the resolved configs stored in it."""
    with handled_errors(json_out, "rerun"):

        from supercav_cli import api, results
        from supercav_cli.families import family as family_of

        out = output if output is not None else \
            str(file.with_name(file.stem + ".rerun.h5"))
        stored = results.load_stored_run(file)
        from supercav_cli.io.files import check_output

        if stored.kind == "trim":
            check_output(out, overwrite, result_file=True)
        elif stored.kind != "sweep":  # a sweep checks an existing output itself (sweep/runner)
            check_outputs(out, overwrite)
        else:
            check_output(out, True, result_file=True)
        out = Path(out)
        extra = {"rerun_of": str(file.resolve()), "rerun_of_command_line": stored.command_line,
                 "rerun_of_version": stored.version}
        if stored.kind == "sweep":
            _rerun_sweep(stored, out, workers, overwrite, quiet, json_out, extra, dry_run)
            return
        cfg = stored.cfg
        model = api.build_model(cfg)
        if dry_run and stored.kind == "trim":
            print_trim_dry_run(out, cfg, api.trim_nlp_size(cfg, model), json_out)
            return
        if dry_run:
            print_dry_run(out, cfg, stored.maneuver_config,
                          api.nlp_sizes(cfg, model, stored.maneuver_config,
                                        f"{file}[maneuver_config]"), json_out, source=file)
            return
        if stored.kind == "trim":
            result = api.trim(cfg, model)
            results.write_trim(out, cfg, model, result, command_line(), overwrite, extra)
            if json_out:
                echo_json({"input": str(file), "output": str(out), "kind": "trim",
                           "status": result.status})
            elif not quiet:
                typer.echo(f"trim at {result.speed:g} m/s: {result.status}; wrote {out}")
            return
        mcfg = stored.maneuver_config
        p = family_of(stored.kind).primary
        if not quiet:
            typer.echo(f"rerun of {file}: {stored.kind}, {mcfg.grid.intervals} intervals",
                       err=True)
        try:
            run = api.run_maneuver(cfg, model, mcfg, f"{file}[maneuver_config]",
                                   _progress(quiet, p.unit, p.name))
        except api.ManeuverNotConverged as exc:
            report_not_converged(exc, out, cfg, model, overwrite, json_out)
        finish_run(run, out, cfg, model, overwrite, quiet, json_out, extra, source=file)


def _rerun_sweep(stored, out, workers, overwrite, quiet, json_out, extra, dry_run=False):
    """A sweep output again: its sweep text with the stored resolved configs."""
    import tempfile

    from supercav_cli.progress import SweepProgress
    from supercav_cli.sweep import run_sweep, stored_sweep

    info = stored_sweep(stored.path)
    with tempfile.TemporaryDirectory(prefix="supercav-rerun-") as tmp:
        sweep_file = Path(tmp) / "sweep.yaml"
        sweep_file.write_text(info["sweep"])
        resolved = {"config": info["config"], "maneuver": info["maneuver"]}
        if dry_run:
            _sweep_dry_run(sweep_file, out, False, overwrite, json_out, resolved, stored.path)
            return
        with SweepProgress(quiet) as progress:
            rows, wall = run_sweep(sweep_file, out, workers, None, False, overwrite,
                                   command_line(), progress.case,
                                   resolved=resolved, extra=extra, on_start=progress.start,
                                   on_stage=progress.stage)
    _report_sweep(rows, out, wall, quiet, json_out, source=stored.path,
                  head=f"rerun of {stored.path}: "
                  f"{len(rows)} cases")


@app.command()
def plot(
    file: Path = typer.Argument(..., help="A maneuver or sweep HDF5 file written by supercav."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", help="Folder for the "
                                          "figures. Default: the folder of FILE."),
    fmt: str = typer.Option("png", "--format", help="png, svg or pdf."),
    overwrite: bool = Flag("--overwrite", help="Replace existing figure files."),
    quiet: bool = QuietOpt,
):
    """Figures of a maneuver or a sweep (the paper's Fig. 7-20).

    Trajectory, controls, states, Euler angles, alpha_p, fin immersions; for a sweep also the
    family summary. A maneuver file is flown with its stored controls first, as `supercav
    verify` flies it (the flown figure shows that flight); a sweep's cases are checked for NaN
    or Inf. If verify would not accept the file (NaN or Inf in the plan, controls that no
    longer fly it, stored configs it cannot read), the figures are still written, showing the
    file as stored, verify's message is printed as a warning, and the exit code is 5."""
    with handled_errors():
        from supercav_cli.plot.render import plot_file

        start = time.perf_counter()
        paths, problem = plot_file(file, output, fmt, overwrite)
        if not quiet:
            for path in paths:
                typer.echo(f"wrote {path}")
            typer.echo(f"{len(paths)} figures ({time.perf_counter() - start:.1f} s)")
        if problem is not None:
            typer.echo(f"supercav: warning: {problem}", err=True)
            raise typer.Exit(EXIT_NOT_VERIFIED)


@app.command()
def report(
    output: Path = typer.Option(Path("outputs/report"), "--output", "-o", help="Report "
                                "folder: <sweep>.h5, figures/, report.md."),
    workers: int = typer.Option(1, min=1, help="Local processes per sweep, one chain each."),
    sweeps: Optional[Path] = typer.Option(None, "--sweeps", help="Folder of sweep YAML files "
                                          "to run instead of the shipped paper sweeps "
                                          "(configs/sweeps/)."),
    resume: bool = Flag("--resume", help="Keep the sweeps already solved in the folder "
                                "(complete unfinished ones), redraw the figures that are out "
                                "of date, rewrite the report."),
    overwrite: bool = Flag("--overwrite", help="Replace the content of an existing report "
                                   "folder."),
    physics: bool = typer.Option(True, "--physics/--no-physics", help="Also run the shipped "
                                 "cavity-physics variants (ventilated cavity, planing dive) "
                                 "and show them beside the paper's cases (with the shipped "
                                 "sweeps only)."),
    fly_runs: int = typer.Option(20, "--fly-runs", min=0, max=100_000, help="Fly the 50 m "
                                 "dive, the 90 deg turn and the 90 deg intercept this many "
                                 "times in --fly-scenario, open loop, with the LQR and "
                                 "with lqr-water (supercav fly); 0: no fly section."),
    fly_scenario: str = typer.Option("dispersed.yaml", "--fly-scenario", help="Scenario "
                                     "YAML of the fly section (a shipped name works from any "
                                     "folder)."),
    fly_margin: bool = typer.Option(True, "--fly-margin/--no-fly-margin", help="Also plan "
                                    "each flown maneuver with an actuator margin (as a plan "
                                    "meant to be tracked is) and fly it the same way."),
    design: Optional[Path] = typer.Option(None, "--design", help="A result file of supercav "
                                          "design: a section with the baseline against the "
                                          "optimal vehicle (variables, slopes, durations, "
                                          "Monte Carlo odds, figures)."),
    figures: bool = typer.Option(True, "--figures/--no-figures", help="Draw the figures "
                                 "(figures/*.png) and show them in report.md; --no-figures: "
                                 "the tables and the claims' verdicts only (a tenth faster)."),
    quiet: bool = QuietOpt,
    dry_run: bool = Flag("--dry-run", help="Check every sweep and the folder, list the sweeps "
                         "and their cases, and exit (nothing solved or written)."),
):
    """Run the paper's sweeps; write figures and report.md checking the paper's claims.

    Each claim of the paper's section 4 is checked against the solved data; the cavity-
    physics variants (docs/cavity-physics.md) are shown beside the paper's cases."""
    with handled_errors():
        from supercav_cli.plot.report import run_report

        if dry_run:
            from supercav_cli.plot.report.running import planned_sweeps

            planned = planned_sweeps(output, sweeps, resume, overwrite, physics, check=True)
            if fly_runs:
                from supercav_cli.config.loader import load_scenario

                load_scenario(fly_scenario)
            if design is not None:
                from supercav_cli.plot.report.running import read_design_result

                read_design_result(design)
            typer.echo(f"# dry run: nothing solved, nothing written (the report would be "
                       f"{output / 'report.md'})")
            from supercav_cli.tables import plural

            for name, path, sweep, _ in planned:
                typer.echo(f"{name}: {sweep.family} over {sweep.parameter}, "
                           f"{plural(len(sweep.cases()), 'case')} in "
                           f"{plural(len(sweep.chains), 'chain')} ({path})")
            total = sum(len(s.cases()) for _, _, s, _ in planned)
            typer.echo(f"# {len(planned)} sweeps, {total} cases"
                       + (f"; the dive, turn and intercept flown {fly_runs} times in "
                          f"{fly_scenario}" if fly_runs else ""))
            return

        def progress(message):
            if not quiet:
                typer.echo(message, err=True)

        result = run_report(output, workers=workers, sweeps_dir=sweeps, resume=resume,
                            overwrite=overwrite, command_line=command_line(),
                            progress=progress, physics=physics, fly_runs=fly_runs,
                            fly_scenario=fly_scenario, fly_margin=fly_margin, draw=figures,
                            design=design)
        if not quiet:
            for claim in result["claims"]:
                typer.echo(f"  [{claim['verdict']:<8}] {claim['claim']}")
            typer.echo(f"wrote {result['report']} ({result['wall_time_s']:.1f} s)")
        if not result["converged"]:
            fail("not every case converged; the report says which", EXIT_NO_SOLUTION)


@app.command()
def design(
    file: str = typer.Argument(..., help="Design YAML: the vehicle numbers to optimize, the "
                               "mission, the objective and constraints (a shipped name such "
                               "as example.yaml works from any folder; `supercav schema "
                               "design` has every key)."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="HDF5 file. Default: "
                                         "outputs/<design stem>-design.h5; the optimal model "
                                         "config is written beside it as <stem>.config.yaml."),
    workers: int = typer.Option(1, "--workers", min=1, max=64, help="Local processes: the "
                                "legs' re-solves side by side, and the Monte Carlo runs."),
    resume: bool = Flag("--resume", help="Reuse the designs an interrupted run of the same "
                        "inputs evaluated (kept in <output stem>.journal.jsonl): the "
                        "baseline is solved again, the optimizer replays the kept designs "
                        "and solves only the new ones."),
    overwrite: bool = OverwriteOpt,
    quiet: bool = QuietOpt,
    json_out: bool = JsonOpt,
    dry_run: bool = Flag("--dry-run", help="Check the design file, its maneuvers, that every "
                         "bound still trims, and the outputs; print the variables and exit "
                         "(no maneuver solved)."),
):
    """Optimize the vehicle's numbers together with its maneuvers (docs/design.md).

    Every leg of the mission is solved for the baseline, then the outer loop moves the
    variables, re-solving every trim and leg warm at each step; the optimal vehicle's legs are
    solved and flown as single maneuvers and written with the baseline's for comparison."""
    with handled_errors(json_out, "design"):
        from supercav_cli.design import run as design_run
        from supercav_cli.design.optimize import DesignFailed
        from supercav_cli.design.variables import optimal_config_text
        from supercav_cli.io.files import check_output, write_text
        from supercav_cli.results.design import write_design

        mission, path = design_run.load_mission(file, workers)
        out = Path(output) if output is not None else \
            Path("outputs") / f"{Path(path).stem}-design.h5"
        check_output(out, overwrite, result_file=True)
        config_out = out.with_suffix(".config.yaml")
        check_output(config_out, overwrite)
        design_run.check_bounds(mission)
        if dry_run:
            _design_dry_run(mission, path, out, config_out, json_out)
            return

        def tell(k, values, ev):
            if not quiet and not json_out:
                shown = ", ".join(f"{v:.6g}" for v in values)
                typer.echo(f"[{k}] J = {ev.objective:.6f} s at ({shown})", err=True)

        from supercav_cli.design.journal import Journal, inputs_key, journal_path

        journal = Journal(journal_path(out), inputs_key(mission))
        try:
            result = design_run.solve(mission, path, tell, journal, resume)
        except DesignFailed as exc:
            fail(str(exc), EXIT_NO_SOLUTION)
        write_design(out, result, mission, command_line(), overwrite)
        write_text(config_out, optimal_config_text(result, mission.variables, path), overwrite)
        journal.remove()  # the result is written: nothing left to resume
        _report_design(result, mission, path, out, config_out, quiet, json_out)


def _design_dry_run(mission, path, out, config_out, json_out):
    """What `supercav design --dry-run` prints: the variables at the start, the legs."""
    from supercav_cli.config.loader import dump_yaml
    from supercav_cli.design.run import start_values

    rows = [{"key": v.key, "baseline": float(b), "min": v.min, "max": v.max}
            for v, b in zip(mission.variables, start_values(mission))]
    if json_out:
        echo_json({"input": str(path), "output": str(out), "dry_run": True,
                   "variables": rows, "legs": [leg.name for leg in mission.legs]})
        return
    typer.echo(f"design {path}: {len(rows)} variables, legs "
               f"{', '.join(leg.name for leg in mission.legs)}")
    typer.echo(dump_yaml({"variables": rows}).rstrip())
    typer.echo(f"would write {out} and {config_out}")


def _report_design(result, mission, path, out, config_out, quiet, json_out):
    """What `supercav design` prints at the end, and its exit code (3: the optimizer did not
    converge, 5: an optimal leg does not fly; the files are written either way)."""
    from supercav_cli.design import summary as design_summary

    verified = all(leg.verified for leg in result.optimum.legs)
    code = 0 if result.success and verified else \
        EXIT_NO_SOLUTION if not result.success else EXIT_NOT_VERIFIED
    if json_out:
        echo_json({"input": str(path), "output": str(out), "config": str(config_out),
                   **design_summary.summary(result, mission)}, code)
    elif not quiet:
        typer.echo("\n".join(design_summary.lines(result, mission)))
        typer.echo(f"wrote {out} and {config_out}")
    if code:
        if not json_out:
            why = (f"the optimizer did not converge ({result.status}, {result.iterations} "
                   f"iterations)" if not result.success else
                   "an optimal leg converged but does not fly")
            typer.echo(f"supercav: error: {why}; the best design is written to {out}, "
                       f"flagged converged = false", err=True)
        raise typer.Exit(code)


@app.command()
def verify(
    file: Path = typer.Argument(..., help="A maneuver HDF5 file written by supercav."),
    tol: float = typer.Option(1e-9, help="Integrator tolerance (relative and absolute), "
                              "0 < TOL <= 1e-3."),
    json_out: bool = Flag("--json", help="Print the figures as JSON."),
    plot: bool = Flag("--plot", help="Draw this flight over the plan: <FILE stem>-verified.png "
                      "in the folder of FILE (or --output)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o",
                                          help="Folder for the --plot figure."),
    overwrite: bool = Flag("--overwrite", help="Replace an existing --plot figure."),
):
    """Fly a stored maneuver with its stored controls and check it against its tolerances.

    The re-simulation (CVODES) starts from the stored initial state; the maneuver's end
    condition must be met too. Exit code 5 if the plan does not fly."""
    with handled_errors(json_out, "verify"):
        import math

        from supercav_cli import results
        from supercav_cli.errors import ConfigError

        if not (math.isfinite(tol) and 0 < tol <= 1e-3):
            raise ConfigError(f"--tol: {tol:g} is outside (0, 1e-3] (allowed: a relative and "
                              f"absolute integrator tolerance, e.g. 1e-9)")
        figure_path = None
        if plot:
            from supercav_cli.plot.render import check_targets

            folder = output if output is not None else Path(file).parent
            figure_path = Path(folder) / f"{Path(file).stem}-verified.png"
            check_targets([figure_path], overwrite)
        check = results.verify_file(file, tol)
        figures = check.as_dict()
        if figure_path is not None:
            from supercav_cli.plot.figures import figure_flown
            from supercav_cli.plot.render import make_dir, save_figure
            from supercav_cli.results.plot_data import read_result

            case = read_result(file)
            from supercav_cli.model.states import STATE

            case["flown"] = {n: check.states[:, i] for i, n in enumerate(STATE.names)}
            make_dir(figure_path.parent)
            save_figure(figure_flown([case]), figure_path, "png", overwrite)
        if json_out:
            # the same object as a maneuver's "verification" (results.maneuver_summary)
            echo_json({"input": str(file), "output": None if figure_path is None else
                       str(figure_path), **figures, "failures": check.failures()},
                      0 if check.verified else EXIT_NOT_VERIFIED)
        else:
            t = check.tolerances
            typer.echo(f"{file} flown with its stored controls (CVODES, tol {tol:g}):")
            for label, attr, key, unit in check.ERRORS:
                typer.echo(f"  {label + ' error':<22s} {getattr(check, attr):10.4g} {unit:<5s}"
                           f" (tolerance {getattr(t, key):g})")
            if check.end is not None:
                typer.echo(f"  {check.end.text()}")
            for p in check.path:
                bound = "at most" if p.upper else "at least"
                typer.echo(f"  flown {p.name} {p.value:.4g} {p.unit} ({bound} {p.limit:.4g}): "
                           f"{'kept' if p.ok else 'BROKEN'}")
            typer.echo(f"  |q| drift of the plan {check.quaternion_norm_drift:10.3g}")
            typer.echo("verified: the plan flies" if check.verified else
                       f"NOT VERIFIED: {'; '.join(check.failures())}")
            if figure_path is not None:
                typer.echo(f"wrote {figure_path}")
        if not check.verified:
            raise typer.Exit(EXIT_NOT_VERIFIED)


def fly_summary_lines(plan, runs, scenario_name, wall, summaries):
    """The lines `supercav fly` prints: one table row per controller (its columns as wide as
    their numbers), then the re-planning figures of a replan controller."""
    from supercav_cli.tables import number, plural, table

    first = next(iter(summaries.values()))
    unit = first["end_unit"]
    lines = [f"{plan} flown {plural(runs, 'time')} in {scenario_name} ({wall:.1f} s); "
             f"{first['end_condition']} allowed {number(first['end_limit'])} {unit}:"]
    cells = [[c, f"{s['successes']}/{s['runs']}", number(100 * s["success_rate"], ".1f"),
              f"{number(100 * s['wilson_low'], '.1f')}-{number(100 * s['wilson_high'], '.1f')}",
              number(s["mean_miss"], ".3g"), number(s["p95_miss"], ".3g"),
              number(s["worst_miss"], ".3g"), number(1000 * s["worst_clearance"], ".1f")]
             for c, s in summaries.items()]
    lines += table(("controller", "success", "rate [%]", "95 % interval [%]", f"mean [{unit}]",
                    f"95th pct. [{unit}]", f"worst [{unit}]", "min clearance [mm]"),
                   cells, "<>>>>>>>", indent="  ")
    for c, s in summaries.items():
        if "replan_rate_hz" in s:
            lines.append(f"  {c}: re-planning {number(s['replan_rate_hz'], '.2f')} Hz achieved, "
                         f"{plural(s['replan_solves'], 'solve')} (median "
                         f"{number(1000 * s['solve_time_median'], '.0f')} ms, 95th percentile "
                         f"{number(1000 * s['solve_time_p95'], '.0f')} ms), late "
                         f"{number(100 * s['late_share'], '.0f')} %, failed "
                         f"{number(100 * s['failed_share'], '.0f')} %")
    return lines


def _sweep_case(path, case):
    """The group name of ``case`` in the sweep file ``path`` (ConfigError: not a sweep file,
    or no such case)."""
    from supercav_cli import results
    from supercav_cli.errors import ConfigError
    from supercav_cli.results.sweep import resolve_case

    if results.load_stored_run(path).kind != "sweep":
        raise ConfigError(f"{path}: --case {case}: not a sweep file (allowed: --case with a "
                          f"file of supercav sweep)")
    return resolve_case(path, case)


def _case_plan(path, name, out, overwrite, resume, dry_run):
    """(plan file, fly.study.Plan) of case ``name`` of the sweep ``path`` for the fly output
    ``out``: the file ``<out stem>.plan.h5``, written now (kept as it is by --resume, whose
    runs were flown from it); a dry run writes nothing (the case read from a temporary
    copy)."""
    import tempfile

    from supercav_cli.fly.study import load_plan
    from supercav_cli.io.files import check_output
    from supercav_cli.results.sweep import write_case_as_maneuver

    target = out.with_name(f"{out.stem}.plan.h5")
    if resume and target.exists():
        return target, load_plan(target)
    check_output(target, overwrite, "the plan of --case", result_file=True)
    if dry_run:
        with tempfile.TemporaryDirectory(prefix="supercav-fly-case-") as tmp:
            copy = write_case_as_maneuver(path, name, Path(tmp) / target.name, command_line())
            return target, load_plan(copy)
    write_case_as_maneuver(path, name, target, command_line(), overwrite=True)
    return target, load_plan(target)


def _fly_dry_run(plan, plan_obj, out, sc, sc_path, runs, seed, names, json_out):
    """fly --dry-run: what would be flown, and in which worlds."""
    from supercav_cli.config.loader import dump_config
    from supercav_cli.tables import plural

    p = plan_obj.family.primary
    what = {"family": plan_obj.family.name, p.name: plan_obj.value, "unit": p.unit,
            "duration_s": plan_obj.t_final}
    if json_out:
        echo_json({"input": str(plan), "output": str(out), "dry_run": True, "plan": what,
                   "scenario_file": str(sc_path), "runs": runs, "seed": seed,
                   "controllers": names, "scenario": sc.model_dump(mode="json")})
        return
    typer.echo(f"# dry run: nothing flown, nothing written (the output would be {out})")
    typer.echo(f"# {plan}: {plan_obj.family.name} to {p.name} {plan_obj.value:g} {p.unit}, "
               f"T = {plan_obj.t_final:.4f} s")
    typer.echo(f"# {plural(runs, 'run')} (seed {seed}), each flown by {', '.join(names)}")
    typer.echo(f"# ---- scenario {sc_path} (resolved) ----")
    typer.echo(dump_config(sc).rstrip())


@app.command()
def fly(
    plan: Path = typer.Argument(..., help="A maneuver HDF5 file written by supercav (dive, "
                                "turn, track, climb), or a sweep file with --case."),
    case: Optional[str] = typer.Option(None, "--case", help="With a sweep file: the case to "
                                       "fly, by name (case_003) or swept value (90); it is "
                                       "written beside the output as <output stem>.plan.h5, "
                                       "the plan the fly file names."),
    scenario: Optional[str] = typer.Option(None, "--scenario", "-s", help="Scenario YAML: "
                                           "the truth model's dispersions, current, actuators, "
                                           "sensors, LQR weights (a shipped name such as "
                                           "dispersed.yaml works from any folder). Default: "
                                           "the shipped configs/scenarios/nominal.yaml."),
    controller: Optional[List[str]] = typer.Option(None, "--controller", help="open-loop, lqr, "
                                                   "lqr-water (the LQR against the water, the "
                                                   "current estimated) or replan; repeat for "
                                                   "several (they fly the same worlds). "
                                                   "Default: open-loop and lqr."),
    runs: Optional[int] = typer.Option(None, "--runs", help="Number of runs. Default: the "
                                       "scenario's runs."),
    seed: int = typer.Option(0, "--seed", help="Run k's world depends only on (seed, k)."),
    workers: int = typer.Option(1, "--workers", help="Local processes."),
    scheduler: Optional[str] = typer.Option(None, help="Dask scheduler address, e.g. "
                                            "tcp://host:8786: the runs as tasks on a cluster "
                                            "(needs pip install 'supercav\\[dask]'; the "
                                            "workers read PLAN by its absolute path)."),
    connect_timeout: float = typer.Option(10.0, min=0.1, max=600.0, help="Seconds to wait "
                                          "for the Dask scheduler before giving up."),
    output: Optional[str] = typer.Option(None, "--output", "-o", help="HDF5 file. Default: "
                                         "outputs/<plan stem>-fly.h5."),
    overwrite: bool = OverwriteOpt,
    resume: bool = Flag("--resume", help="Keep the runs an interrupted study of the same "
                        "plan, scenario, seed and controllers left in <output>.parts/ and fly "
                        "only the others."),
    quiet: bool = QuietOpt,
    json_out: bool = JsonOpt,
    dry_run: bool = Flag("--dry-run", help="Check the plan, the scenario, the controllers and "
                         "the output; print the plan and the resolved scenario, and exit "
                         "(nothing flown; a --scheduler is not contacted)."),
):
    """Fly a stored plan many times in a perturbed world, open loop and with a tracker.

    Each run draws its truth model, current, start and sensor errors from the scenario; every
    controller flies the same worlds. Success is the maneuver's end condition on the flight
    in the truth model; the summary gives the success rate with its 95 % Wilson interval."""
    with handled_errors(json_out, "fly"):
        from supercav_cli.config.loader import load_scenario
        from supercav_cli.fly.study import load_plan
        from supercav_cli.io.files import check_output

        sc, sc_path = load_scenario(scenario)
        names = _fly_controllers(controller)
        n = sc.runs if runs is None else runs
        _check_fly_counts(n, workers)
        stem = Path(plan).stem
        name = None
        if case is not None:
            name = _sweep_case(plan, case)
            stem = f"{stem}-{name}"
        out = Path(output) if output is not None else Path("outputs") / f"{stem}-fly.h5"
        check_output(out, overwrite, result_file=True)
        if name is not None:  # the case as a maneuver file of its own, beside the output
            plan, plan_obj = _case_plan(plan, name, out, overwrite, resume, dry_run)
        else:
            plan_obj = load_plan(plan)
        if dry_run:
            _fly_dry_run(plan, plan_obj, out, sc, sc_path, n, seed, names, json_out)
            return
        client = None
        if scheduler:  # connected before anything is written
            from supercav_cli.sweep.runner import dask_client

            client = dask_client(scheduler, connect_timeout)
        summaries, wall = _fly_study(plan, plan_obj, out, sc, names, n, seed, workers, client,
                                     resume, overwrite, tell=not quiet and not json_out)
        _report_fly(plan, out, sc_path, n, seed, wall, summaries, quiet, json_out)


def _report_fly(plan, out, sc_path, runs, seed, wall, summaries, quiet, json_out):
    """What `supercav fly` prints at the end: one JSON object, or the summary table."""
    if json_out:
        echo_json({"input": str(plan), "output": str(out), "scenario": str(sc_path),
                   "runs": runs, "seed": seed, "wall_time_s": wall, "controllers": summaries})
    elif not quiet:
        typer.echo("\n".join(fly_summary_lines(plan, runs, sc_path.name, wall, summaries)))
        typer.echo(f"wrote {out}")


def _fly_controllers(controller):
    """The --controller names, each once in the order given (default: open-loop and lqr)."""
    from supercav_cli.config.scenario import CONTROLLERS
    from supercav_cli.errors import ConfigError

    names = list(dict.fromkeys(controller or ("open-loop", "lqr")))
    for name in names:
        if name not in CONTROLLERS:
            raise ConfigError(f"--controller: unknown controller '{name}' (allowed: "
                              f"{', '.join(CONTROLLERS)})")
    return names


def _check_fly_counts(runs, workers):
    """--runs and --workers within their ranges."""
    from supercav_cli.errors import ConfigError

    if not 1 <= runs <= 100000:
        raise ConfigError(f"--runs: {runs} is outside [1, 100000]")
    if not 1 <= workers <= 64:
        raise ConfigError(f"--workers: {workers} is outside [1, 64]")


def _fly_study(plan, plan_obj, out, sc, names, runs, seed, workers, client, resume,
               overwrite, tell):
    """Fly the study and write it to ``out``: every run saved as a part as it ends (so that
    --resume keeps it), the parts removed once the output holds them all. ``tell``: the
    progress on stderr. Returns ({controller: summary}, wall time s)."""
    from supercav_cli.config.loader import dump_config
    from supercav_cli.fly import store
    from supercav_cli.fly.errors import ERROR_NAMES
    from supercav_cli.fly.study import run_study, stored_gains, summary
    from supercav_cli.results import fly as fly_file

    scenario_yaml = dump_config(sc, width=80)
    parts = store.RunParts(out, {"plan": str(Path(plan).resolve()),
                                 "plan_digest": store.digest(plan),
                                 "scenario": scenario_yaml, "seed": seed,
                                 "controllers": names})
    kept = {k: r for k, r in parts.open(resume).items() if k < runs}
    if kept and tell:
        typer.echo(f"resume: {len(kept)} of {runs} runs kept from {parts.folder}", err=True)
    start = time.perf_counter()
    finished = list(kept)

    def progress(k, result):
        parts.save(k, result)
        finished.append(k)
        if tell:
            figures = ", ".join(f"{c} {r.end_value:.3g} {r.extra.get('end_unit', '')}"
                                f"{'' if r.success else ' MISSED'}"
                                for c, r in result.items())
            typer.echo(f"[{len(finished)}/{runs}] run {k}: {figures}", err=True)

    results = run_study(plan, scenario_yaml, names, runs, seed, workers, progress, kept,
                        client)
    summaries = {c: summary(rs) for c, rs in results.items()}
    wall = time.perf_counter() - start
    fly_file.write_study(out, plan, plan_obj, scenario_yaml, seed, results, summaries,
                         command_line(), overwrite, stored_gains(plan_obj, sc, names),
                         ERROR_NAMES)
    parts.remove()  # the output holds every run now
    return summaries, wall


configs_app = typer.Typer(help="List the shipped configs with their descriptions; `configs "
                          "copy NAME` copies one here to edit.", invoke_without_command=True)
app.add_typer(configs_app, name="configs")


@configs_app.callback()
def configs(ctx: typer.Context):
    """List the shipped model, maneuver, sweep and scenario files with their descriptions.

    A name as listed works from any folder (-c delayed.yaml, -m paper/dive.yaml, supercav
    sweep dives); `supercav configs copy NAME` copies one here to edit."""
    if ctx.invoked_subcommand is not None:
        return
    with handled_errors():
        from supercav_cli.config.catalog import shipped_configs

        for heading, entries in shipped_configs():
            typer.echo(f"{heading}:")
            width = max(len(e.name) for e in entries)
            for e in entries:
                typer.echo(f"  {e.name:<{width}}  {e.description}")
        typer.echo("Copy one to edit: supercav configs copy NAME; its JSON Schema: supercav "
                   "schema KIND.")


@configs_app.command("copy")
def configs_copy(
    name: str = typer.Argument(..., help="A shipped config as `supercav configs` lists it "
                               "(dive.yaml, paper/dive.yaml; .yaml may be left out)."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", help="Where to write it. "
                                          "Default: its file name in the current folder."),
    overwrite: bool = Flag("--overwrite", help="Replace an existing file."),
    quiet: bool = Flag("--quiet", "-q", help="Print nothing on success."),
):
    """Copy a shipped config into the current folder to edit.

    The copy's schema line names the installed JSON Schema, so an editor with a YAML
    language server still completes its keys and shows units and ranges."""
    with handled_errors():
        from supercav_cli.config.catalog import copy_config

        entry, path = copy_config(name, output, overwrite)
        if not quiet:
            typer.echo(f"wrote {path} (a copy of the shipped {entry.path})")


@app.command()
def schema(
    kind: Optional[str] = typer.Argument(None, help="model, vehicle, environment, fin-table, "
                                         "maneuver-<family> (maneuver-dive, ...), sweep or "
                                         "scenario. Without it: the kinds are listed."),
):
    """Print the JSON Schema of a kind of config file (generated from its validation model).

    The shipped YAML files name theirs in their first lines (# yaml-language-server:
    $schema=...), so an editor completes keys and shows units and ranges."""
    with handled_errors():
        import difflib

        from supercav_cli.config.json_schemas import kinds, schema_text
        from supercav_cli.errors import ConfigError

        known = kinds()
        if kind is None:
            width = max(map(len, known))
            for name, what in known.items():
                typer.echo(f"  {name:<{width}}  {what}")
            return
        if kind not in known:
            hint = difflib.get_close_matches(kind, list(known), n=1)
            raise ConfigError(f"KIND: unknown kind '{kind}' ("
                              f"{f'did you mean {hint[0]!r}?; ' if hint else ''}allowed: "
                              f"{', '.join(known)})")
        typer.echo(schema_text(kind), nl=False)


def main():
    """Console entry: SIGINT/SIGTERM end the run with a one-line message and 128 + signal."""
    from supercav_cli import interrupt

    interrupt.install()
    try:
        app()
    except (interrupt.Interrupted, KeyboardInterrupt) as exc:  # outside a command's body
        exit_interrupted(exc)
