"""Viewer cameras: the scene's orbit (pausable, speed adjustable) and a free-fly camera.

Pure math on PyGLM, no GL, so it is tested without a window. The orbit is expressed as a time
along the scene camera's orbit (`Camera.at(t)`), which is exactly what `tessera render --time`
and the benchmark use: a viewer frame in orbit mode is the same picture as a headless render at
that time. Free-fly starts from wherever the orbit is, so switching modes does not jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pyglm import glm

WORLD_UP = glm.vec3(0.0, 1.0, 0.0)
PITCH_LIMIT = math.radians(89.0)  # looking straight up/down would make "right" undefined
SPEED_STEP = 1.25  # one scroll notch or one [ / ] press
ORBIT_SPEED_RANGE = (1.0 / 16.0, 16.0)
FLY_SPEED_RANGE = (0.05, 200.0)  # world units per second
MOUSE_SENSITIVITY = math.radians(0.15)  # per pixel of cursor motion

# Unit directions in camera space (right, up, forward) for the held movement keys.
MOVES = {
    "forward": (0.0, 0.0, 1.0), "back": (0.0, 0.0, -1.0),
    "right": (1.0, 0.0, 0.0), "left": (-1.0, 0.0, 0.0),
    "up": (0.0, 1.0, 0.0), "down": (0.0, -1.0, 0.0),
}


def _clamp(value: float, low: float, high: float) -> float:
    return max(low, min(high, value))


@dataclass
class OrbitCamera:
    """Time along the scene's orbit; `speed` is a multiplier of the scene's own period."""

    t: float = 0.0
    speed: float = 1.0
    paused: bool = False

    def advance(self, dt: float) -> None:
        if not self.paused:
            self.t += dt * self.speed

    def scale_speed(self, steps: float) -> None:
        self.speed = _clamp(self.speed * SPEED_STEP ** steps, *ORBIT_SPEED_RANGE)


@dataclass
class FreeFlyCamera:
    """Position plus yaw/pitch; yaw 0 looks down -Z (OpenGL's convention), pitch up is positive."""

    position: glm.vec3 = field(default_factory=lambda: glm.vec3(0.0))
    yaw: float = 0.0
    pitch: float = 0.0
    speed: float = 2.0

    @classmethod
    def looking_at(cls, eye, target, speed: float = 2.0) -> "FreeFlyCamera":
        eye, target = glm.vec3(eye), glm.vec3(target)
        direction = target - eye
        if glm.length(direction) < 1e-9:
            return cls(eye, 0.0, 0.0, speed)
        direction = glm.normalize(direction)
        pitch = _clamp(math.asin(_clamp(direction.y, -1.0, 1.0)), -PITCH_LIMIT, PITCH_LIMIT)
        yaw = math.atan2(direction.x, -direction.z)
        return cls(eye, yaw, pitch, speed)

    def forward(self) -> glm.vec3:
        cos_pitch = math.cos(self.pitch)
        return glm.vec3(cos_pitch * math.sin(self.yaw), math.sin(self.pitch), -cos_pitch * math.cos(self.yaw))

    def right(self) -> glm.vec3:
        return glm.normalize(glm.cross(self.forward(), WORLD_UP))

    def move(self, direction: tuple[float, float, float], dt: float) -> None:
        """`direction` in camera space (right, up, forward); up/down follow the world's up, as in
        most fly cameras, so Q/E change height whatever the pitch."""
        right, up, forward = direction
        offset = self.right() * right + WORLD_UP * up + self.forward() * forward
        if glm.length(offset) > 0.0:
            self.position += glm.normalize(offset) * (self.speed * dt)

    def look(self, dx_pixels: float, dy_pixels: float, sensitivity: float = MOUSE_SENSITIVITY) -> None:
        """Cursor right turns right, cursor down looks down (screen y grows downwards)."""
        self.yaw = (self.yaw + dx_pixels * sensitivity) % (2.0 * math.pi)
        self.pitch = _clamp(self.pitch - dy_pixels * sensitivity, -PITCH_LIMIT, PITCH_LIMIT)

    def scale_speed(self, steps: float) -> None:
        self.speed = _clamp(self.speed * SPEED_STEP ** steps, *FLY_SPEED_RANGE)

    def eye_target(self) -> tuple[glm.vec3, glm.vec3]:
        return glm.vec3(self.position), self.position + self.forward()


class CameraController:
    """Which camera drives the view, and the viewer's camera keys (speed, reset, mode)."""

    def __init__(self, scene_camera, start_time: float = 0.0):
        self.scene_camera = scene_camera
        self.start_time = start_time
        self.orbit = OrbitCamera(t=start_time)
        self.free: FreeFlyCamera | None = None
        self.mode = "orbit"

    def fly_speed_default(self) -> float:
        """A quarter of the orbit radius per second: crossing the scene takes a few seconds."""
        return max(0.25, 0.25 * float(getattr(self.scene_camera, "radius", 8.0)))

    def enter_free(self) -> FreeFlyCamera:
        if self.mode != "free" or self.free is None:
            eye, target = self.scene_camera.at(self.orbit.t)
            speed = self.free.speed if self.free is not None else self.fly_speed_default()
            self.free = FreeFlyCamera.looking_at(eye, target, speed)
            self.mode = "free"
        return self.free

    def set_mode(self, mode: str) -> None:
        assert mode in ("orbit", "free"), mode
        if mode == "free":
            self.enter_free()
        else:
            self.mode = "orbit"

    def toggle_mode(self) -> None:
        self.set_mode("orbit" if self.mode == "free" else "free")

    def reset(self) -> None:
        """Back to the orbit at the start time and normal speed; pausing is left as it was."""
        self.mode = "orbit"
        self.orbit.t = self.start_time
        self.orbit.speed = 1.0
        self.free = None

    def scale_speed(self, steps: float) -> None:
        if self.mode == "free" and self.free is not None:
            self.free.scale_speed(steps)
        else:
            self.orbit.scale_speed(steps)

    def advance(self, dt: float, held_moves: set[str]) -> None:
        self.orbit.advance(dt)
        if held_moves:
            free = self.enter_free()
            direction = [sum(MOVES[m][axis] for m in held_moves) for axis in range(3)]
            free.move(tuple(direction), dt)

    def look(self, dx: float, dy: float) -> None:
        if dx or dy:
            self.enter_free().look(dx, dy)

    def pose(self):
        """None in orbit mode (the renderer follows the scene's orbit at `orbit.t`), else the
        free camera's (eye, target)."""
        if self.mode == "free" and self.free is not None:
            return self.free.eye_target()
        return None

    def describe(self) -> str:
        if self.mode == "free" and self.free is not None:
            p = self.free.position
            return f"free-fly at ({p.x:.2f}, {p.y:.2f}, {p.z:.2f}), {self.free.speed:.2f} units/s"
        state = "paused" if self.orbit.paused else f"x{self.orbit.speed:.2f}"
        return f"orbit t={self.orbit.t:.2f}s ({state})"
