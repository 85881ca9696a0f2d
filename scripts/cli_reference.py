"""Write the command reference of docs/cli.md from the parser: every command and option.

Usage: python scripts/cli_reference.py [--check]

The part of docs/cli.md between ``<!-- begin cli-reference -->`` and ``<!-- end cli-reference
-->`` is each command's ``--help`` (at 100 columns), in the order of ``rail-mbs --help``; the
prose around it is left alone. ``--check`` writes nothing and exits 1 when the file is not what
the parser says (after a new command or option: run the script and commit docs/cli.md).
"""
import argparse
import os
import sys
from pathlib import Path

from perfdoc import replace_section
from rail_mbs.cli import build_parser

CLI_MD = Path(__file__).resolve().parents[1] / "docs" / "cli.md"
KEY = "cli-reference"


def commands(parser, prefix="rail-mbs"):
    """(full command, parser) of every command and sub-command, depth first."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield f"{prefix} {name}", sub
                yield from commands(sub, f"{prefix} {name}")


def reference() -> str:
    os.environ["COLUMNS"] = "100"          # argparse wraps at the terminal's width
    parts = ["## Reference (every command's `--help`)"]
    for name, parser in commands(build_parser()):
        parser.prog = name
        parts.append(f"### `{name}`\n\n```text\n{parser.format_help().rstrip()}\n```")
    return "\n\n".join(parts)


def main() -> int:
    check = "--check" in sys.argv[1:]
    text = CLI_MD.read_text(encoding="utf-8")
    new = replace_section(text, KEY, reference())
    if check:
        if new != text:
            print("docs/cli.md is not the parser's: run python scripts/cli_reference.py")
            return 1
        return 0
    CLI_MD.write_text(new, encoding="utf-8")
    print(f"wrote {CLI_MD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
