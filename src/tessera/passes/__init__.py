"""One module per technique; each owns its shader folder under tessera/shaders/.

Start reading at `technique.py` (the contract every technique implements) and `registry.py`
(the one list of techniques the CLI, the renderer, the viewer and the benchmark iterate over).

The names below are the registry's as it is now (users' techniques included once loaded),
read when asked for: `from tessera.passes import TECHNIQUES`.
"""


def __getattr__(name: str):
    if name not in _CURRENT:
        raise AttributeError(f"module 'tessera.passes' has no attribute {name!r}")
    import importlib

    registry = importlib.import_module("tessera.passes.registry")  # not `from . import`: that asks __getattr__ again
    current = {
        "TECHNIQUES": registry.names,
        "BENCH_TECHNIQUES": registry.thesis_techniques,
        "FUTURE_TECHNIQUES": lambda: tuple(n for n in registry.added_techniques() if n not in registry.user_names()),
        "VIEWS": registry.view_names,
    }
    if name in current:
        return current[name]()
    return importlib.import_module("tessera.passes.displacement").NORMAL_PATHS


_CURRENT = ("TECHNIQUES", "BENCH_TECHNIQUES", "FUTURE_TECHNIQUES", "VIEWS", "NORMAL_PATHS")
