"""Entry point of the ``windpath`` command.

Commands parse their options, call the library and write files; they hold no planning logic.
What reaches the user is always one line on stderr, never a traceback:

* a :class:`~windpath.errors.WindpathError` or a click usage error: ``windpath: error: ...``,
  exit status 2;
* running out of memory: one line saying what was running, exit status 2;
* any other exception (a bug): ``windpath CMD: internal error while DOING: Type: message``
  naming a file in the system temp folder with the full traceback, exit status 1 (``--debug``
  prints the traceback instead);
* Ctrl-C: ``windpath CMD: interrupted``, exit status 130, after the command's own clean-up ran;
  a command writing an output folder says ``windpath: stopped by SIGINT; no output was written``
  (:mod:`windpath.outputs.outdir`), and so does every command stopped by SIGINT, SIGTERM or
  SIGHUP before it began (while its modules load, most of a second), status 128 + the signal.

Warnings of numpy, xarray, cfgrib, dask and the like, and their log records, are kept out of
the terminal (``--debug`` shows them); they go into the traceback file of a crash.
"""

from __future__ import annotations

import atexit
import contextlib
import datetime as _dt
import importlib
import logging
import os
import platform
import signal
import sys
import tempfile
import threading
import traceback
import warnings

import click

from windpath._version import __version__
from windpath.errors import WindpathError

__all__ = ["cli", "main", "run", "activity_of", "one_line"]

#: command name -> (module under windpath.cli, attribute)
COMMAND_NAMES: dict[str, tuple[str, str]] = {
    "paper": ("paper", "paper"),
    "run": ("run", "run"),
    "export-mdp": ("export", "export_mdp"),
    "validate": ("validate", "validate"),
    "wind": ("wind_info", "wind"),
    "plan": ("plan", "plan"),
}

#: what a command is doing while a frame of windpath.<first part> runs (the deepest such frame
#: of a traceback names it); old flat modules and the stage folders alike
ACTIVITIES: dict[str, str] = {
    # the longest matching prefix of the module's name (after "windpath.") wins
    "solvers": "solving the MDP",
    "solvers.time_expanded": "solving the time-varying MDP",
    "objectives": "building the MDP",
    "objectives.heading": "solving the heading MDP",
    "objectives.heading_levels": "solving the heading MDP over levels",
    "mdp": "building the MDP",
    "paths": "extracting the path",
    "paths.robust": "planning the robust path",
    "paths.smoothing": "smoothing the path",
    "paths.refine": "refining the route",
    "paths.waypoints": "choosing the waypoints",
    "paths.baselines": "comparing the planners",
    "evaluation": "evaluating the path",
    "evaluation.simulation": "simulating flights",
    "evaluation.zermelo": "running the validation cases",
    "inputs": "reading the input files",
    "inputs.mission": "reading the mission",
    "inputs.schema": "reading the mission",
    "inputs.nofly": "reading the no-fly zones",
    "wind": "preparing the wind field",
    "wind.scenarios": "setting up the scenario",
    "vehicle": "setting up the vehicle",
    "outputs": "writing the output files",
    "outputs.figures": "drawing the figures",
    "outputs.report": "writing the report",
    "outputs.paper_report": "writing the report",
    "outputs.mdp_export": "exporting the MDP",
    "outputs.outdir": "writing the output folder",
    "workflows.compare": "comparing the planners",
    "workflows.validate": "running the validation cases",
    "workflows.distributed": "running the Dask tasks",
}

#: loggers of libraries that print their warnings to the terminal themselves
LIBRARY_LOGGERS = (
    "distributed", "dask", "tornado", "asyncio", "cfgrib", "xarray", "numba", "fsspec",
    "matplotlib", "PIL", "pyproj", "shapely", "jax", "absl", "bokeh", "urllib3",
)
#: longest message of an internal error printed in its one line (the file holds all of it)
MAX_MESSAGE_CHARS = 300


def one_line(text: str, limit: int | None = None) -> str:
    """``text`` with every run of whitespace (newlines included) as one space, cut to ``limit`` characters."""
    flat = " ".join(str(text).split())
    if limit is not None and len(flat) > limit:
        flat = flat[: limit - 1] + "…"
    return flat


