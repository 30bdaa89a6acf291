"""Small scenes built in code for GL tests, with textures generated deterministically."""

from __future__ import annotations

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
