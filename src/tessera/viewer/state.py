"""What the viewer's keys and panel change, kept apart from the window so it is tested without GL.

`ViewerState` holds the render settings and the viewer's own switches; `apply_action` is the one
place a key (pressed, scripted or clicked in the panel's help card) changes them. Requests that
need the GL context — a screenshot, a shader reload, a new MSAA target — are flags the frame loop
picks up, so this module never touches GL.
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass, field

from tessera.gl import MSAA_LEVELS
from tessera.passes.displacement import LOD_KINDS, lod_kind
from tessera.viewer.camera import CameraController

LOD_DEFAULTS = {"auto": "auto", "parallax": "parallax", "silhouette": "silhouette", "contour": "contour", "screen": "screen", "seed": "seed", "fixed": "fixed:8"}


def lod_cycle(start: str) -> list[str]:
    """The policies L steps through: one per kind, the user's own variant (`screen:12`,
    `fixed:4`) standing in for its kind so cycling always comes back to where it started."""
    return [start if lod_kind(start) == kind else LOD_DEFAULTS[kind] for kind in LOD_KINDS]


def msaa_levels(max_samples: int) -> list[int]:
    return [level for level in MSAA_LEVELS if level <= max_samples]


@dataclass
class ViewerState:
    settings: object  # tessera.renderer.RenderSettings (frozen; replaced, never mutated)
    camera: CameraController
    scene: object = None  # the live Scene: the panel edits its light in place (the renderer reads it per frame)
    msaa: int = 4
    max_samples: int = 8
    vsync: bool = True
    panel_visible: bool = True
    help_visible: bool = False
    held_moves: set = field(default_factory=set)
    lods: list = field(default_factory=list)
    screenshot_requested: bool = False
    reload_requested: bool = False
    reload_poll_due: bool = False  # the periodic check for edited shader files
    resize_to: tuple | None = None  # a scripted window resize (tests the resize path)
    quit_requested: bool = False
    target_fps: float | None = None  # the dynamic render scale's frame-rate target (None: off)
    messages: deque = field(default_factory=lambda: deque(maxlen=8))

    def __post_init__(self):
        if not self.lods:
            self.lods = lod_cycle(self.settings.lod)

    def update_settings(self, **changes) -> None:
        with_changes = getattr(self.settings, "with_changes", None)  # RenderSettings routes technique options
        self.settings = with_changes(**changes) if with_changes else dataclasses.replace(self.settings, **changes)

    def note(self, text: str) -> None:
        """A line for the panel's message list (the log gets its own copy from the caller)."""
        self.messages.append(text)


def apply_action(state: ViewerState, action: str, pressed: bool = True) -> None:
    """Carry out one binding's action. Held actions (movement) get press and release; the
    others act on press only."""
    verb, _, argument = action.partition(":")
    if verb == "move":
        (state.held_moves.add if pressed else state.held_moves.discard)(argument)
        return
    if not pressed:
        return
    handler = _HANDLERS.get(verb)
    assert handler is not None, f"key map names an action with no handler: {action}"
    handler(state, argument)


def _toggle_technique(state: ViewerState, name: str) -> None:
    techniques = set(state.settings.techniques)
    techniques.symmetric_difference_update({name})
    state.update_settings(techniques=frozenset(techniques))


def _set_view(state: ViewerState, name: str) -> None:
    # Pressing the key of the view already shown goes back to the plain lit view.
    state.update_settings(view="lit" if state.settings.view == name else name)


def _cycle_lod(state: ViewerState, _: str) -> None:
    current = state.settings.lod
    kinds = [lod_kind(lod) for lod in state.lods]
    index = state.lods.index(current) if current in state.lods else kinds.index(lod_kind(current))
    state.update_settings(lod=state.lods[(index + 1) % len(state.lods)])


def _cycle_msaa(state: ViewerState, _: str) -> None:
    levels = msaa_levels(state.max_samples)
    later = [level for level in levels if level > state.msaa]
    state.msaa = later[0] if later else levels[0]


def _toggle_normals(state: ViewerState, _: str) -> None:
    state.update_settings(normals="height" if state.settings.normals == "gs" else "gs")


def _flag(name: str):
    def set_flag(state: ViewerState, _: str) -> None:
        setattr(state, name, True)
    return set_flag


def _toggle(name: str):
    def flip(state: ViewerState, _: str) -> None:
        setattr(state, name, not getattr(state, name))
    return flip


def _toggle_pause(state: ViewerState, _: str) -> None:
    state.camera.orbit.paused = not state.camera.orbit.paused


_HANDLERS = {
    "toggle-technique": _toggle_technique,
    "view": _set_view,
    "cycle-lod": _cycle_lod,
    "cycle-msaa": _cycle_msaa,
    "toggle-normals": _toggle_normals,
    "toggle-panel": _toggle("panel_visible"),
    "toggle-help": _toggle("help_visible"),
    "toggle-vsync": _toggle("vsync"),
    "toggle-pause": _toggle_pause,
    "toggle-camera": lambda state, _: state.camera.toggle_mode(),
    "reset-camera": lambda state, _: state.camera.reset(),
    "faster": lambda state, _: state.camera.scale_speed(+1),
    "slower": lambda state, _: state.camera.scale_speed(-1),
    "screenshot": _flag("screenshot_requested"),
    "reload-shaders": _flag("reload_requested"),
    "quit": _flag("quit_requested"),
}
