"""The docs cannot drift from the code: every flag of every command is named on its page, and
every registered technique has its row in the README's technique table.

Where each command is documented is data (DOC_PAGES). A new command needs its entry; a new
flag needs a mention (`--flag`) on its command's page. A flag hidden from `--help`
(argparse.SUPPRESS) is not a user's flag and needs none. Failures name each missing flag and
the page it belongs on, so the fix is one edit per line of the message.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from tessera.cli import build_parser

REPO = Path(__file__).resolve().parents[2]
GLOBAL = "(global)"  # the flags before (or after) any command: --verbose, --version
DOC_PAGES = {
    GLOBAL: "README.md",
    "info": "README.md",
    "render": "README.md",  # the "Render flags" block, shared by render, view, demo and bench
    "demo": "README.md",
    "inspect": "README.md",
    "bake": "README.md",
    "view": "docs/viewer.md",  # its own flags and every render flag it shares
    "bench": "docs/benchmark.md",
    "report": "docs/benchmark.md",
    "compare": "docs/benchmark.md",
}


def documented_flags(parser: argparse.ArgumentParser) -> list[str]:
    """Each option's long name (its short one where it has no long one), help and hidden ones left out."""
    flags = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)) or not action.option_strings:
            continue
        if action.help == argparse.SUPPRESS:
            continue
        long_names = [o for o in action.option_strings if o.startswith("--")]
        flags.append((long_names or action.option_strings)[0])
    return flags


def commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {GLOBAL: parser, **sub.choices}


def mentions(text: str, flag: str) -> bool:
    return re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", text) is not None


def test_every_command_has_a_doc_page():
    missing = sorted(set(commands()) - set(DOC_PAGES))
    assert not missing, ("commands without a doc page: " + ", ".join(missing)
                         + " (add each to DOC_PAGES in tests/unit/test_docs.py with the page that documents it)")
    assert all((REPO / page).is_file() for page in DOC_PAGES.values())


def test_every_flag_of_every_command_is_on_its_doc_page():
    missing = []
    for name, parser in commands().items():
        page = DOC_PAGES.get(name)
        if page is None:
            continue  # reported by the test above
        text = (REPO / page).read_text("utf-8")
        shown = "tessera" if name == GLOBAL else f"tessera {name}"
        missing += [f"{page}: `{shown} {flag}` is not mentioned" for flag in documented_flags(parser)
                    if not mentions(text, flag)]
    assert not missing, "flags missing from their doc pages:\n  " + "\n  ".join(missing)


def readme_technique_rows() -> list[str]:
    """First cells of the table under README's '## The techniques' heading."""
    text = (REPO / "README.md").read_text("utf-8")
    match = re.search(r"^## The techniques\n(.*?)(?=^## )", text, re.S | re.M)
    assert match, "README.md has no '## The techniques' section"
    rows = [line for line in match.group(1).splitlines() if line.startswith("|")]
    return [row.split("|")[1].strip().strip("`") for row in rows[2:]]  # past the header and its rule


def test_every_registered_technique_has_a_row_in_the_readme_table():
    from tessera.passes import TECHNIQUES

    rows = readme_technique_rows()
    missing = [t for t in TECHNIQUES if t not in rows]
    assert not missing, f"README.md '## The techniques' table has no row for: {', '.join(missing)}"


@pytest.mark.parametrize("flag,text,expected", [("--out", "use `--out x.png`", True),
                                                 ("--out", "use --output", False),
                                                 ("--lod", "a --shadow-lod", False),
                                                 ("--lod", "--lod seed", True)])
def test_a_mention_is_the_whole_flag(flag, text, expected):
    assert mentions(text, flag) is expected
