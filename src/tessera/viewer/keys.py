"""The viewer's key map: the one list that `tessera view --help`, the help card, `--script` and
the key handler all read, so a key cannot be documented one way and bound another.

Keys follow what users of bgfx and Sascha Willems' samples expect: F1 toggles the stats panel,
F3 the wireframe, F7 vsync, F8 the MSAA level; number keys switch techniques, letters the other
debug views (N normals, T tess level, M shadow map, B TBN basis, O ambient occlusion).

The techniques and views come from the registry (passes/registry.py), users' included: a
technique takes the key it asks for if it is free, else the next free one of TECHNIQUE_KEY_POOL
(the number keys in registry order, then F6, F9-F11, then free letters); a view takes its own
key or the next free letter. The map is rebuilt when the registry changes.
This module imports nothing heavy (no GLFW): `--help` must be instant and work without a display.
"""

from __future__ import annotations

import string
from dataclasses import dataclass

from tessera.passes import registry

TECHNIQUE_KEY_POOL = (*"123456789", "F6", "F9", "F10", "F11")
LETTERS = tuple(string.ascii_uppercase)


@dataclass(frozen=True)
class Binding:
    """One key: its name (as shown and as written in --script), GLFW's constant, what it does."""

    key: str
    glfw_name: str  # attribute of the glfw module, resolved only when a window exists
    action: str  # what the handler dispatches on, e.g. "toggle-technique:shadows"
    help: str
    hold: bool = False  # acts every frame while held (camera movement), not once per press


FIXED_BINDINGS: tuple[Binding, ...] = (
    Binding("F5", "KEY_F5", "reload-shaders", "reload changed shaders and your techniques now (edits also reload on their own)"),
    Binding("F7", "KEY_F7", "toggle-vsync", "vsync on/off"),
    Binding("F8", "KEY_F8", "cycle-msaa", "next MSAA level (0, 2, 4, 8, 16 up to the renderer's maximum)"),
    Binding("F12", "KEY_F12", "screenshot", "screenshot to a timestamped PNG (its path is printed)"),
    Binding("L", "KEY_L", "cycle-lod", "next LOD policy (auto, parallax, silhouette, contour, screen, seed, fixed)"),
    Binding("G", "KEY_G", "toggle-normals", "normals path: geometry shader / height derivatives"),
    Binding("Space", "KEY_SPACE", "toggle-pause", "pause/resume the orbit"),
    Binding("C", "KEY_C", "toggle-camera", "camera mode: orbit / free-fly"),
    Binding("R", "KEY_R", "reset-camera", "reset the camera to the scene's orbit at the start time"),
    Binding("]", "KEY_RIGHT_BRACKET", "faster", "faster orbit (or free-fly speed)"),
    Binding("[", "KEY_LEFT_BRACKET", "slower", "slower orbit (or free-fly speed)"),
    Binding("W", "KEY_W", "move:forward", "free-fly forward (switches to free-fly)", hold=True),
    Binding("S", "KEY_S", "move:back", "free-fly back", hold=True),
    Binding("A", "KEY_A", "move:left", "free-fly left", hold=True),
    Binding("D", "KEY_D", "move:right", "free-fly right", hold=True),
    Binding("Q", "KEY_Q", "move:down", "free-fly down", hold=True),
    Binding("E", "KEY_E", "move:up", "free-fly up", hold=True),
    Binding("Esc", "KEY_ESCAPE", "quit", "quit"),
)
PANEL_BINDINGS = (
    Binding("F1", "KEY_F1", "toggle-panel", "settings and statistics panel on/off"),
    Binding("F2", "KEY_F2", "toggle-help", "this help card on/off"),
)
_GLFW_NAMES = {"Space": "KEY_SPACE", "Esc": "KEY_ESCAPE", "[": "KEY_LEFT_BRACKET", "]": "KEY_RIGHT_BRACKET"}


def _glfw_name(key: str) -> str:
    return _GLFW_NAMES.get(key, f"KEY_{key.upper()}")


def _next_free(pool, taken: set[str]) -> str:
    free = next((key for key in pool if key.lower() not in taken), None)
    assert free is not None, "no free key left for a technique or view"
    taken.add(free.lower())
    return free


