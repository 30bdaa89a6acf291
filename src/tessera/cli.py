"""The `tessera` command: argument parsing and dispatch only.

Each sub-command lives in `tessera.commands.<name>` with `HELP`, `add_arguments(parser)` and
`run(args) -> int`; heavy imports (GL, numpy, matplotlib) happen inside `run`, so `--help` is
instant. A `TesseraError` anywhere becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import re
import sys

from tessera import __version__
from tessera.errors import EXIT_USER_ERROR, TesseraError

COMMAND_METAVAR = "COMMAND"
COMMANDS = ("info", "render", "demo", "view", "inspect", "bake", "bench", "report", "compare")


def _available_commands():
    for name in COMMANDS:
        try:
            yield name, importlib.import_module(f"tessera.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"tessera.commands.{name}":
                raise  # a real missing dependency, not a command that is not written yet


class UsageError(Exception):
    """A bad command line, already worded as one line (`--flag: what is wrong`)."""


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a bad flag is one line naming the flag, like every other user error:
    no usage block (`--help` has it), and the flag's long name instead of `argument -o/--output`.
    Sub-command parsers are made with the parser's own class, so this covers every command."""

    def error(self, message: str):
        raise UsageError(one_line_usage_error(message))


def one_line_usage_error(message: str) -> str:
    """argparse's message reworded as `subject: reason`, the subject the flag's long name."""
    unknown = re.fullmatch(r"unrecognized arguments: (\S+).*", message, re.S)
    if unknown:
        token = unknown.group(1)
        if token.startswith("-"):
            return f"{token.split('=')[0]}: unknown flag (`tessera {COMMAND_METAVAR} --help` lists the flags)"
        return f"{token}: unexpected argument"
    match = re.fullmatch(r"argument ([^:]+): (.*)", message, re.S)
    if not match:
        return message  # "the following arguments are required: file"
    names, reason = match.group(1).split("/"), match.group(2)
    flag = next((n for n in names if n.startswith("--")), names[0])
    choices = re.fullmatch(r"invalid choice: (.*) \(choose from (.*)\)", reason, re.S)
    if choices:
        value, listed = choices.group(1), choices.group(2).replace("'", "")
        if flag == COMMAND_METAVAR:
            return f"unknown command {value}; choose from {listed}"
        return f"{flag}: unknown value {value}; choose from {listed}"
    return f"{flag}: {reason}"


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="tessera", description="OpenGL 4.3 shader techniques on a sample scene: render, view, benchmark.")
    parser.add_argument("--version", action="version", version=f"tessera {__version__}")
    _add_verbose(parser, "verbose", 0)
    sub = parser.add_subparsers(dest="command", metavar=COMMAND_METAVAR)
    for name, module in _available_commands():
        command = sub.add_parser(name, help=module.HELP, description=getattr(module, "DESCRIPTION", module.HELP),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(command)
        # Accepted after the command too (`tessera render -v`). Its own name: argparse copies a
        # sub-command's values over the main parser's, which would lose `tessera -v render -v`.
        _add_verbose(command, "verbose_after_command", argparse.SUPPRESS)
        command.set_defaults(run=module.run)
    return parser


def _add_verbose(parser, dest: str, default) -> None:
    parser.add_argument("-v", "--verbose", action="count", dest=dest, default=default,
                        help="more log output (-vv for GL debug messages)")


def verbosity(args) -> int:
    return args.verbose + getattr(args, "verbose_after_command", 0)


def attach_dash_values(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """`--size -5x10` as `--size=-5x10`: argparse takes a value that starts with '-' for a flag
    and says only "expected one argument"; joined, the flag's own check explains what is wrong."""
    takes_value, known = set(), set()
    for command in _parsers(parser):
        for action in command._actions:
            known.update(action.option_strings)
            if action.option_strings and action.nargs is None:
                takes_value.update(action.option_strings)
    joined, i = [], 0
    while i < len(argv):
        token = argv[i]
        following = argv[i + 1] if i + 1 < len(argv) else None
        if (token in takes_value and following is not None and following.startswith("-")
                and following not in known and following.split("=")[0] not in known and following != "--"):
            joined.append(f"{token}={following}")
            i += 2
        else:
            joined.append(token)
            i += 1
    return joined


def _parsers(parser: argparse.ArgumentParser):
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.values()


def main(argv: list[str] | None = None) -> int:
    from tessera.passes import registry

    with registry.preserved():  # users' techniques are this call's (tests call main in-process)
        try:
            _load_user_techniques(sys.argv[1:] if argv is None else argv)
        except TesseraError as exc:  # before the parser: their flags are part of it
            print(f"tessera: {exc.one_line()}", file=sys.stderr)
            return EXIT_USER_ERROR
        return _main(argv)


def _load_user_techniques(argv: list[str]) -> None:
    """Register --technique-path folders (wherever they are on the line), TESSERA_TECHNIQUE_PATH
    and the `tessera.techniques` entry points (passes/user.py)."""
    from tessera.passes import user

    prescan = OneLineParser(add_help=False, allow_abbrev=False)
    prescan.add_argument("--technique-path", action="append", default=[])
    try:
        known, _ = prescan.parse_known_args(argv)
    except UsageError:  # `--technique-path` without a folder: the full parser says so
        return
    user.load(known.technique_path)


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    argv = attach_dash_values(parser, list(sys.argv[1:] if argv is None else argv))
    try:
        args = parser.parse_args(argv)
    except UsageError as exc:
        command = next((token for token in argv if token in COMMANDS), COMMAND_METAVAR)
        print(f"tessera: {str(exc).replace(f'tessera {COMMAND_METAVAR} ', f'tessera {command} ')}", file=sys.stderr)
        return EXIT_USER_ERROR
    level = {0: logging.WARNING, 1: logging.INFO}.get(verbosity(args), logging.DEBUG)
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
