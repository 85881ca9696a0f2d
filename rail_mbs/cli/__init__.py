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
import errno
import importlib
import os
import signal
import sys
import threading

from .. import __version__
from ..errors import InputError, RunError, RunInterrupted, Terminated

# Command modules, in the order they appear in --help. Each is rail_mbs/cli/<name>.py.
COMMAND_MODULES = [
    "modes", "psd", "frf", "ride", "absorber", "track", "isolator",
    "model", "equipment", "simulate", "plot", "reproduce", "sweep",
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


#: Write errors of the machine, not of the input (disk full, quota, I/O): exit 1, not 2.
_RUN_WRITE_ERRORS = {errno.ENOSPC, errno.EDQUOT, errno.EIO, errno.EFBIG}


def main(argv=None) -> int:
    """Run ``rail-mbs`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(command)
    args = parser.parse_args(argv)
    # the full command in messages: "rail-mbs track check", not "rail-mbs track"
    sub_command = getattr(args, f"{args.command}_command", None)
    command = f"{args.command} {sub_command}" if sub_command else args.command
    with _sigterm_as_interrupt() as terminated:
        status = _dispatch(args, command)
    # SIGTERM is handled as Ctrl-C (work kept, message, outputs written) but exits 128 + 15,
    # the status batch systems expect of a terminated job
    return 143 if terminated and status == 130 else status


class _sigterm_as_interrupt:
    """While a command runs (main thread only): SIGTERM raises :class:`Terminated`, a
    KeyboardInterrupt, so every command handles it as Ctrl-C. Truthy once it was received.

    SIGINT is Ctrl-C for the run however it was started: a process started with SIGINT
    ignored (a background job of a script, ``nohup cmd &``) gets Python's default handler for
    the run, because a stopped run keeps its work and resumes; otherwise such a run would not
    stop on Ctrl-C or ``kill -INT``, and SIGTERM could not stop its solver at the next step.
    """

    def __enter__(self):
        self.received, self._previous, self._previous_int = False, None, None
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGTERM, self._raise)
            if signal.getsignal(signal.SIGINT) in (signal.SIG_IGN, signal.SIG_DFL):
                self._previous_int = signal.signal(signal.SIGINT, signal.default_int_handler)
        return self

    def _raise(self, signum, frame):
        self.received = True
        if callable(signal.getsignal(signal.SIGINT)):
            # exactly what Ctrl-C does now, whoever handles it (e.g. a running Exudyn
            # integration, which stops itself at the next step)
            signal.raise_signal(signal.SIGINT)
        else:  # SIGINT ignored (a background job): interrupt all the same
            raise Terminated("SIGTERM")

    def __bool__(self):
        return self.received

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGTERM, self._previous)
        if self._previous_int is not None:
            signal.signal(signal.SIGINT, self._previous_int)
        return False


def _dispatch(args, command: str) -> int:
    try:
        status = args.func(args)
    except InputError as exc:
        print(f"rail-mbs {command}: error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"rail-mbs {command}: run failed: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`: not an error of ours
        # (caught before OSError, of which BrokenPipeError is a subclass)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # an output path that cannot be created or written
        where = f" '{exc.filename}'" if exc.filename else ""
        reason = exc.strerror or exc
        if exc.errno in _RUN_WRITE_ERRORS:   # disk full: the run failed, the input was fine
            print(f"rail-mbs {command}: run failed: cannot write{where}: {reason}",
                  file=sys.stderr)
            return 1
        print(f"rail-mbs {command}: error: cannot write{where}: {reason}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:   # RunInterrupted says where the run stopped
        text = str(exc) if isinstance(exc, RunInterrupted) else "interrupted"
        if isinstance(exc, Terminated):
            text = "terminated (SIGTERM)"
        print(f"rail-mbs {command}: {text}", file=sys.stderr)
        return 130
    return int(status or 0)