def _build() -> dict:
    """The key map for the registry as it is now."""
    taken = {b.key.lower() for b in (*PANEL_BINDINGS, *FIXED_BINDINGS)}
    views, techniques = [], []
    for view, _ in registry.views():  # views first: the core ones own their letters
        wanted = view.key if view.key and view.key.lower() not in taken else None
        key = wanted or _next_free(LETTERS, taken)
        taken.add(key.lower())
        text = "lit view (no debug view)" if view.name == "lit" else f"{view.name} view (again: back to lit)"
        views.append(Binding(key, _glfw_name(key), f"view:{view.name}", text))
    for technique in registry.techniques():
        wanted = technique.key if technique.key and technique.key.lower() not in taken else None
        key = wanted or _next_free((*TECHNIQUE_KEY_POOL, *LETTERS), taken)
        taken.add(key.lower())
        techniques.append(Binding(key, _glfw_name(key), f"toggle-technique:{technique.name}", f"technique {technique.name} on/off"))
    bindings = (*PANEL_BINDINGS, *views, *techniques, *FIXED_BINDINGS)
    by_key = {b.key.lower(): b for b in bindings}
    by_action = {b.action: b for b in bindings}
    assert len(by_key) == len(bindings), "two bindings share a key"
    assert len(by_action) == len(bindings), "two bindings share an action"
    return {"bindings": bindings, "by_key": by_key, "by_action": by_action,
            "techniques": {b.key: b.action.split(":", 1)[1] for b in techniques},
            "views": {b.key: b.action.split(":", 1)[1] for b in views}}


_cache: dict = {}


def _current() -> dict:
    state = (registry.names(), registry.view_names())
    if _cache.get("state") != state:
        _cache.clear()
        _cache.update(_build(), state=state)
    return _cache


def bindings() -> tuple[Binding, ...]:
    return _current()["bindings"]


def technique_keys() -> dict[str, str]:
    """key -> technique name, in registry order."""
    return _current()["techniques"]


def view_keys() -> dict[str, str]:
    """key -> view name."""
    return _current()["views"]


def __getattr__(name: str):
    # The names of the map as it was when it was constant; read now, so users' techniques are in.
    current = {"BINDINGS": bindings, "TECHNIQUE_KEYS": technique_keys, "VIEW_KEYS": view_keys,
               "VIEW_KEY_BY_NAME": lambda: {name: key for key, name in view_keys().items()}}
    if name in current:
        return current[name]()
    raise AttributeError(f"module 'tessera.viewer.keys' has no attribute {name!r}")

# Not keys, but part of the same card.
MOUSE_HELP = (
    ("drag", "look around (switches to free-fly; outside the panel)"),
    ("scroll", "free-fly speed (orbit speed in orbit mode)"),
)

_ALIASES = {"escape": "esc", "left_bracket": "[", "right_bracket": "]"}


def find(name: str) -> Binding | None:
    """A binding by key name (`F3`, `space`, `[`) or by action (`toggle-pause`), any case."""
    current = _current()
    lowered = name.strip().lower()
    lowered = _ALIASES.get(lowered, lowered)
    return current["by_key"].get(lowered) or current["by_action"].get(lowered)


def help_lines() -> list[tuple[str, str]]:
    """(key, what it does) rows for the help card and --help, in the map's order."""
    return [(b.key, b.help) for b in bindings()] + list(MOUSE_HELP)


def help_text(indent: str = "  ") -> str:
    width = max(len(key) for key, _ in help_lines())
    return "\n".join(f"{indent}{key.ljust(width)}  {text}" for key, text in help_lines())


def glfw_table(glfw) -> dict[int, Binding]:
    """GLFW key code -> binding, built once a window (and the glfw module) exists."""
    return {getattr(glfw, b.glfw_name): b for b in bindings()}


def markdown_table() -> str:
    """The key table of docs/viewer.md (a unit test keeps the two equal):
    `python -m tessera.viewer.keys` prints it."""
    rows = ["| key | what it does |", "|---|---|"]
    rows += [f"| `{key}` | {text} |" for key, text in help_lines()]
    return "\n".join(rows)


if __name__ == "__main__":
    print(markdown_table())
