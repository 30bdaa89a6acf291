"""`--script FILE`: key presses replayed at given frames, so tests (and demos) can drive the
viewer without a person at the keyboard.

Format, one event per line; `#` starts a comment, blank lines are ignored:

    # frame  key      [tap|down|up]
    10       F3                  # wireframe on before frame 10 is drawn
    20       1                   # displacement off
    25       W        down       # hold W (free-fly forward) ...
    40       W        up         # ... until frame 40
    50       reload-shaders      # an action name works as well as its key
    60       resize   640x360    # resize the window (exercises the resize path)

Frames count from 1 (the first frame drawn); an event at frame N takes effect before frame N
is drawn. `tap` (the default) is a press and release within that frame; for movement keys it
moves the camera for that one frame. Lines must be in frame order, so a script reads as a
timeline. Any bad line stops the viewer before it opens, naming `file:line`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from tessera.errors import TesseraError
from tessera.viewer.keys import Binding, find

MODES = ("tap", "down", "up")
RESIZE = "resize"


@dataclass(frozen=True)
class ScriptEvent:
    frame: int
    binding: Binding | None  # None for a resize
    mode: str  # one of MODES, or RESIZE
    line: int  # where it came from, for messages
    size: tuple[int, int] | None = None  # for a resize

    def describe(self) -> str:
        if self.mode == RESIZE:
            return f"resize {self.size[0]}x{self.size[1]}"
        return f"{self.binding.key} {self.mode}"


def parse_script(text: str, source: str = "<script>", last_frame: int | None = None) -> list[ScriptEvent]:
    """Parse a script; `last_frame` (from --frames) refuses events that would never happen."""
    events: list[ScriptEvent] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        where = f"{source}:{number}"
        events.append(_parse_line(line, where, number, events[-1].frame if events else 1, last_frame))
    return events


def _parse_line(line: str, where: str, number: int, previous_frame: int, last_frame: int | None) -> ScriptEvent:
    fields = line.split()
    if len(fields) not in (2, 3):
        raise TesseraError(where, f"expected `frame key [tap|down|up]`, got {line!r}")
    frame_text, key_name, *rest = fields
    if not frame_text.isdigit() or int(frame_text) < 1:
        raise TesseraError(where, f"frame must be a whole number from 1, not {frame_text!r}")
    frame = int(frame_text)
    if frame < previous_frame:
        raise TesseraError(where, f"frame {frame} comes after frame {previous_frame}; keep the lines in frame order")
    if last_frame is not None and frame > last_frame:
        raise TesseraError(where, f"frame {frame} is after the last frame drawn (--frames {last_frame})")
    if key_name.lower() == RESIZE:
        return ScriptEvent(frame, None, RESIZE, number, _parse_size(rest, where))
    binding = find(key_name)
    if binding is None:
        raise TesseraError(where, f"unknown key or action {key_name!r} (see `tessera view --help`)")
    mode = rest[0].lower() if rest else "tap"
    if mode not in MODES:
        raise TesseraError(where, f"unknown mode {rest[0]!r}; use tap, down or up")
    if mode != "tap" and not binding.hold:
        raise TesseraError(where, f"{binding.key} acts once per press; `{mode}` is only for held keys (W A S D Q E)")
    return ScriptEvent(frame, binding, mode, number)


def _parse_size(rest: list[str], where: str) -> tuple[int, int]:
    from argparse import ArgumentTypeError

    from tessera.commands.args import size

    if len(rest) != 1:
        raise TesseraError(where, "resize needs a size, e.g. `resize 640x360`")
    try:
        return size(rest[0])
    except ArgumentTypeError as exc:
        raise TesseraError(where, f"resize: the size {exc}") from None


def load_script(path: str | os.PathLike, last_frame: int | None = None) -> list[ScriptEvent]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TesseraError(path, "script file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TesseraError(path, f"cannot read script: {exc}") from None
    return parse_script(text, str(path), last_frame)


class ScriptPlayer:
    """Hands out the events due at each frame, in order."""

    def __init__(self, events: list[ScriptEvent]):
        self._events = list(events)
        self._next = 0

    def due(self, frame: int) -> list[ScriptEvent]:
        out = []
        while self._next < len(self._events) and self._events[self._next].frame <= frame:
            out.append(self._events[self._next])
            self._next += 1
        return out

    @property
    def finished(self) -> bool:
        return self._next >= len(self._events)
