"""Command-line interface: ``rail-mbs <command> ...`` (also ``python -m rail_mbs``).

The CLI is thin: each command module in this package parses its arguments, calls one library
function and writes the output. Each module defines ``register(subparsers)`` that adds its
sub-parser(s) and sets ``func`` (called with the parsed namespace, returns an exit status).

Errors: :class:`rail_mbs.errors.InputError` -> one line on stderr, exit 2;
:class:`rail_mbs.errors.RunError` -> one line on stderr, exit 1; Ctrl-C
(:class:`rail_mbs.errors.RunInterrupted` or any ``KeyboardInterrupt``) -> one line, exit 130.
argparse errors exit 2 too.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .. import __version__
from ..errors import InputError, RunError, RunInterrupted

# Command modules, in the order they appear in --help. Each is rail_mbs/cli/<name>.py.
COMMAND_MODULES = [
    "modes", "psd", "ride", "absorber", "track", "isolator",
    "model", "simulate", "plot", "reproduce", "sweep",
]
# Commands registered by a module of another name (``compare`` lives with ``simulate``).
_COMMAND_MODULE_OF = {"compare": "simulate"}


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse's own convention)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``rail-mbs`` parser with every command module's sub-parser registered.

    With ``command`` (a command name), only the module of that command is imported and
    registered: a command pays for the import of what it uses, not of every other command
    (the report and the sweeps import the whole package).
    """
    parser = _Parser(
        prog="rail-mbs",
        description="Vertical ride dynamics of railway vehicles (SI units throughout: "
                    "kg, m, s, N, rad; frequencies in Hz; speeds on the command line in km/h).",
    )
    parser.add_argument("--version", action="version", version=f"rail-mbs {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    module = _COMMAND_MODULE_OF.get(command, command)
    for name in [module] if module in COMMAND_MODULES else COMMAND_MODULES:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv=None) -> int:
    """Run ``rail-mbs`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(command)
    args = parser.parse_args(argv)
    try:
        status = args.func(args)
    except InputError as exc:
        print(f"rail-mbs {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"rail-mbs {args.command}: run failed: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        import os  # (before OSError, of which BrokenPipeError is a subclass)

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # an output path that cannot be created or written
        where = f" '{exc.filename}'" if exc.filename else ""
        print(f"rail-mbs {args.command}: error: cannot write{where}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:   # RunInterrupted says where the run stopped
        text = str(exc) if isinstance(exc, RunInterrupted) else "interrupted"
        print(f"rail-mbs {args.command}: {text}", file=sys.stderr)
        return 130
    return int(status or 0)
