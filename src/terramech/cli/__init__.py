"""The ``terramech`` command line: ``terramech SUBCOMMAND ...`` (also ``python -m terramech``).

Each subcommand lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser and sets ``handler``.  A mistake of
the user's (bad option value, bad config) exits with status 2 and one line on
stderr; Ctrl-C (SIGINT) exits with 130 and SIGTERM with 143 (``terramech run`` cleans up
first); no traceback is shown for any of them.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

from ..errors import TerramechError

__all__ = ["main", "ArgumentParser", "UsageError"]

# Subcommand modules, in the order ``terramech --help`` lists them.
SUBCOMMANDS = ("run", "plot", "sweep", "montecarlo", "scenarios", "wheel", "soils", "rig", "gradeability", "route",
               "site", "calibrate")


class UsageError(Exception):
    """A bad command line; the message is printed as one line and the exit status is 2."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse that reports errors as one line (``terramech wheel: error: ...``) with status 2."""

    def error(self, message):
        raise UsageError(f"{self.prog}: error: {message}")


def build_parser() -> ArgumentParser:
    from .._version import __version__

    parser = ArgumentParser(
        prog="terramech",
        description="Wheel-soil interaction and rover mobility after NASA's LTV terramechanics white paper.",
    )
    parser.add_argument("--version", action="version", version=f"terramech {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as error:
            if error.name == f"{__name__}.{name}":
                continue  # a subcommand not built yet
            raise
        module.register(subparsers)
    return parser


def main(argv=None) -> int:
    """Entry point of the ``terramech`` console script; returns the exit status."""
    from .. import _end_quiet_start

    args = None
    # Still under the import guard (a signal ends the command quietly): the subcommands and the config models.
    # A KeyboardInterrupt raised inside an import can surface as another error (pydantic wraps it while it
    # builds a class) or mark the interpreter to die of SIGINT at exit however it was handled (an interrupted
    # exec() of generated code, as dataclasses use), so the imports come before Ctrl-C raises.
    try:
        parser = build_parser()
        from .. import config  # noqa: F401  (pydantic builds the scenario models on import)
    finally:
        _end_quiet_start()             # the guard's handlers back: from here on Ctrl-C raises
    sigterm = _sigterm_as_interrupt()
    try:
        args = parser.parse_args(argv)
        if not getattr(args, "handler", None):
            parser.print_help(sys.stderr)
            return 2
        return int(args.handler(args) or 0)
    except UsageError as error:
        print(str(error).replace("\n", " "), file=sys.stderr)
        return 2
    except TerramechError as error:
        prog = f"terramech {getattr(args, 'command', '') or ''}".strip()
        for line in str(error).splitlines() or [""]:
            print(f"{prog}: error: {line}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:
        signum = getattr(stop, "signum", signal.SIGINT)
        what = "interrupted" if signum == signal.SIGINT else f"stopped by {signal.Signals(signum).name}"
        print(f"terramech: {what}", file=sys.stderr)
        return 128 + int(signum)
    except BrokenPipeError:
        return 0
    finally:
        if sigterm is not None:
            signal.signal(signal.SIGTERM, sigterm)


def _sigterm_as_interrupt():
    """Make SIGTERM raise like Ctrl-C (exit 143 after the same clean-up); returns the handler it replaced."""
    from ..sim.results import Stopped

    def stop(signum, frame):
        raise Stopped(signum)

    term = getattr(signal, "SIGTERM", None)
    if term is None or signal.getsignal(term) is signal.SIG_IGN:
        return None
    try:
        return signal.signal(term, stop)
    except ValueError:  # not the main thread
        return None
