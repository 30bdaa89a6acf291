"""A scene for whatever file the user opens: a scene file, or a model on its own.

`open_scene(path)` is what `--scene FILE` and the positional FILE of `render` and `view` mean:
- a model (.glb/.gltf/.fbx/.obj, recognised by content before extension) becomes a scene of
  its own (`scene_for_model`): the model, with all its nodes and materials, standing on the
  ground at the origin; the file's camera and lights where it has them (`use_file_camera`,
  `use_file_lights`), else a camera framing it and the scene format's default sun and ambient;
  a ground plane receiving its shadows; the linear colour pipeline (its textures are sRGB);
- a scene file (.toml) is read as always, and completed (`complete_scene`) where it says
  nothing about the camera or has no light at all: framed and lit like a model.

The model is scaled uniformly to `PLACED_RADIUS` (the radius of its bounding sphere), so that
what tessera measures in metres -- the AO radius, shadow bias, the falloff of point lights, the
free camera's speed -- suits a millimetre part and a kilometre terrain alike; its own cameras
and lights are placed by the same transform. `tessera inspect` reports the model's own size.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError
from tessera.scene.framing import framing_camera, ground_object, scene_bounds
from tessera.scene.mesh import FileCamera, FileLight, Mesh
from tessera.scene.scene import (Camera, DirectionalLight, Material, PointLight, Scene, SceneObject, SpotLight,
                                 Transform)

PLACED_RADIUS = 2.0  # metres: about a column of the default scene
MODEL_SUFFIXES = (".fbx", ".gltf", ".glb", ".obj")
SCENE_SUFFIXES = (".toml",)
MAX_FILE_LIGHTS = 8  # of each kind, as the lit pass has room for (renderer.check_light_counts)


@dataclass(frozen=True)
class ModelOptions:
    """How a model becomes a scene; `ground` None means: on for a model, off for a scene file."""

    ground: bool | None = None
    use_file_lights: bool = True
    use_file_camera: bool = True


def open_scene(path, options: ModelOptions = ModelOptions()) -> Scene:
    """The scene a file means: a scene file (completed), or a model in a scene of its own."""
    from tessera.scene.loader import load_scene

    path = Path(path)
    if is_model_file(path):
        return scene_for_model(path, options)
    if path.suffix.lower() not in SCENE_SUFFIXES and path.is_file():
        raise TesseraError(path, f"unknown file type '{path.suffix or 'no extension'}': tessera opens scene files "
                                 f"({', '.join(SCENE_SUFFIXES)}) and models ({', '.join(MODEL_SUFFIXES)})")
    return complete_scene(load_scene(path), ground=bool(options.ground))


def is_model_file(path: Path) -> bool:
    """A model by its first bytes (GLB, binary or ASCII FBX) or, failing that, its extension."""
    from tessera.assets.models.fbx_document import BINARY_MAGIC

    try:
        with open(path, "rb") as handle:
            head = handle.read(64)
    except OSError:
        return path.suffix.lower() in MODEL_SUFFIXES  # the loader then says what is wrong
    if head.startswith(b"glTF") or head.startswith(BINARY_MAGIC) or head.lstrip().startswith(b"; FBX"):
        return True
    return path.suffix.lower() in MODEL_SUFFIXES


def scene_for_model(path: Path, options: ModelOptions = ModelOptions()) -> Scene:
    from tessera.assets.models import load_model

    mesh = load_model(path)
    if mesh.triangle_count == 0:
        raise TesseraError(path, "has no triangles to draw" + (f" ({'; '.join(mesh.unsupported)})"
                                                             if mesh.unsupported else ""))
    placement = _placement(mesh)
    model = SceneObject(name=path.stem, model=path, transform=placement,
                        material=Material(explicit=frozenset()), mesh=mesh)
    low, high = scene_bounds([model])
    scene = Scene(path=path, color_pipeline="linear", objects=[model], camera=framing_camera(low, high))
    place = _placing_function(placement)
    cameras = mesh.cameras if options.use_file_camera else []
    if cameras:
        scene.camera = _scene_camera(cameras[0], place, high - low)
        scene.notes.append(f"{path.name}: the file's camera '{cameras[0].name}' is used "
                           "(--no-file-camera: an orbit framing the model)")
    lights = mesh.lights if options.use_file_lights else []
    if lights:
        _use_file_lights(scene, lights, place, low, high)
        named = ", ".join(f"{light.kind} '{light.name}'" for light in lights)
        scene.notes.append(f"{path.name}: the file's lights are used instead of the default sun: {named} "
                           "(--no-file-lights: the default sun)")
    if options.ground is not False:
        scene.objects.append(ground_object(low, high))
    return scene


def complete_scene(scene: Scene, ground: bool = False) -> Scene:
    """A scene file's camera framed on its objects when it gave none, the default sun when it
    has no light at all, and a ground plane when asked: its meshes are loaded for their bounds
    (and kept on the objects, so the GPU upload does not load them again)."""
    if scene.camera_given and scene.lights_given and not ground:
        return scene
    _load_meshes(scene)
    low, high = scene_bounds(scene.objects)
    if not scene.camera_given:
        scene.camera = framing_camera(low, high, scene.camera.fov_deg, scene.camera.period_s)
        scene.camera_given = True
    if not scene.lights_given:
        scene.sun = DirectionalLight()
        scene.lights_given = True
    if ground:
        scene.objects.append(_with_mesh(ground_object(low, high)))
    return scene


def _load_meshes(scene: Scene) -> None:
    from tessera.gpu_scene import object_mesh

    models: dict = {}
    for obj in scene.objects:
        if obj.mesh is None:
            obj.mesh = object_mesh(obj, models)


def _with_mesh(obj: SceneObject) -> SceneObject:
    from tessera.scene.primitives import PRIMITIVES

    obj.mesh = PRIMITIVES[obj.primitive](**obj.primitive_args)
    return obj


def _placement(mesh: Mesh) -> Transform:
    """Scale to PLACED_RADIUS, centred on x and z, standing on y = 0."""
    low, high = (np.asarray(v, np.float64) for v in mesh.bounds())
    radius = float(np.linalg.norm(high - low)) * 0.5
    scale = PLACED_RADIUS / radius if radius > 1e-12 else 1.0
    centre = (low + high) * 0.5
    return Transform(translation=(float(-centre[0] * scale), float(-low[1] * scale), float(-centre[2] * scale)),
                     scale=(scale, scale, scale))


def _placing_function(placement: Transform):
    scale, offset = placement.scale[0], np.asarray(placement.translation)

    def place(point) -> tuple[float, float, float]:
        return tuple(float(v) for v in np.asarray(point, np.float64) * scale + offset)

    place.scale = scale
    return place


def _scene_camera(camera: FileCamera, place, extent) -> Camera:
    """The file's first camera, fixed where the file puts it (the viewer can still fly)."""
    eye, target = place(camera.eye), place(camera.target)
    near = camera.near * place.scale
    far = camera.far * place.scale if camera.far is not None else near + 100.0 * PLACED_RADIUS
    far = max(far, near * 1.001)
    return Camera(mode="fixed", position=eye, target=target, fov_deg=min(max(camera.fov_deg, 1.0), 179.0),
                  near=max(near, 1e-4), far=far)


