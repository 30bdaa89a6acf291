"""Filling in what a scene leaves out, from its bounds: a camera that frames it, the default
sun, a ground plane. Pure math on loaded meshes (no GL).

Used by a model opened directly (tessera.assets.model_scene) and by a scene file without a
[camera] or without any light, so both get the same view: the camera orbits the centre of the
scene's bounding box at the distance where its bounding sphere fills the vertical field of view
(with a margin), looking down at `ELEVATION_DEG`; the sun is the scene format's default one
(its shadow map is fitted to the casters' bounds by the shadow pass, as for every scene).
"""

from __future__ import annotations

import math

import numpy as np

from tessera.scene.scene import Camera, Material, SceneObject, Transform

ELEVATION_DEG = 25.0  # above the horizon: the top and two sides of a box are seen
MARGIN = 1.15  # the bounding sphere's radius times this fills half the field of view
GROUND_EXTENT = 4.0  # the ground plane's side, in bounding-sphere diameters
GROUND_COLOR = (0.62, 0.62, 0.6)


def object_world_bounds(obj: SceneObject) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of `obj.mesh` (loaded) placed by the object's transform."""
    low, high = obj.mesh.bounds()
    corners = np.array([[x, y, z, 1.0] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
    matrix = np.array(obj.transform.matrix().to_list(), np.float64).T  # glm is column-major
    placed = corners @ matrix.T
    return placed[:, :3].min(axis=0), placed[:, :3].max(axis=0)


def scene_bounds(objects: list[SceneObject]) -> tuple[np.ndarray, np.ndarray]:
    boxes = [object_world_bounds(o) for o in objects]
    return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)


def framing_camera(low, high, fov_deg: float = Camera().fov_deg, period_s: float = Camera().period_s) -> Camera:
    """An orbit around the box's centre from which its bounding sphere fits the view."""
    low, high = np.asarray(low, np.float64), np.asarray(high, np.float64)
    centre = (low + high) * 0.5
    radius = max(float(np.linalg.norm(high - low)) * 0.5, 1e-6)
    distance = MARGIN * radius / math.sin(math.radians(fov_deg) * 0.5)
    elevation = math.radians(ELEVATION_DEG)
    return Camera(mode="orbit", target=tuple(float(v) for v in centre), radius=distance * math.cos(elevation),
                  height=float(centre[1] + distance * math.sin(elevation)), period_s=period_s, fov_deg=fov_deg,
                  near=max(distance - 4.0 * radius, distance * 0.01), far=distance + 8.0 * radius)


def ground_object(low, high) -> SceneObject:
    """A plane under the box that receives shadows (and casts none), a little below its
    bottom so a model's own bottom face never fights it for depth."""
    low, high = np.asarray(low, np.float64), np.asarray(high, np.float64)
    centre = (low + high) * 0.5
    size = GROUND_EXTENT * max(float(np.linalg.norm(high - low)), 1e-6)
    below = low[1] - 1e-3 * size
    return SceneObject(name="ground", primitive="plane", primitive_args={"size": size},
                       transform=Transform(translation=(float(centre[0]), float(below), float(centre[2]))),
                       material=Material(albedo_color=GROUND_COLOR, metallic=0.0, roughness=1.0),
                       casts_shadows=False)