def activity_of(err: BaseException) -> str:
    """What the command was doing when ``err`` was raised, from the deepest windpath module in its traceback."""
    doing = "running the command"
    tb = err.__traceback__
    while tb is not None:
        parts = tb.tb_frame.f_globals.get("__name__", "").split(".")
        if parts[0] == "windpath":
            for k in range(len(parts), 1, -1):
                prefix = ".".join(parts[1:k])
                if prefix in ACTIVITIES:
                    doing = ACTIVITIES[prefix]
                    break
        tb = tb.tb_next
    return doing


def _write_traceback(err: BaseException, argv: list[str], captured: list) -> str | None:
    """Write the traceback, the command line and the captured warnings to a temp file; its path (None on failure)."""
    lines = [
        f"windpath {__version__} on Python {platform.python_version()} ({platform.platform()})",
        f"at {_dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds')}",
        f"command: windpath {' '.join(argv)}",
        f"arguments: {argv!r}",
        "",
        *traceback.format_exception(err),
    ]
    if captured:
        lines += ["", f"{len(captured)} warnings and log records before the error (at most 100 shown):"]
        lines += [str(item) for item in captured[:100]]
    try:
        with tempfile.NamedTemporaryFile(
            "w", encoding="utf-8", prefix="windpath-traceback-", suffix=".txt", delete=False
        ) as fh:
            fh.write("\n".join(line.rstrip("\n") for line in lines) + "\n")
            return fh.name
    except OSError:
        return None


class _Capture(logging.Handler):
    """Keeps log records in a list instead of printing them."""

    def __init__(self, sink: list):
        super().__init__(logging.DEBUG)
        self.sink = sink

    def emit(self, record: logging.LogRecord) -> None:
        try:
            self.sink.append(f"log {record.name} {record.levelname}: {record.getMessage()}")
        except Exception:  # a record that cannot format itself is dropped, never raised
            pass


class _Captured:
    """What the libraries said while a command ran: warnings and log records, as text lines."""

    def __init__(self):
        self.records: list[str] = []
        self.warnings: list = []

    def lines(self) -> list[str]:
        shown = [f"warning {w.category.__name__} at {w.filename}:{w.lineno}: {w.message}" for w in self.warnings]
        return shown + self.records


@contextlib.contextmanager
def _quiet_libraries(debug: bool):
    """Keep library warnings and log records off the terminal (yields them as a _Captured) unless ``debug``."""
    captured = _Captured()
    if debug:
        yield captured
        return
    handler = _Capture(captured.records)
    loggers = [logging.getLogger(name) for name in LIBRARY_LOGGERS]
    saved = [(logger.handlers, logger.propagate) for logger in loggers]
    root = logging.getLogger()
    with warnings.catch_warnings(record=True) as caught:
        captured.warnings = caught
        warnings.simplefilter("default")
        root.addHandler(handler)  # also keeps Python's last-resort handler from printing records
        for logger in loggers:  # their own stderr handlers (dask installs one) give way to the capture
            logger.handlers, logger.propagate = [handler], False
        try:
            yield captured
        finally:
            for logger, (handlers, propagate) in zip(loggers, saved):
                logger.handlers, logger.propagate = handlers, propagate
            root.removeHandler(handler)