def _use_file_lights(scene: Scene, lights: list[FileLight], place, low, high) -> None:
    """The file's lights instead of the default sun: the first directional one is the sun, the
    first MAX_FILE_LIGHTS point and spot lights are kept (the rest are listed)."""
    scene.sun = None
    reach = 4.0 * PLACED_RADIUS  # for lights without a range: well past the model
    units = gltf_light_units(scene.path)
    for light in lights:
        position = place(light.position)
        light_range = light.range * place.scale if light.range is not None else \
            reach + math.dist(position, tuple((np.asarray(low) + np.asarray(high)) * 0.5))
        color, intensity = light.color, light.intensity * units
        if light.kind == "directional" and scene.sun is None:
            scene.sun = DirectionalLight(direction=light.direction, color=color, intensity=intensity,
                                         casts_shadows=light.casts_shadows)
        elif light.kind == "point" and len(scene.point_lights) < MAX_FILE_LIGHTS:
            scene.point_lights.append(PointLight(position=position, color=color, intensity=intensity,
                                                 range=light_range, casts_shadows=light.casts_shadows))
        elif light.kind == "spot" and len(scene.spot_lights) < MAX_FILE_LIGHTS:
            outer = min(max(light.outer_deg, 0.5), 90.0)
            scene.spot_lights.append(SpotLight(position=position, direction=light.direction, color=color,
                                               intensity=intensity, range=light_range,
                                               inner_deg=min(light.inner_deg, outer), outer_deg=outer,
                                               casts_shadows=light.casts_shadows))
        else:
            scene.notes.append(f"{scene.path.name}: {light.kind} light '{light.name}' (not drawn: one sun and "
                               f"{MAX_FILE_LIGHTS} point and spot lights at most)")


def gltf_light_units(path) -> float:
    """tessera's light intensity for one unit of a model file's. KHR_lights_punctual gives lux
    (directional) and candela (point, spot): an irradiance E, which a white Lambertian shows as
    E / pi, while tessera's intensity I is what it shows (the thesis' k_d I N.L; passes/pbr.py
    keeps the same units). So a glTF light of E is I = E / pi: lit as the glTF reference lights
    it, by both the thesis' Lambert and pbr. FBX light intensities have no such unit: as stated."""
    return 1.0 / math.pi if path is not None and Path(path).suffix.lower() in (".gltf", ".glb") else 1.0
