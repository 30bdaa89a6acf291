"""The technique registry: every technique tessera knows, in one order.

The order is the thesis' (displacement, lighting, shadows, normal maps, text), then its future
work (specular, point lights, spot lights, ambient occlusion), then users' techniques in the
order they were loaded (passes/user.py). It decides the number keys, the order of names in a
benchmark configuration (`displacement+lighting`), of the panel's sections and of the lit
pass' hooks.

The registry is the one piece of process-wide state besides the GL context, like Python's own
module table: what is loaded stays loaded until `restore` (tests) puts a snapshot back.
"""

from __future__ import annotations

import importlib
from contextlib import contextmanager

from tessera.errors import TesseraError
from tessera.passes.technique import ADDED, NEVER, THESIS, Technique, View

# Modules of the built-in techniques, in the registry's order (passes/<module>.py).
BUILTIN_MODULES = ("displacement", "lighting", "shadow", "normalmap", "text",
                   "specular", "pointlights", "spotlights", "ao", "pbr")

# The thesis' four measured regimes (`bench --configs seed`): the original scene; lighting +
# shadows + normal maps without displacement; displacement with lighting and normal maps but
# no shadows; all four together. History, so it names techniques.
THESIS_REGIMES = (
    (),
    ("lighting", "shadows", "normalmap"),
    ("displacement", "lighting", "normalmap"),
    ("displacement", "lighting", "shadows", "normalmap"),
)

# The technique sets `bench --soak` cycles through, text on in most so the overlay is soaked too.
# Every built-in is in the first, so AO's targets and the local lights' shadow maps are resized
# and re-made along with the rest.
SOAK_CYCLE = (
    frozenset({"displacement", "lighting", "shadows", "normalmap", "text", "specular", "pointlights", "spotlights", "ao"}),
    frozenset(),
    frozenset({"displacement", "lighting", "shadows", "normalmap", "text"}),
    frozenset({"specular", "pointlights", "spotlights", "ao", "lighting", "shadows"}),
    frozenset({"lighting", "shadows", "normalmap", "text"}),
    frozenset({"displacement", "lighting", "text"}),
    frozenset({"displacement", "shadows"}),
)

_techniques: dict[str, type[Technique]] = {}
_sources: dict[str, object] = {}  # name -> where a user's technique came from (passes/user.py)


def _load_builtins() -> None:
    for module_name in BUILTIN_MODULES:
        module = importlib.import_module(f"tessera.passes.{module_name}")
        register(module.TECHNIQUE)


def register(technique: type[Technique], source: object = None) -> None:
    """Add a technique at the end of the order (TesseraError if its name is taken)."""
    problem = declaration_problem(technique)
    if problem:
        raise TesseraError(getattr(source, "where", technique.__module__), problem)
    if technique.name in _techniques:
        raise TesseraError(getattr(source, "where", technique.__module__),
                           f"technique name {technique.name!r} is taken ({describe_source(technique.name)})")
    _techniques[technique.name] = technique
    if source is not None:
        _sources[technique.name] = source


def replace(technique: type[Technique], source: object) -> None:
    """A reloaded user technique takes its old place in the order."""
    assert technique.name in _techniques
    problem = declaration_problem(technique)
    if problem:
        raise TesseraError(getattr(source, "where", technique.__module__), problem)
    _techniques[technique.name] = technique
    _sources[technique.name] = source


def declaration_problem(technique) -> str | None:
    """What is wrong with a technique's declaration, or None (checked before it is used)."""
    if not (isinstance(technique, type) and issubclass(technique, Technique)):
        return f"TECHNIQUE must be a subclass of tessera.passes.technique.Technique, not {technique!r}"
    name = technique.name
    if not name or not name.replace("_", "").replace("-", "").isalnum() or not name[0].isalpha() or name != name.lower():
        return f"technique name {name!r} must be lower case letters, digits, '-' or '_', starting with a letter"
    if name in ("all", "none", "base"):
        return f"technique name {name!r} is reserved (--techniques all/none, the benchmark's base)"
    if technique.bench not in (THESIS, ADDED, NEVER):
        return f"bench must be one of {THESIS!r}, {ADDED!r}, {NEVER!r}, not {technique.bench!r}"
    for needed in technique.requires:
        if needed not in _techniques and needed != name:
            return f"requires {needed!r}, which is not a registered technique (registered: {', '.join(_techniques)})"
    return None


def describe_source(name: str) -> str:
    source = _sources.get(name)
    return f"loaded from {source.where}" if source is not None else "a built-in technique"


def names() -> tuple[str, ...]:
    return tuple(_techniques)


def techniques() -> tuple[type[Technique], ...]:
    return tuple(_techniques.values())


def get(name: str) -> type[Technique]:
    return _techniques[name]


def source(name: str):
    """Where a user's technique came from (None for a built-in)."""
    return _sources.get(name)


def user_names() -> tuple[str, ...]:
    return tuple(name for name in _techniques if name in _sources)


def by_bench(kind: str) -> tuple[str, ...]:
    return tuple(name for name, t in _techniques.items() if t.bench == kind)


def thesis_techniques() -> tuple[str, ...]:
    """The thesis' four benchmarked techniques (the 16-subset matrix)."""
    return by_bench(THESIS)


def added_techniques() -> tuple[str, ...]:
    """Techniques measured on top of the thesis' four (`--configs future`)."""
    return by_bench(ADDED)


def overlays() -> tuple[str, ...]:
    """Techniques never on while timing (the text HUD)."""
    return by_bench(NEVER)


def timed_techniques() -> tuple[str, ...]:
    return tuple(name for name in _techniques if _techniques[name].bench != NEVER)


def short_name(name: str) -> str:
    """The report's label for a technique; its name for one that is not loaded."""
    technique = _techniques.get(name)
    return (technique.short or name) if technique is not None else name


# --- views ------------------------------------------------------------------------------------

def views() -> tuple[tuple[View, str | None], ...]:
    """Every debug view with its owner's name (None: the core views of passes/debug_views.py)."""
    from tessera.passes.debug_views import CORE_VIEWS

    owned = [(view, None) for view in CORE_VIEWS]
    for name, technique in _techniques.items():
        owned.extend((view, name) for view in technique.views)
    return tuple(owned)


def view_names() -> tuple[str, ...]:
    return tuple(view.name for view, _ in views())


def find_view(name: str) -> tuple[View, str | None] | None:
    return next(((view, owner) for view, owner in views() if view.name == name), None)


# --- settings ---------------------------------------------------------------------------------

def settings():
    """Every technique's settings, with the technique's name: (name, Setting)."""
    return tuple((name, setting) for name, technique in _techniques.items() for setting in technique.settings)


def find_setting(setting_name: str):
    return next((s for _, s in settings() if s.name == setting_name), None)


# --- snapshots (tests, and users' techniques reloaded) ------------------------------------------

def snapshot() -> tuple[dict, dict]:
    return dict(_techniques), dict(_sources)


def restore(state: tuple[dict, dict]) -> None:
    _techniques.clear()
    _techniques.update(state[0])
    _sources.clear()
    _sources.update(state[1])


@contextmanager
def preserved():
    """Whatever is registered inside the block is unregistered after it."""
    state = snapshot()
    try:
        yield
    finally:
        restore(state)


_load_builtins()
