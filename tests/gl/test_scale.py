"""At scale (issue 15, Deliver 3): meshes several nodes or objects use are uploaded once and
drawn instanced, and look exactly like copies; every pass culls instances to its own frustum
(the camera's, the sun's, a spot light's, each cube face of a point light); draws are sorted so
that each material is bound once per pass; the engine-sized model loads within a second."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from model_files import GltfWriter, QUAD_INDICES, QUAD_UVS, png_bytes
from scenes import render
from tessera import gpu_scene as gpu_scene_module
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import (Ambient, Camera, DirectionalLight, Material, PointLight, Scene, SceneObject,
                                 SpotLight, Transform)

SIZE = (160, 90)
CAMERA = Camera(mode="fixed", position=(0.0, 1.5, 5.0), target=(0.0, 0.3, 0.0), fov_deg=45.0)
LIT = RenderSettings(techniques=frozenset({"lighting", "normalmap", "pbr", "shadows"}), msaa=0)


def bumpy_panel_gltf(folder, nodes: list[dict], shared: bool, name: str):
    """A 1 x 1 panel with a normal map of slanted ridges (so a wrong tangent frame shows), placed
    by `nodes` (glTF node fields): as one mesh all nodes use (`shared`), or one copy per node."""
    writer = GltfWriter()
    positions = np.array([[-0.5, 0, 0], [0.5, 0, 0], [0.5, 1, 0], [-0.5, 1, 0]], np.float32)
    size = 32
    v, u = (np.mgrid[0:size, 0:size] + 0.5) / size
    lean = 0.5 * np.sin(2 * np.pi * 3 * (u + v))
    normal = np.stack([lean, 0.6 * lean, np.sqrt(1 - 1.36 * lean ** 2)], axis=2)
    (folder / "ridges.png").write_bytes(png_bytes(np.round((normal * 0.5 + 0.5) * 255).astype(np.uint8)))
    writer.doc["images"], writer.doc["textures"] = [{"uri": "ridges.png"}], [{"source": 0}]
    writer.doc["materials"] = [{"normalTexture": {"index": 0}, "doubleSided": False,
                                "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.7, 0.5, 1.0], "metallicFactor": 0.0,
                                                         "roughnessFactor": 0.5}}]

    def mesh() -> int:
        attributes = {"POSITION": writer.accessor(positions, "VEC3"),
                      "NORMAL": writer.accessor(np.tile(np.float32([0, 0, 1]), (4, 1)), "VEC3"),
                      "TEXCOORD_0": writer.accessor(QUAD_UVS, "VEC2")}
        return writer.mesh(attributes, QUAD_INDICES, material=0)

    one = mesh() if shared else None
    for fields in nodes:
        writer.node(mesh=one if shared else mesh(), **fields)
    return writer.write_gltf(folder / f"{name}.gltf")


PLACEMENTS = [{"translation": [-1.3, 0, 0]},
              {"translation": [0.0, 0, 0], "rotation": [0, math.sin(0.3), 0, math.cos(0.3)]},
              {"translation": [1.3, 0, 0], "scale": [-1.0, 1.0, 1.0]},  # mirrored: faces the other way round
              {"translation": [0.0, 1.2, -0.5], "scale": [0.7, 0.7, 0.7]}]


def one_model_scene(path) -> Scene:
    obj = SceneObject(path.stem, model=path, material=Material(explicit=frozenset()))
    return Scene(path=None, camera=CAMERA, sun=DirectionalLight(direction=(-0.5, -0.6, -1.0)),
                 ambient=Ambient(intensity=0.3), objects=[obj], color_pipeline="linear")


def test_a_mesh_several_nodes_use_is_uploaded_once_and_looks_like_copies(gl, no_gl_errors, tmp_path):
    """The same four placements, once as one mesh used by four nodes (one mirrored), once as four
    copies: the shared file uploads the panel once and draws it in two instanced draws (the
    mirrored node winds the other way), and the images agree (normal map included, so the
    mirrored instance's tangent frame is checked)."""
    shared = bumpy_panel_gltf(tmp_path, PLACEMENTS, True, "shared")
    copies = bumpy_panel_gltf(tmp_path, PLACEMENTS, False, "copies")
    images = {}
    for path in (shared, copies):
        renderer = Renderer(gl, one_model_scene(path), LIT)
        scene = renderer.gpu_scene
        uploaded = sum(g.mesh.triangle_count for g in scene._geometries.values())
        images[path.stem] = (render(gl, one_model_scene(path), LIT, SIZE).astype(float), uploaded, len(scene.batches))
        renderer.release()
    (shared_image, shared_uploaded, shared_batches), (copies_image, copies_uploaded, copies_batches) = \
        images["shared"], images["copies"]
    assert shared_uploaded == 2 and copies_uploaded == 8
    assert shared_batches == 2 and copies_batches == 4
    assert np.abs(shared_image - copies_image).max() <= 2
    panel = np.abs(shared_image - shared_image[0, 0]).max(axis=2) > 10
    assert panel.mean() > 0.1  # the panels are there


class DrawLog:
    """Per pass (DrawPass.name): how many instance rows draw_scene drew, and draw calls."""

    def __init__(self, monkeypatch):
        self.rows: dict[str, list[int]] = {}
        self.draws: dict[str, list[int]] = {}
        original = gpu_scene_module._plan

        def plan(gpu_scene, draw, visible, unculled):
            draws, rows = original(gpu_scene, draw, visible, unculled)
            self.rows.setdefault(draw.name, []).append(len(rows))
            self.draws.setdefault(draw.name, []).append(len(draws))
            return draws, rows

        monkeypatch.setattr(gpu_scene_module, "_plan", plan)


def test_objects_placing_one_model_are_one_upload_and_one_draw(gl, no_gl_errors, testdata, monkeypatch):
    path = testdata / "gltf" / "BoxTextured.glb"
    objects = [SceneObject(f"box{k}", model=path, material=Material(explicit=frozenset()),
                           transform=Transform(translation=(1.2 * k - 1.8, 0.5, 0.0), scale=(0.5,) * 3)) for k in range(4)]
    scene = Scene(path=None, camera=CAMERA, sun=DirectionalLight(), objects=objects, color_pipeline="linear")
    log = DrawLog(monkeypatch)
    renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset({"lighting", "pbr"}), msaa=0))
    assert len(renderer.gpu_scene._geometries) == 1 and len(renderer.gpu_scene.batches) == 1
    renderer.release()
    render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "pbr"}), msaa=0), SIZE)
    assert log.rows["main"] == [4] and log.draws["main"] == [1]


