"""Where the viewer's overlays go, from the window's size: the renderer's HUD (top left), the
settings panel (right) and the error banner, so that none covers another at any size.

Pure arithmetic on rectangles (window pixels, y down from the top left), no imgui: the panel
measures its own content with imgui and says how wide it would like to be; this module decides
how wide it may be and where it goes. Per frame:

1. `plan_overlays` before the scene is drawn: beside the panel there is a column for the HUD
   when it is at least MIN_HUD_COLUMN_PX wide (at the HUD's scale); the HUD then wraps (or
   abbreviates) into that column. Otherwise (a small window) the HUD takes the full width and
   the panel goes below it.
2. `place_panel` once the HUD is drawn and its extent known: beside it, or below it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

MARGIN = 8  # between overlays and from the window's edges, as the HUD's own margin
MAX_PANEL_SHARE = 0.6  # of the window's width: a small window keeps a view of the scene
MIN_PANEL_WIDTH = 120
# The HUD's column beside the panel, at the HUD's full scale (passes.text.text_scale): about 25
# characters of the baked font. Narrower, and the panel goes below the HUD instead.
MIN_HUD_COLUMN_PX = 360
MIN_PANEL_HEIGHT = 60


@dataclass(frozen=True)
class Rect:
    x: float
    y: float
    w: float
    h: float

    @property
    def right(self) -> float:
        return self.x + self.w

    @property
    def bottom(self) -> float:
        return self.y + self.h

    def intersects(self, other: Rect) -> bool:
        return self.x < other.right and other.x < self.right and self.y < other.bottom and other.y < self.bottom

    def inside(self, width: float, height: float, slack: float = 0.5) -> bool:
        """Within a width x height window."""
        return self.x >= -slack and self.y >= -slack and self.right <= width + slack and self.bottom <= height + slack

    def scaled(self, factor: float) -> Rect:
        return Rect(self.x * factor, self.y * factor, self.w * factor, self.h * factor)

    def as_list(self) -> list[float]:
        return [round(self.x, 1), round(self.y, 1), round(self.w, 1), round(self.h, 1)]


@dataclass(frozen=True)
class Plan:
    window: tuple[float, float]
    panel_width: float  # 0 when the panel is hidden
    hud_max_width: float  # what the HUD may take across
    beside: bool  # the panel beside the HUD (True) or below it


def panel_width_for(window_width: float, wanted: float) -> float:
    """What the panel gets of the width it wants: never more than MAX_PANEL_SHARE of the window
    (nor the window less its margins), never less than MIN_PANEL_WIDTH where the window allows."""
    room = window_width - 2 * MARGIN
    return max(min(MIN_PANEL_WIDTH, room), min(wanted, window_width * MAX_PANEL_SHARE, room))


def plan_overlays(window: tuple[float, float], panel_wanted: float | None, hud_scale: float) -> Plan:
    """`panel_wanted`: the panel's measured width, or None when it is hidden."""
    width, _ = window
    full = max(0.0, width - 2 * MARGIN)
    if panel_wanted is None:
        return Plan(window, 0.0, full, beside=True)
    panel = panel_width_for(width, panel_wanted)
    column = width - panel - 3 * MARGIN
    if column >= MIN_HUD_COLUMN_PX * hud_scale:
        return Plan(window, panel, column, beside=True)
    return Plan(window, panel, full, beside=False)


def place_panel(plan: Plan, hud: Rect | None) -> Rect:
    """The panel's rectangle: at the right edge, from the top (beside the HUD) or from below the
    HUD's extent (a drawn HUD: `hud`, None when the text technique is off)."""
    width, height = plan.window
    top = MARGIN if plan.beside or hud is None else hud.bottom + MARGIN
    top = min(top, max(MARGIN, height - MARGIN - MIN_PANEL_HEIGHT))  # a HUD filling the window: overlap last
    return Rect(width - MARGIN - plan.panel_width, top, plan.panel_width, max(0.0, height - MARGIN - top))


def place_banner(window: tuple[float, float], hud: Rect | None) -> Rect:
    """The shader-error banner (panel hidden): across the bottom, up to the HUD's lower edge."""
    width, height = window
    top = MARGIN if hud is None else hud.bottom + MARGIN
    return Rect(MARGIN, top, max(0.0, width - 2 * MARGIN), max(0.0, height - MARGIN - top))


MAX_HELP_PAIRS = 4
MIN_HELP_TEXT_WIDTH = 140  # a help text column narrower than this wraps every line: no more pairs


def help_columns(text_widths: list[float], key_width: float, room: tuple[float, float], line_height: float,
                 cell_pad_x: float, cell_pad_y: float, lines_at) -> tuple[int, float]:
    """How many (key, what it does) column pairs the help card needs to show every row in
    `room` (its content area), and how wide each text column is: the fewest pairs that fit,
    else the arrangement that needs the least scrolling. `lines_at(index, width)`: the lines
    text `index` wraps into at `width` (imgui measures it)."""
    widest = max(text_widths, default=0.0)
    best: tuple[float, int, float] | None = None  # (height, pairs, text width)
    for pairs in range(1, MAX_HELP_PAIRS + 1):
        text_width = min(widest, room[0] / pairs - key_width - 4 * cell_pad_x)
        if pairs > 1 and text_width < MIN_HELP_TEXT_WIDTH:
            break
        text_width = max(text_width, 1.0)
        rows = math.ceil(len(text_widths) / pairs)
        height = sum(max(math.ceil(lines_at(i, text_width) - 1e-6) for i in range(row, len(text_widths), rows))
                     * line_height + 2 * cell_pad_y for row in range(rows))
        height += line_height  # slack: imgui's wrapping in a table cell may take a line more than measured
        if height <= room[1]:
            return pairs, text_width
        if best is None or height < best[0]:
            best = (height, pairs, text_width)
    return (best[1], best[2]) if best else (1, widest)
