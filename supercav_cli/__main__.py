"""``python -m supercav_cli`` and the ``supercav`` console script.

The signal handlers are installed before the command line (Typer, CasADi, h5py) is imported,
so a SIGTERM or Ctrl-C during start-up also ends with the one-line message and 128 + signal.
"""

from supercav_cli import interrupt


def main():
    interrupt.install()
    try:
        from supercav_cli.cli import main as cli_main
    except (interrupt.Interrupted, KeyboardInterrupt) as exc:
        code = exc.exit_code if isinstance(exc, interrupt.Interrupted) else 130
        name = exc.name if isinstance(exc, interrupt.Interrupted) else "SIGINT"
        import sys

        sys.stderr.write(f"supercav: error: interrupted ({name}); no output was written\n")
        raise SystemExit(code) from None
    try:
        cli_main()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    else:
        code = 0
    # Leave without the interpreter's finalization: the work is done and every file is
    # closed, but finalization restores the default signal handlers before it joins worker
    # pools and tears CasADi down, so a SIGTERM in that window killed a finished sweep with
    # -15 instead of 0/143 (measured, --workers 2).
    import os
    import sys

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


if __name__ == "__main__":
    main()