def box(name, x, z=0.0, casts=True) -> SceneObject:
    return SceneObject(name, primitive="box", primitive_args={"size": (0.5, 0.5, 0.5)}, casts_shadows=casts,
                       transform=Transform(translation=(x, 0.25, z)), material=Material(albedo_color=(0.7, 0.6, 0.5)))


def test_every_pass_culls_to_its_own_frustum(gl, no_gl_errors, monkeypatch):
    """Five boxes on a line, the camera looking at the two in the middle. The main pass draws
    what the camera sees; the sun's pass every caster (its map is fitted to them all); a spot
    light aimed at the far-left box draws that one; a point light's cube faces each draw the
    boxes on their side."""
    boxes = [box(f"box{k}", x) for k, x in enumerate((-8.0, -0.4, 0.4, 8.0, 16.0))]
    camera = Camera(mode="fixed", position=(0.0, 0.8, 2.5), target=(0.0, 0.25, 0.0), fov_deg=30.0)
    spot = SpotLight(position=(-8.0, 3.0, 0.0), direction=(0.0, -1.0, 0.0), outer_deg=20.0, inner_deg=10.0,
                     range=6.0, casts_shadows=True)
    point = PointLight(position=(4.0, 0.25, 0.0), range=30.0, casts_shadows=True)
    scene = Scene(path=None, camera=camera, sun=DirectionalLight(), spot_lights=[spot], point_lights=[point],
                  objects=boxes)
    log = DrawLog(monkeypatch)
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows", "spotlights", "pointlights"}), msaa=0,
                              shadow_cache=False)
    render(gl, scene, settings, SIZE)
    assert log.rows["main"] == [2]
    assert log.rows["shadow"] == [5]
    spot_passes = [name for name in log.rows if name.startswith("spot")]
    assert [log.rows[name] for name in spot_passes] == [[1]]
    faces = [log.rows.get(f"point shadow face {i}", [0])[0] for i in range(6)]
    # +X sees the boxes at 8 and 16, -X the three at -8, -0.4, 0.4; +-Y and +-Z the ones whose
    # box reaches into their 90-degree cones (none: they sit on the light's axis line far away).
    assert faces[0] == 2 and faces[1] == 3 and sum(faces) <= 5 + 2, faces


