"""`tessera info`: what the OpenGL renderer is and offers."""

from __future__ import annotations

import json

HELP = "show the OpenGL renderer, its limits and the extensions tessera uses"


def add_arguments(parser) -> None:
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args) -> int:
    from tessera.gl.context import create_headless, require_capabilities

    context = create_headless(debug=False, check=False)
    try:
        caps = context.caps.as_dict()
    finally:
        context.release()
    require_capabilities(context.caps)  # one line naming what is missing and what is offered
    if args.json:
        print(json.dumps(caps, indent=2))
    else:
        _print_table(caps)
    return 0


def _print_table(caps: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    table = Table(show_header=False, box=None)
    for key, value in caps.items():
        if key == "extensions":
            value = ", ".join(f"{k}={'yes' if v else 'no'}" for k, v in value.items())
        table.add_row(key, str(value))
    Console().print(table)
