"""The ``ibjps`` command line: a thin layer over the library.

Adding a subcommand: in a module of :mod:`ibjps.cli` (imported by its ``__init__``), write a function
that adds its arguments to an ``argparse`` parser and a function that runs it, and register the pair
with :func:`command`::

    def _plan_args(p):
        p.add_argument("map", help=MAP_HELP)

    @command("plan", help="plan a path on a map", args=_plan_args)
    def cmd_plan(args) -> int:
        grid = resolve_map(args.map)
        ...
        return 0

Commands appear in ``ibjps --help`` in the order they are registered. A run function returns the exit code
(``None`` means 0). User errors are raised as exceptions (``ValueError`` and its subclasses
:class:`~ibjps.MapFormatError` / :class:`~ibjps.CellError`, ``OSError`` such as a missing file or
``FileExistsError``); :func:`main` turns them into one ``ibjps: error: ...`` line on stderr and exit code 2
(see :func:`user_error_message`, the one place that decides what is a user error).
"""

from __future__ import annotations

import argparse
import errno
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ibjps import maps
from ibjps._version import __version__
from ibjps.errors import CellError, MapFormatError
from ibjps.grid.formats import load_map

PROG = "ibjps"
EXIT_OK = 0
EXIT_USER_ERROR = 2

MAP_HELP = "a map file (.map, .yaml, .png, .npy, .txt, ...) or the name of a bundled map (see 'ibjps maps')"


# --------------------------------------------------------------------------- command table
@dataclass(frozen=True)
class Command:
    name: str
    help: str
    args: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], int | None]
    description: str | None = None


#: name -> :class:`Command`, in registration order (= order in ``ibjps --help``)
COMMANDS: dict[str, Command] = {}


def command(name: str, *, help: str, args: Callable[[argparse.ArgumentParser], None] | None = None,
            description: str | None = None):
    """Decorator registering ``run(args) -> int | None`` as subcommand ``name``."""

    def register(run):
        if name in COMMANDS:
            raise RuntimeError(f"ibjps subcommand {name!r} registered twice")
        COMMANDS[name] = Command(name, help, args or (lambda parser: None), run, description)
        return run

    return register


# --------------------------------------------------------------------------- errors
class UsageError(Exception):
    """Bad command-line syntax (raised instead of argparse's exit so that :func:`main` reports it)."""

    def __init__(self, message: str, prog: str):
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse would print the usage block and exit; we want one line
        raise UsageError(message, self.prog)


def user_error_message(exc: BaseException) -> str | None:
    """The one-line message for a user error, or ``None`` if ``exc`` is not one (a bug: traceback)."""
    if isinstance(exc, UsageError):
        message = f"{exc} (see '{exc.prog} --help')"
    elif isinstance(exc, (MapFormatError, CellError)):
        message = str(exc)
    elif isinstance(exc, OSError):
        # FileNotFoundError, FileExistsError, IsADirectoryError, PermissionError, ...
        what = exc.strerror or str(exc)
        message = f"{exc.filename}: {what}" if exc.filename is not None else what
    elif isinstance(exc, ValueError):
        message = str(exc)
    else:
        return None
    return " ".join(message.split()) or type(exc).__name__


# --------------------------------------------------------------------------- shared helpers
def bundled_name(spec: str) -> str | None:
    """``spec`` if it names a bundled map, else ``None``."""
    return spec if spec in maps.names() else None


def resolve_map(spec: str, **options):
    """A :class:`~ibjps.GridMap` from a bundled map name or a file path (``options`` go to
    :func:`ibjps.load_map`). Raises ``ValueError`` / ``FileNotFoundError`` with a helpful message."""
    if bundled_name(spec):
        return maps.bundled(spec)
    path = Path(spec)
    if not path.exists():
        if not path.suffix and os.sep not in spec and (os.altsep is None or os.altsep not in spec):
            raise ValueError(f"{spec!r} is neither a file nor a bundled map (bundled maps: "
                             f"{', '.join(maps.names())})")
        raise FileNotFoundError(errno.ENOENT, "no such file", spec)
    return load_map(path, **options)


def _fmt_cell(cell) -> str:
    return f"({cell[0]}, {cell[1]})"


def _print_json(doc) -> None:
    print(json.dumps(doc, indent=2))


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


# --------------------------------------------------------------------------- entry point
def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="I-BJPS path planning on occupancy grids.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    parser.add_argument("--traceback", action="store_true",
                        help="show the Python traceback of an error (for debugging)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for cmd in COMMANDS.values():
        p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.description or cmd.help)
        cmd.args(p)
        p.set_defaults(_run=cmd.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``ibjps`` command line; returns the exit code (0 ok, 1 no path found by ``plan``, 2 user
    error)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = None
    try:
        args = parser.parse_args(argv)
        code = args._run(args)
        return EXIT_OK if code is None else int(code)
    except SystemExit as exc:  # --help / --version
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `ibjps maps | head -1`
        try:
            sys.stdout = open(os.devnull, "w")  # silence the flush at interpreter exit
        except OSError:
            pass
        return EXIT_OK
    except Exception as exc:
        message = user_error_message(exc)
        if message is None or (args is not None and args.traceback) or "--traceback" in argv:
            raise
        print(f"{PROG}: error: {message}", file=sys.stderr)
        return EXIT_USER_ERROR

