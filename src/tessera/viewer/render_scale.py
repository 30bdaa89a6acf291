"""The viewer's dynamic render scale: the 3D passes drawn at a fraction of the window's size
(and upscaled) so that a software renderer still holds a frame rate the user can work at.

Pure logic, no GL: the viewer feeds it each drawn frame's time and asks which scale to draw the
next one at. The model is that a frame's cost grows with its pixels, i.e. with scale squared; it
overstates what the scale changes, since part of a frame (the panel, Python, the shadow maps)
does not scale with it. That error is what keeps the controller from oscillating:

- over budget, the scale drops to where the model says the frame fits; the frame then costs a
  little more than predicted, so the next decision drops it again -- from above, step by step;
- well under budget (below the hysteresis band), it rises only as far as the model says stays
  inside the budget, and the real frame costs less than that: a rise never overshoots.

Below the smallest multisampled scale (MSAA_FLOOR), one rung more: multisampling off (llvmpipe,
every technique at 320x180: 71-76 ms without MSAA against 125 ms with 4x). Its model says MSAA
doubles a frame -- more than it does, for the same reason: a rise back to MSAA never overshoots.
The HUD then says `MSAA off (asked 4x)`. Below that, without MSAA, the scale goes on down to
MIN_SCALE: at 25 % with MSAA off the lit pass' fragments are still ~60 % of llvmpipe's frame
(every technique, 1280x720 window: lit pass 36.7 ms of process CPU at 320x180, 27.3 at
256x144, 17.9 at 192x108), so a busy machine could not hold the target there.

Scales are multiples of `step`, so noise of a few per cent does not make a new target every
frame, and each decision takes the median of `window` frames (a stray slow frame -- a shader
rebuild, a resize -- does not halve the resolution).
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field

SOFTWARE_TARGET_FPS = 20.0  # `--target-fps` on a software rasterizer when not given (hardware: off)
MSAA_FLOOR = 0.25  # the smallest scale drawn with the window's MSAA
# The smallest of all, without MSAA: 192x108 for a 1280x720 window. Blurred, but the scene and
# its lighting still read; the HUD and the panel are drawn at the window's size whatever it is.
MIN_SCALE = 0.15
SCALE_STEP = 0.05
HYSTERESIS = 0.25  # rise only when frames take less than (1 - this) of the budget
# Drop only when frames take more than (1 + this) of the budget: a scale that settled just under
# the budget must not flip down and up with a few per cent of noise.
OVERSHOOT = 0.05
DECISION_FRAMES = 4
MSAA_OFF_COST = 0.5  # the model's frame cost without MSAA, of the cost with (measured: ~0.6)


@dataclass
class RenderScale:
    """`scale` (of the window's width and height) for a frame-rate target; `target_fps` None or
    0 turns it off (scale 1 always)."""

    target_fps: float | None
    min_scale: float = MIN_SCALE
    msaa_floor: float = MSAA_FLOOR
    max_scale: float = 1.0
    step: float = SCALE_STEP
    hysteresis: float = HYSTERESIS
    overshoot: float = OVERSHOOT
    window: int = DECISION_FRAMES
    scale: float = 1.0
    multisample: bool = True  # False: the last rung, the window's MSAA off at the smallest scale
    msaa_rung: bool = True  # whether that rung exists (the viewer: the window's MSAA is on)
    _frames: list = field(default_factory=list)
    _skip: int = 0

    def __post_init__(self):
        assert 0 < self.min_scale <= self.max_scale <= 1.0
        self.scale = self._clamp(self.scale)

    @property
    def enabled(self) -> bool:
        return bool(self.target_fps)

    @property
    def budget_ms(self) -> float:
        return 1000.0 / self.target_fps

    def retarget(self, target_fps: float | None) -> None:
        """A new target (None or 0: off, back to the full size); the frames so far were for the old one."""
        self.target_fps = target_fps or None
        self._frames = []
        if not self.enabled:
            self.scale, self.multisample = self.max_scale, True

    def _clamp(self, scale: float) -> float:
        return min(self.max_scale, max(self.min_scale, scale))

    def _grid(self) -> list[float]:
        """The scales it may choose, largest first (the bounds themselves included)."""
        count = int(math.floor((self.max_scale - self.min_scale) / self.step + 1e-9))
        values = [round(self.max_scale - i * self.step, 6) for i in range(count + 1)]
        return values + ([self.min_scale] if values[-1] > self.min_scale + 1e-9 else [])

    def _ladder(self) -> list[tuple[float, bool]]:
        """Every (scale, multisample) state, dearest first: MSAA goes off at the MSAA floor, and
        only then does the scale drop below it."""
        if not self.msaa_rung:
            return [(scale, True) for scale in self._grid()]
        floor = max(self.msaa_floor, self.min_scale)
        return [(scale, True) for scale in self._grid() if scale >= floor - 1e-9] + \
            [(scale, False) for scale in self._grid() if scale <= floor + 1e-9]

    @staticmethod
    def _cost(state: tuple[float, bool]) -> float:
        scale, multisample = state
        return scale * scale * (1.0 if multisample else MSAA_OFF_COST)

    @property
    def state(self) -> tuple[float, bool]:
        # Below the MSAA floor never multisampled, even where the rung appeared (MSAA turned on)
        # after the scale went down without it.
        below_floor = self.scale < self.msaa_floor - 1e-9
        return self.scale, (self.multisample and not below_floor) or not self.msaa_rung

    def pixels(self, size: tuple[int, int]) -> tuple[int, int]:
        """The 3D passes' size for a window of `size` at the current scale."""
        return max(1, round(size[0] * self.scale)), max(1, round(size[1] * self.scale))

    def add_frame(self, frame_ms: float) -> bool:
        """Take one drawn frame's time; True when the scale changed (the next frame draws at it)."""
        if not self.enabled:
            return False
        if self._skip:  # the first frame at a new scale pays for its new targets
            self._skip -= 1
            return False
        self._frames.append(float(frame_ms))
        if len(self._frames) < self.window:
            return False
        measured, self._frames = statistics.median(self._frames), []
        chosen = self._decide(measured)
        if chosen == self.state:
            return False
        (self.scale, self.multisample), self._skip = chosen, 1
        return True

    def _decide(self, measured_ms: float) -> tuple[float, bool]:
        budget, current = self.budget_ms, self.state
        if (1.0 - self.hysteresis) * budget <= measured_ms <= (1.0 + self.overshoot) * budget:
            return current  # inside the band: keep it
        # Aim at the band's middle, so the next frames land inside it rather than on its edge.
        aim = (1.0 - self.hysteresis / 2.0) * budget
        ladder = self._ladder()
        at = min(range(len(ladder)), key=lambda i: (abs(ladder[i][0] - current[0]), ladder[i][1] != current[1]))
        fitting = [i for i, state in enumerate(ladder) if measured_ms * self._cost(state) / self._cost(current) <= aim]
        best = fitting[0] if fitting else len(ladder) - 1
        if measured_ms > budget:
            return ladder[max(best, min(at + 1, len(ladder) - 1))]  # over budget: at least one rung down
        return ladder[min(best, at)]  # under the band: up as far as it fits, never down

    def describe(self, size: tuple[int, int]) -> str:
        """The HUD's and the panel's words for it: `scale 60% (768x432) for 20 FPS`."""
        if not self.enabled:
            return "scale 100% (target FPS off)"
        width, height = self.pixels(size)
        msaa = "" if self.state[1] else ", MSAA off"
        return f"scale {self.scale * 100:.0f}% ({width}x{height}{msaa}) for {self.target_fps:g} FPS"


def default_target_fps(requested: float | None, software: bool, scripted: bool) -> float | None:
    """`--target-fps` as given (0: off); not given: SOFTWARE_TARGET_FPS on a software renderer in
    an interactive session, off on hardware and in a `--frames` run (which must draw the same
    pixels on any machine)."""
    if requested is not None:
        return requested or None
    return SOFTWARE_TARGET_FPS if software and not scripted else None