class _Group(click.Group):
    """Loads the command modules lazily and turns every failure into one line on stderr."""

    def parse_args(self, ctx, args):
        ctx.meta["windpath.argv"] = list(args)  # for the traceback file
        return super().parse_args(ctx, args)

    def resolve_command(self, ctx, args):
        name, command, rest = super().resolve_command(ctx, args)  # imports the command's modules
        _restore_signals()  # the command's own handling takes over (outputs.outdir)
        ctx.meta["windpath.command"] = name
        return name, command, rest

    def list_commands(self, ctx) -> list[str]:
        return sorted(COMMAND_NAMES)

    def get_command(self, ctx, cmd_name):
        # a command's module loads only when that command runs: ``windpath plan`` never imports the
        # paper workflow, its figures or Zermelo's solver
        if cmd_name not in COMMAND_NAMES:
            return None
        module, attr = COMMAND_NAMES[cmd_name]
        return getattr(importlib.import_module(f"windpath.cli.{module}"), attr)

    def invoke(self, ctx):
        debug = bool(ctx.params.get("debug"))
        with _quiet_libraries(debug) as captured:
            try:
                return super().invoke(ctx)
            except (click.exceptions.Exit, click.exceptions.Abort, click.ClickException):
                raise
            except WindpathError as err:
                click.echo(f"windpath: error: {one_line(err)}", err=True)
                ctx.exit(2)
            except KeyboardInterrupt:
                # the output-folder code has cleaned up on its way out; say so once, exit as a shell does
                click.echo(f"windpath{self._command(ctx, ' ')}: interrupted", err=True)
                raise click.exceptions.Exit(130) from None
            except MemoryError as err:
                if debug:
                    traceback.print_exception(err)
                click.echo(
                    f"windpath {self._command(ctx)}: ran out of memory while {activity_of(err)}; "
                    "try a coarser grid or a smaller problem",
                    err=True,
                )
                ctx.exit(2)
            except Exception as err:
                self._report_crash(ctx, err, debug, captured)
                ctx.exit(1)

    @staticmethod
    def _command(ctx, before: str = "") -> str:
        """The command's name (after ``before``), or "" before it is known."""
        name = ctx.meta.get("windpath.command")
        return f"{before}{name}" if name else ""

    def _report_crash(self, ctx, err: Exception, debug: bool, captured: _Captured) -> None:
        command = self._command(ctx)
        summary = f"{type(err).__name__}: {one_line(err, MAX_MESSAGE_CHARS)}".rstrip(": ")
        if debug:
            traceback.print_exception(err)
            where = "the traceback is above"
        else:
            path = _write_traceback(err, ctx.meta.get("windpath.argv", sys.argv[1:]), captured.lines())
            rerun = f"'windpath --debug {command} ...' prints it"
            where = f"full traceback in {path} ({rerun})" if path else f"no traceback file could be written; {rerun}"
        click.echo(
            f"windpath {command}: internal error while {activity_of(err)}: {summary}; {where}; please report it",
            err=True,
        )


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(version=__version__, prog_name="windpath")
@click.option("--debug", is_flag=True, help="Print full tracebacks and library warnings instead of one line.")
def cli(debug: bool) -> None:
    """Plan energy- and time-optimal routes through uncertain wind with MDPs."""


class _Stopped(BaseException):
    """A terminal signal that came before the command began (:func:`_stop_on_signals`)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = int(signum)


#: the signals a run stops on with one line (as outputs.outdir's), and their handlers before it
_EARLY_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")
_replaced: dict[int, object] = {}


def _stop(signum, frame) -> None:
    raise _Stopped(signum)


def _stop_on_signals() -> None:
    """Until the command's modules are loaded (:meth:`_Group.resolve_command`), SIGINT, SIGTERM
    and SIGHUP end the run with one line instead of a silent death or a KeyboardInterrupt inside
    an import.  Signals ignored on entry (``nohup``) stay ignored; off the main thread nothing is
    installed."""
    if threading.current_thread() is not threading.main_thread():
        return
    for name in _EARLY_SIGNALS:
        sig = getattr(signal, name, None)
        previous = None if sig is None else signal.getsignal(sig)
        if previous is None or previous is signal.SIG_IGN:
            continue
        signal.signal(sig, _stop)
        _replaced[sig] = previous


def _restore_signals() -> None:
    while _replaced:
        sig, previous = _replaced.popitem()
        signal.signal(sig, previous)


def run(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    _stop_on_signals()
    try:
        return _run(argv)
    except _Stopped as stop:
        click.echo(f"windpath: stopped by {signal.Signals(stop.signum).name}; no output was written", err=True)
        return 128 + stop.signum
    finally:
        _restore_signals()


def _run(argv: list[str] | None) -> int:
    try:
        # without standalone mode click returns the status of ctx.exit() instead of raising
        status = cli.main(args=argv, prog_name="windpath", standalone_mode=False)
        return status if isinstance(status, int) else 0
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.Abort as exc:
        if isinstance(exc.__context__, KeyboardInterrupt):  # Ctrl-C while click itself was parsing
            click.echo("windpath: interrupted", err=True)
            return 130
        click.echo("windpath: aborted", err=True)
        return 1
    except click.ClickException as exc:
        no_args_help = getattr(click.exceptions, "NoArgsIsHelpError", None)
        if no_args_help is not None and isinstance(exc, no_args_help):  # bare ``windpath``: the help, as asked
            click.echo(exc.ctx.get_help() if exc.ctx is not None else cli.get_help(click.Context(cli)))
            return 0
        click.echo(f"windpath: error: {one_line(exc.format_message())}", err=True)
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