def test_a_pass_binds_each_material_once(gl, no_gl_errors, monkeypatch):
    """Parts of two materials interleaved in the scene's order are drawn grouped by material:
    the textures of each are bound once in the main pass."""
    objects = [SceneObject(f"box{k}", primitive="box", transform=Transform(translation=(k - 2.0, 0.5, 0.0)),
                           material=Material(albedo_color=(0.8, 0.2, 0.2) if k % 2 else (0.2, 0.2, 0.8)))
               for k in range(5)]
    scene = Scene(path=None, camera=CAMERA, sun=DirectionalLight(), objects=objects)
    bound = []
    original = gpu_scene_module.GpuMaterial.bind

    def bind(self, with_maps):
        bound.append(id(self))
        return original(self, with_maps)

    monkeypatch.setattr(gpu_scene_module.GpuMaterial, "bind", bind)
    render(gl, scene, RenderSettings(techniques=frozenset({"lighting"}), msaa=0), SIZE)
    assert len(bound) == 2 and len(set(bound)) == 2


def test_the_engine_sized_model_loads_within_a_second(tmp_path):
    """benchmarks/make_scale_scenes.py's stand-in for 2CylinderEngine.glb (121k triangles, 115
    placed primitives, 34 materials, shared meshes): parsed, completed and validated in under
    a second (the best of three, on this machine's CPU: the GPU plays no part)."""
    import subprocess
    import sys
    from pathlib import Path

    from tessera.assets.models import load_model

    script = Path(__file__).resolve().parents[2] / "benchmarks" / "make_scale_scenes.py"
    subprocess.run([sys.executable, str(script), str(tmp_path)], check=True, capture_output=True, timeout=120)
    times = []
    for _ in range(3):
        start = time.perf_counter()
        mesh = load_model(tmp_path / "engine.glb")
        times.append(time.perf_counter() - start)
    assert abs(mesh.triangle_count - 121_000) < 0.005 * 121_000
    assert len(mesh.submeshes) == 115 and len(mesh.materials) == 34
    assert mesh.shared is not None and mesh.shared.mesh.triangle_count < 0.75 * mesh.triangle_count
    assert min(times) < 1.0, times


def test_a_texture_many_materials_and_files_use_is_uploaded_once(gl, no_gl_errors, tmp_path):
    """Two glTF files, each with three materials of different colours sharing one embedded base
    colour image (the same PNG bytes in both files): one texture on the GPU."""
    from model_files import quad_writer, quadrants

    image = png_bytes(quadrants(16))
    paths = []
    for number in range(2):
        writer = quad_writer()
        view = writer.view(image)
        writer.doc["images"] = [{"bufferView": view, "mimeType": "image/png"}]
        writer.doc["textures"] = [{"source": 0}]
        writer.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                             "baseColorFactor": [1.0, 0.3 * k + 0.1, 1.0, 1.0]}}
                                   for k in range(3)]
        for k in (1, 2):  # two more quads, one per further material
            writer.node(mesh=writer.mesh({"POSITION": 0, "TEXCOORD_0": 2}, QUAD_INDICES, material=k),
                        translation=[1.2 * k, 0, 0])
        writer.doc["meshes"][0]["primitives"][0]["material"] = 0
        paths.append(writer.write_glb(tmp_path / f"file{number}.glb"))
    objects = [SceneObject(p.stem, model=p, material=Material(explicit=frozenset()),
                           transform=Transform(translation=(0.0, 1.5 * n, 0.0))) for n, p in enumerate(paths)]
    scene = Scene(path=None, camera=CAMERA, sun=DirectionalLight(), objects=objects, color_pipeline="linear")
    renderer = Renderer(gl, scene, LIT)
    materials = {id(b.material) for b in renderer.gpu_scene.batches}
    textures = {id(b.material.textures["albedo"]) for b in renderer.gpu_scene.batches}
    renderer.release()
    assert len(materials) == 3 and len(textures) == 1
