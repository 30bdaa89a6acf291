"""Atheris fuzz targets for the parsers of untrusted files."""

from __future__ import annotations

import importlib
import sys


def fuzz(fuzz_one, instrumented: list[str], argv: list[str] | None = None, *,
         preload: tuple[str, ...] = (), include: list[str] | None = None) -> None:
    """Run `fuzz_one` under atheris/libFuzzer with coverage from the `instrumented` modules.

    `preload` modules are imported before instrumentation starts, so libraries we do not
    own (numpy, Pillow's core) are not instrumented; `include` narrows instrumentation to
    those packages. libFuzzer's own flags pass through `argv`.
    """
    import atheris

    for name in preload:
        importlib.import_module(name)
    options = {"include": include} if include else {}
    with atheris.instrument_imports(**options):
        for name in instrumented:
            importlib.import_module(name)
    atheris.Setup(list(sys.argv if argv is None else argv), fuzz_one)
    atheris.Fuzz()
