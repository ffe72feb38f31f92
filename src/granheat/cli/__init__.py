"""The ``granheat`` command: a thin layer over the library.

Each subcommand calls the same public function a script would. A
:class:`~granheat.errors.GranheatError` becomes one line on stderr and exit code 2, with no
traceback. The root options ``--verbose``, ``--quiet`` and ``--log-level`` set what the command
tells on stderr: the library logs through the standard ``logging`` module (the ``granheat``
logger and those below it) and never configures it; the command gives that logger its one handler
(:func:`configure_logging`) and silences the progress displays (:mod:`granheat.progress`)
under ``--quiet``.
"""

import inspect
import logging
import re
import sys

import typer

from granheat import __version__
from granheat.cli import analyze as analyze_cli
from granheat.cli import dem as dem_cli
from granheat.cli import hx as hx_cli
from granheat.cli import keff as keff_cli
from granheat.cli import mpr as mpr_cli
from granheat.cli.demo import demo
from granheat.cli.materials import materials
from granheat.cli.reproduce import reproduce
from granheat.errors import ConfigError, GranheatError

app = typer.Typer(help="Heat transfer to dense granular flows (MPR, DEM, micromechanics, "
                       "conduction, design).", no_args_is_help=True,
                  pretty_exceptions_enable=False, add_completion=False)
app.add_typer(mpr_cli.app, name="mpr")
app.add_typer(dem_cli.app, name="dem")
app.command("demo")(demo)
app.command("reproduce")(reproduce)
app.add_typer(hx_cli.app, name="hx")
app.command("analyze")(analyze_cli.analyze)
app.command("keff")(keff_cli.keff)
app.command("wall-gap")(keff_cli.wall_gap)
app.command("materials")(materials)


def _version(value: bool):
    if value:
        typer.echo(f"granheat {__version__}")
        raise typer.Exit()


#: the levels of --log-level
LOG_LEVELS = {"debug": logging.DEBUG, "info": logging.INFO, "warning": logging.WARNING,
              "error": logging.ERROR}


class _Stderr(logging.Handler):
    """The command's one handler: each record as one line on the stderr of the moment (a
    terminal progress bar, which takes stderr over while it runs, prints it above
    itself)."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            print(self.format(record), file=sys.stderr, flush=True)
        except Exception:  # logging's rule: a handler never raises
            self.handleError(record)


class _Format(logging.Formatter):
    """``granheat: message``; ``granheat: warning: message`` (and error); debug lines also
    name their logger. A message's indent (a study's step lines, made to be printed) goes."""

    def format(self, record: logging.LogRecord) -> str:
        text = record.getMessage().lstrip()
        if record.levelno >= logging.WARNING:
            return f"granheat: {record.levelname.lower()}: {text}"
        if record.levelno < logging.INFO:
            return f"granheat: debug: {record.name}: {text}"
        return f"granheat: {text}"


def _unconfigure_logging() -> None:
    """Take back :func:`configure_logging` (when :func:`main` returns to a caller in the
    same process, such as a test or a notebook)."""
    from granheat.progress import set_quiet

    logger = logging.getLogger("granheat")
    for handler in [h for h in logger.handlers if isinstance(h, _Stderr)]:
        logger.removeHandler(handler)
    logger.setLevel(logging.NOTSET)
    set_quiet(False)


def configure_logging(level: int) -> None:
    """Give the ``granheat`` logger the command's handler at ``level`` (replacing one an
    earlier call in this process gave it) and show progress displays unless ``level`` is
    above INFO."""
    from granheat.progress import set_quiet

    _unconfigure_logging()
    logger = logging.getLogger("granheat")
    handler = _Stderr()
    handler.setFormatter(_Format())
    logger.addHandler(handler)
    logger.setLevel(level)
    set_quiet(level > logging.INFO)
    logging.getLogger(__name__).debug("granheat %s, Python %s, log level %s", __version__,
                                      sys.version.split()[0],
                                      logging.getLevelName(level).lower())


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit."),
          verbose: bool = typer.Option(False, "--verbose", "-v",
                                       help="Also show debug lines (--log-level debug)."),
          quiet: bool = typer.Option(False, "--quiet", "-q",
                                     help="Only warnings and errors: no progress, no info "
                                          "lines (--log-level warning)."),
          log_level: str = typer.Option(None, "--log-level",
                                        help="debug, info (default), warning or error.")):
    """granheat: measurement model, inverse analysis, DEM, micromechanics, conduction."""
    if sum((verbose, quiet, log_level is not None)) > 1:
        raise ConfigError("give one of --verbose, --quiet and --log-level")
    if log_level is not None and log_level.lower() not in LOG_LEVELS:
        raise ConfigError(f"--log-level: expected one of {', '.join(LOG_LEVELS)}, got "
                          f"{log_level!r}")
    configure_logging(logging.DEBUG if verbose else logging.WARNING if quiet
                      else LOG_LEVELS[(log_level or "info").lower()])


def _reflow(text: str | None) -> str | None:
    """Help text with each prose paragraph on one line: typer's rich help keeps the line
    breaks of a docstring, so a wrapped docstring prints as ragged lines. Paragraphs that
    are lists (lines starting with -, * or a number) keep their breaks."""
    if not text:
        return text
    paragraphs = inspect.cleandoc(text).split("\n\n")
    listed = re.compile(r"^\s*([-*]|\d+[.)])\s")
    return "\n\n".join(part if any(listed.match(line) for line in part.splitlines())
                       else " ".join(part.split()) for part in paragraphs)


def _reflowed(command):
    """``command`` (a click command or group) with its help and its subcommands' reflowed."""
    command.help = _reflow(command.help)
    for sub in getattr(command, "commands", {}).values():
        _reflowed(sub)
    return command


def main(argv=None) -> None:
    """Entry point: run the app, turning granheat errors into one line and exit code 2."""
    try:
        _run(argv)
    finally:  # (a caller in this process gets logging back as it was)
        _unconfigure_logging()


def _run(argv) -> None:
    try:
        # without standalone mode click returns the code of ctx.exit / typer.Exit
        code = _reflowed(typer.main.get_command(app)).main(
            args=argv, prog_name="granheat", standalone_mode=False)
    except GranheatError as exc:
        print(f"granheat: error: {exc}", file=sys.stderr)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        print("granheat: aborted", file=sys.stderr)
        sys.exit(1)
    except Exception as exc:
        # click's usage errors, told by their interface: typer >= 0.2x raises those of the
        # click it vendors, which are not click.ClickException
        if not (callable(getattr(exc, "format_message", None))
                and isinstance(getattr(exc, "exit_code", None), int)):
            raise
        message = " ".join(exc.format_message().split())
        if message:  # (a command without its arguments has printed its help instead)
            names, ctx = [], getattr(exc, "ctx", None)
            while ctx is not None and ctx.parent is not None:  # the root: "granheat"
                names.insert(0, ctx.info_name)
                ctx = ctx.parent
            where = " ".join(["granheat", *names]) + ": " if names else ""
            print(f"granheat: error: {where}{message} (see --help)", file=sys.stderr)
        sys.exit(2)
    if isinstance(code, int) and code != 0:
        sys.exit(code)
