"""``python -m supercav_cli`` and the ``supercav`` console script.

The signal handlers are installed before the command line (Typer, CasADi, h5py) is imported,
so a SIGTERM or Ctrl-C during start-up also ends with the one-line message and 128 + signal.
"""

from supercav_cli import interrupt


def main():
    interrupt.install()
    try:
        from supercav_cli.cli import exit_interrupted, main as cli_main
    except (interrupt.Interrupted, KeyboardInterrupt) as exc:
        code = exc.exit_code if isinstance(exc, interrupt.Interrupted) else 130
        name = exc.name if isinstance(exc, interrupt.Interrupted) else "SIGINT"
        import sys

        sys.stderr.write(f"supercav: error: interrupted ({name}); no output was written\n")
        raise SystemExit(code) from None
    cli_main()


if __name__ == "__main__":
    main()
