"""The viewer's key map: the one list that `tessera view --help`, the help card, `--script` and
the key handler all read, so a key cannot be documented one way and bound another.

Keys follow what users of bgfx and Sascha Willems' samples expect: F1 toggles the stats panel,
F3 the wireframe, F7 vsync, F8 the MSAA level; number keys switch techniques, letters the other
debug views (N normals, T tess level, M shadow map, B TBN basis, O ambient occlusion).
This module imports nothing heavy (no GLFW): `--help` must be instant and work without a display.
"""

from __future__ import annotations

from dataclasses import dataclass

from tessera.passes import TECHNIQUES, VIEWS

# Techniques take the number keys in the registry's order; debug views take F3/F4 (bgfx's
# wireframe keys) and a letter each. The registry is plain constants, so importing it is cheap.
TECHNIQUE_KEYS = {str(number): name for number, name in enumerate(TECHNIQUES, start=1)}
assert len(TECHNIQUE_KEYS) <= 9, "more techniques than number keys: give the new ones keys here"
VIEW_KEY_BY_NAME = {"lit": "0", "wireframe": "F3", "wireframe-only": "F4", "normals": "N", "tesslevel": "T",
                    "shadowmap": "M", "tbn": "B", "ao": "O"}
VIEW_KEYS = {VIEW_KEY_BY_NAME[name]: name for name in VIEWS if name in VIEW_KEY_BY_NAME}


@dataclass(frozen=True)
class Binding:
    """One key: its name (as shown and as written in --script), GLFW's constant, what it does."""

    key: str
    glfw_name: str  # attribute of the glfw module, resolved only when a window exists
    action: str  # what the handler dispatches on, e.g. "toggle-technique:shadows"
    help: str
    hold: bool = False  # acts every frame while held (camera movement), not once per press


def _technique_bindings() -> list[Binding]:
    return [Binding(key, f"KEY_{key}", f"toggle-technique:{name}", f"technique {name} on/off")
            for key, name in TECHNIQUE_KEYS.items()]


def _view_bindings() -> list[Binding]:
    out = []
    for key, name in VIEW_KEYS.items():
        text = "lit view (no debug view)" if name == "lit" else f"{name} view (again: back to lit)"
        out.append(Binding(key, f"KEY_{key}", f"view:{name}", text))
    return out


BINDINGS: tuple[Binding, ...] = (
    Binding("F1", "KEY_F1", "toggle-panel", "settings and statistics panel on/off"),
    Binding("F2", "KEY_F2", "toggle-help", "this help card on/off"),
    *_view_bindings(),
    *_technique_bindings(),
    Binding("F5", "KEY_F5", "reload-shaders", "reload changed shaders now (edits also reload on their own)"),
    Binding("F7", "KEY_F7", "toggle-vsync", "vsync on/off"),
    Binding("F8", "KEY_F8", "cycle-msaa", "next MSAA level (0, 2, 4, 8 as the renderer allows)"),
    Binding("F12", "KEY_F12", "screenshot", "screenshot to a timestamped PNG (its path is printed)"),
    Binding("L", "KEY_L", "cycle-lod", "next LOD policy (parallax, screen, seed, fixed)"),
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

# Not keys, but part of the same card.
MOUSE_HELP = (
    ("drag", "look around (switches to free-fly; outside the panel)"),
    ("scroll", "free-fly speed (orbit speed in orbit mode)"),
)

_BY_KEY = {b.key.lower(): b for b in BINDINGS}
_BY_ACTION = {b.action: b for b in BINDINGS}
assert len(_BY_KEY) == len(BINDINGS), "two bindings share a key"
assert len(_BY_ACTION) == len(BINDINGS), "two bindings share an action"


def find(name: str) -> Binding | None:
    """A binding by key name (`F3`, `space`, `[`) or by action (`toggle-pause`), any case."""
    lowered = name.strip().lower()
    return _BY_KEY.get(lowered) or _BY_ACTION.get(lowered) or _ALIASES.get(lowered)


_ALIASES = {"escape": _BY_KEY["esc"], "left_bracket": _BY_KEY["["], "right_bracket": _BY_KEY["]"]}


def help_lines() -> list[tuple[str, str]]:
    """(key, what it does) rows for the help card and --help, in the map's order."""
    return [(b.key, b.help) for b in BINDINGS] + list(MOUSE_HELP)


def help_text(indent: str = "  ") -> str:
    width = max(len(key) for key, _ in help_lines())
    return "\n".join(f"{indent}{key.ljust(width)}  {text}" for key, text in help_lines())


def glfw_table(glfw) -> dict[int, Binding]:
    """GLFW key code -> binding, built once a window (and the glfw module) exists."""
    return {getattr(glfw, b.glfw_name): b for b in BINDINGS}


def markdown_table() -> str:
    """The key table of docs/viewer.md (a unit test keeps the two equal):
    `python -m tessera.viewer.keys` prints it."""
    rows = ["| key | what it does |", "|---|---|"]
    rows += [f"| `{key}` | {text} |" for key, text in help_lines()]
    return "\n".join(rows)


if __name__ == "__main__":
    print(markdown_table())
