"""Small scenes built in code for GL tests, with textures generated deterministically."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from PIL import Image

from tessera.gl.targets import OffscreenTarget
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject, Transform


def brick_height(size: int = 128, rows: int = 4, columns: int = 2) -> np.ndarray:
    """Bricks high (1), mortar grooves low (0), bevelled edges: float in [0, 1]."""
    y, x = np.mgrid[0:size, 0:size] / size
    row = np.floor(y * rows)
    fx = (x * columns + 0.5 * (row % 2)) % 1.0
    fy = (y * rows) % 1.0
    edge = np.minimum(np.minimum(fx, 1 - fx) * columns * 2, np.minimum(fy, 1 - fy) * rows) * 4
    return np.clip(edge, 0.0, 1.0)


def normal_map_from_height(height: np.ndarray, strength: float) -> np.ndarray:
    dy, dx = np.gradient(height)
    n = np.stack([-dx * strength, dy * strength, np.ones_like(height)], axis=2)  # +v is up in UV
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return ((n * 0.5 + 0.5) * 255).round().astype(np.uint8)


def write_textures(folder: Path) -> dict[str, Path]:
    folder.mkdir(parents=True, exist_ok=True)
    height = brick_height()
    paths = {"height": folder / "brick-height.png", "normal": folder / "brick-normal.png",
             "albedo": folder / "brick-albedo.png", "white": folder / "white.png"}
    Image.fromarray((height * 255).round().astype(np.uint8)).save(paths["height"])
    Image.fromarray(normal_map_from_height(height, 24.0)).save(paths["normal"])
    albedo = np.stack([0.55 + 0.3 * height, 0.35 + 0.2 * height, 0.3 + 0.1 * height], axis=2)
    Image.fromarray((albedo * 255).round().astype(np.uint8)).save(paths["albedo"])
    Image.fromarray(np.full((8, 8), 255, np.uint8)).save(paths["white"])
    return paths


def courtyard(textures: dict[str, Path]) -> Scene:
    """A floor with displaced bricks, a box and a column, a slanted sun, a fixed camera."""
    bricks = Material(albedo=textures["albedo"], height=textures["height"], normal=textures["normal"],
                      displacement=0.08, tiling=(2.0, 2.0))
    return Scene(
        path=None,
        camera=Camera(mode="fixed", position=(2.2, 2.0, 3.2), target=(0.0, 0.3, 0.0), fov_deg=55.0),
        ambient=Ambient(intensity=0.25),
        sun=DirectionalLight(direction=(-0.6, -1.0, -0.4)),
        objects=[
            SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2}, material=bricks),
            SceneObject("box", primitive="box", primitive_args={"size": (0.6, 0.6, 0.6)},
                        transform=Transform(translation=(0.4, 0.5, -0.2), rotation_deg=(0.0, 30.0, 0.0)),
                        material=Material(albedo_color=(0.35, 0.5, 0.8))),
            SceneObject("column", primitive="column", primitive_args={"height": 1.6, "radius": 0.22},
                        transform=Transform(translation=(-0.9, 0.0, -0.6)), material=Material(albedo_color=(0.85, 0.82, 0.75))),
        ],
    )


def render(gl, scene: Scene, settings: RenderSettings, size=(160, 90), t: float = 0.0) -> np.ndarray:
    renderer = Renderer(gl, scene, settings)
    target = OffscreenTarget(gl.ctx, size, settings.msaa, srgb=renderer.output_srgb)
    try:
        renderer.render(target.fbo, target.size, t)
        return target.read_rgb()
    finally:
        target.release()
        renderer.release()


# Relief-shadow scenes (tests/gl/test_relief_shadows.py, benchmarks/relief_shadows.py): a 2x2
# floor seen from straight above, its height field in stripes along u, under a sun travelling
# along -x (it is at +x) at a chosen elevation, so where the field shadows itself is known.
RELIEF_STEP = 0.1  # the field's full height, world units
RELIEF_TILE = 1.0  # world units per texture tile
RELIEF_CAMERA = Camera(mode="fixed", position=(0.0, 6.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=25.0)


def step_height(size: int = 128) -> np.ndarray:
    """Height 1 on the first half of each row of texels, 0 on the second: a tile's step."""
    height = np.zeros((size, size))
    height[:, : size // 2] = 1.0
    return height


def wave_height(size: int = 128) -> np.ndarray:
    """A sine along u: its steepest slope atan(pi RELIEF_STEP / RELIEF_TILE), 17 degrees."""
    u = np.arange(size) / size
    return np.tile(0.5 + 0.5 * np.sin(2.0 * math.pi * u), (size, 1))


def groove_height(size: int = 512, slope_deg: float = 50.0) -> np.ndarray:
    """A V-groove across each tile's middle (along v), its walls at `slope_deg` on the floor
    (RELIEF_STEP high), level at height 1 elsewhere: the brick map's head joints, sharpened."""
    return np.tile(groove_profile((np.arange(size) + 0.5) / size, slope_deg), (size, 1))


def groove_profile(u: np.ndarray, slope_deg: float = 50.0) -> np.ndarray:
    """groove_height's field (0..1) at tile coordinates `u`."""
    per_tile = math.tan(math.radians(slope_deg)) * RELIEF_TILE / RELIEF_STEP  # height units per tile
    return np.clip(np.abs(u % 1.0 - 0.5) * per_tile, 0.0, 1.0)


def relief_floor(folder: Path, height: np.ndarray, sun_elevation: float, camera: Camera = RELIEF_CAMERA) -> Scene:
    """The floor with `height` (float 0..1) tiled across it under a sun at `sun_elevation`
    (radians); the albedo a little brighter where the field is high (192 against 160 unlit),
    so the unlit image tells high from low."""
    folder.mkdir(parents=True, exist_ok=True)
    albedo = np.repeat((200 + 40 * height)[..., None], 3, axis=2)
    paths = folder / "relief-height.png", folder / "relief-albedo.png"
    Image.fromarray((height * 255).round().astype(np.uint8)).save(paths[0])
    Image.fromarray(albedo.round().astype(np.uint8)).save(paths[1])
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 2.0, "divisions": 2},
                        material=Material(albedo=paths[1], height=paths[0], displacement=RELIEF_STEP,
                                          tiling=(2.0 / RELIEF_TILE, 2.0 / RELIEF_TILE)))
    sun = (-math.cos(sun_elevation), -math.sin(sun_elevation), 0.0)
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=0.25), sun=DirectionalLight(direction=sun),
                 objects=[floor])
