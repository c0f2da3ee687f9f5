"""Entry point of the ``windpath`` command.

Commands parse their options, call the library and write files; they hold no planning logic.
A :class:`~windpath.errors.WindpathError` (or a click usage error) becomes one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import atexit
import importlib
import os
import sys
import threading

import click

from windpath.errors import WindpathError

#: command name -> (module under windpath.cli, attribute)
COMMAND_NAMES: dict[str, tuple[str, str]] = {
    "paper": ("paper", "paper"),
    "run": ("run", "run"),
    "export-mdp": ("export", "export_mdp"),
    "validate": ("validate", "validate"),
    "wind": ("wind_info", "wind"),
    "plan": ("plan", "plan"),
}


class _Group(click.Group):
    """Loads a command's module only when that command runs, and maps user errors to exit status 2.

    ``windpath plan`` thus never imports the paper workflow, its pyplot figures or Zermelo's
    solver (scipy.integrate); ``windpath --help`` imports every command to list its help.
    """

    def list_commands(self, ctx) -> list[str]:
        return sorted(COMMAND_NAMES)

    def get_command(self, ctx, cmd_name):
        if cmd_name not in COMMAND_NAMES:
            return None
        module, attr = COMMAND_NAMES[cmd_name]
        return getattr(importlib.import_module(f"windpath.cli.{module}"), attr)

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except WindpathError as err:
            click.echo(f"windpath: error: {err}", err=True)
            ctx.exit(2)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="windpath")
def cli() -> None:
    """Plan energy- and time-optimal routes through uncertain wind with MDPs."""


def run(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        # without standalone mode click returns the status of ctx.exit() instead of raising
        status = cli.main(args=argv, prog_name="windpath", standalone_mode=False)
        return status if isinstance(status, int) else 0
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.Abort:
        click.echo("windpath: aborted", err=True)
        return 1
    except click.ClickException as exc:
        click.echo(f"windpath: error: {exc.format_message()}", err=True)
        return 2


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Without ``argv`` — the ``windpath`` command itself — the process ends here once the command
    is done (:func:`exit_without_teardown`); with ``argv`` it returns, for callers in Python.
    """
    status = run(argv)
    if argv is None:
        exit_without_teardown(status)
    return status


def exit_without_teardown(status: int) -> None:
    """End the process after the atexit handlers and a flush of stdout / stderr, but skip the
    interpreter's teardown of every module, which only frees memory the system frees anyway:
    with numpy, numba, scipy, xarray, matplotlib and folium loaded it takes 0.3–0.4 s of CPU,
    a quarter of a small plan.  Returns (and lets Python exit normally) while another Python
    thread still runs, since a normal exit would wait for it.
    """
    if threading.active_count() > 1:
        return
    atexit._run_exitfuncs()  # logging, multiprocessing, weakref.finalize: everything registered
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed or broken pipe: nothing more can be said
            pass
    os._exit(status)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
