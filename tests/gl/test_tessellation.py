"""Tessellation correctness on llvmpipe: chunked draws are complete and right, seams are watertight."""

import numpy as np
import pytest

from scenes import render, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.passes import displacement
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Camera, Material, Scene, SceneObject


@pytest.fixture(scope="module")
def textures(tmp_path_factory):
    return write_textures(tmp_path_factory.mktemp("textures"))


def big_plane_scene(textures, divisions):
    plane = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": divisions},
                        material=Material(height=textures["height"], displacement=0.15, tiling=(3.0, 3.0)))
    camera = Camera(mode="fixed", position=(0.0, 3.0, 3.0), target=(0.0, 0.0, 0.0), fov_deg=60.0)
    return Scene(path=None, camera=camera, objects=[plane])


def test_vertex_and_triangle_counts_per_patch():
    assert [displacement.vertices_per_patch(n) for n in (1, 2, 3, 4, 64)] == [3, 7, 12, 19, 3169]
    assert [displacement.triangles_per_patch(n) for n in (1, 2, 3, 4)] == [1, 6, 13, 24]


def test_chunks_stay_under_the_llvmpipe_vertex_limit():
    for lod in ("fixed:16", "fixed:64", "seed", "screen:4"):
        policy = displacement.parse_lod(lod)
        patches = displacement.patches_per_draw(policy, 64, software=True)
        assert patches * displacement.vertices_per_patch(policy.max_level(64)) <= 65_535
        assert (patches + 1) * displacement.vertices_per_patch(policy.max_level(64)) > 65_535
    assert displacement.patches_per_draw(displacement.parse_lod("seed"), 64, software=False) is None


def render_with_chunks(gl, scene, patches, monkeypatch):
    monkeypatch.setattr(displacement, "patches_per_draw", lambda *a, **k: patches)
    renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset({"displacement", "lighting"}), lod="fixed:16", msaa=0))
    target = OffscreenTarget(gl.ctx, (200, 150), 0)
    query = gl.ctx.query(primitives=True)
    with query:
        renderer.render(target.fbo, target.size, 0.0)
    image = target.read_rgb()
    primitives = query.primitives
    target.release()
    renderer.release()
    return image, primitives


def test_large_displaced_plane_renders_the_same_whole_as_in_chunks(gl, no_gl_errors, textures, monkeypatch):
    # 16x16 quads = 512 patches at level 16: 512 x 217 = 111k vertices, far over one draw's 65,535.
    scene = big_plane_scene(textures, 16)
    assert 512 * displacement.vertices_per_patch(16) > 65_535
    chunk = displacement.patches_per_draw(displacement.parse_lod("fixed:16"), gl.caps.max_tess_gen_level, True)
    chunked, chunked_primitives = render_with_chunks(gl, scene, chunk, monkeypatch)
    one_by_one, single_primitives = render_with_chunks(gl, scene, 1, monkeypatch)  # trivially under the limit
    # Every patch is on screen and tessellated completely (the lit pass culls none here).
    assert chunked_primitives == single_primitives == 512 * displacement.triangles_per_patch(16)
    assert np.array_equal(chunked, one_by_one)
    assert chunked.std() > 5  # a real image, not a cleared target


@pytest.mark.parametrize("lod", ["fixed:7", "fixed:16", "screen:8", "seed"])
def test_displaced_surface_is_watertight(gl, no_gl_errors, textures, lod):
    # Seen from above, a black displaced floor must cover every pixel; a crack shows the sky.
    plane = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 4},
                        material=Material(height=textures["height"], displacement=0.1, albedo_color=(0, 0, 0),
                                          ambient_k=0.0, diffuse_k=0.0))
    camera = Camera(mode="fixed", position=(0.0, 5.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=60.0)
    scene = Scene(path=None, camera=camera, objects=[plane])
    image = render(gl, scene, RenderSettings(techniques=frozenset({"displacement"}), lod=lod, msaa=0), size=(400, 400))
    inside = image[120:280, 120:280]
    assert int((inside.sum(axis=2) > 0).sum()) == 0


def test_screen_policy_culls_patches_and_the_seed_rule_does_not(gl, no_gl_errors, textures):
    """Frustum and back-face culling in the control shader belong to the screen policy; the
    thesis' rule tessellated everything, and `seed` reproduces it."""
    def primitives(lod, target_point, position=(0.0, 0.5, 0.0)):
        scene = big_plane_scene(textures, 8)
        scene.camera = Camera(mode="fixed", position=position, target=target_point, fov_deg=40.0)
        renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset({"displacement"}), lod=lod, msaa=0))
        target = OffscreenTarget(gl.ctx, (64, 64), 0)
        query = gl.ctx.query(primitives=True)
        with query:
            renderer.render(target.fbo, target.size, 0.0)
        count = query.primitives
        target.release()
        renderer.release()
        return count

    sky = (0.0, 5.0, -0.01)  # looking straight up: the whole plane is outside the frustum
    assert primitives("screen:8", sky) == 0
    # The seed rule's levels depend on distance alone: looking away tessellates exactly as much.
    assert primitives("seed", sky) == primitives("seed", (0.0, 0.0, -0.01)) > 128 * displacement.triangles_per_patch(15)
    below = (0.0, -1.0, 0.0)  # under the plane: every patch faces away
    assert primitives("screen:8", (0.0, -1.0, -3.0), below) == 0
    assert primitives("screen:8", (0.0, 0.0, -3.0)) > 0
