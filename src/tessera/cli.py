"""The `tessera` command: argument parsing and dispatch only.

Each sub-command lives in `tessera.commands.<name>` with `HELP`, `add_arguments(parser)` and
`run(args) -> int`; heavy imports (GL, numpy, matplotlib) happen inside `run`, so `--help` is
instant. A `TesseraError` anywhere becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from tessera import __version__
from tessera.errors import EXIT_USER_ERROR, TesseraError

COMMANDS = ("info", "render", "demo", "view", "inspect", "bake", "bench", "report", "compare")


def _available_commands():
    for name in COMMANDS:
        try:
            yield name, importlib.import_module(f"tessera.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"tessera.commands.{name}":
                raise  # a real missing dependency, not a command that is not written yet


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="tessera", description="OpenGL 4.3 shader techniques on a sample scene: render, view, benchmark.")
    parser.add_argument("--version", action="version", version=f"tessera {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-vv for GL debug messages)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in _available_commands():
        command = sub.add_parser(name, help=module.HELP, description=getattr(module, "DESCRIPTION", module.HELP),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(command)
        command.set_defaults(run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = {0: logging.WARNING, 1: logging.INFO}.get(args.verbose, logging.DEBUG)
    logging.basicConfig(level=level, format="tessera: %(levelname)s: %(message)s")
    if not getattr(args, "run", None):
        parser.print_help()
        return EXIT_USER_ERROR
    try:
        return int(args.run(args) or 0)
    except TesseraError as exc:
        print(f"tessera: {exc.one_line()}", file=sys.stderr)
        return EXIT_USER_ERROR
    except BrokenPipeError:  # `tessera info | head`
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("tessera: interrupted", file=sys.stderr)
        return 130
