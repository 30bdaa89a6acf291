"""Undisplaced parts drawn from their coarse triangles (scene/coplanar.py, gpu_scene.coarse_index_buffer):
the same image up to rounding, fewer fragment shader runs, and displaced parts' patches untouched.

On llvmpipe every triangle touching a 4x4 block runs the fragment shader over all of it, so a
16 x 16 floor drawn as two triangles shades fewer blocks twice; GL_FRAGMENT_SHADER_INVOCATIONS
shows it (and is what the change is for: a frame without it reads the same count as the grid's).
"""

import numpy as np

from scenes import courtyard, write_textures
from tessera import gpu_scene
from tessera.gl.targets import OffscreenTarget
from tessera.renderer import Renderer, RenderSettings

SIZE = (160, 90)
FRAGMENT_SHADER_INVOCATIONS = 0x82F4  # ARB_pipeline_statistics_query


def divided_courtyard(tmp_path, divisions=16):
    scene = courtyard(write_textures(tmp_path))
    scene.objects[0].primitive_args = {"size": 4.0, "divisions": divisions}
    return scene


def frame_and_invocations(gl, renderer, target):
    from OpenGL import GL  # after the context: PyOpenGL picks its loader at first import (gl/debug.py)

    query = GL.glGenQueries(1)[0]
    GL.glBeginQuery(FRAGMENT_SHADER_INVOCATIONS, query)
    renderer.render(target.fbo, target.size)
    GL.glEndQuery(FRAGMENT_SHADER_INVOCATIONS)
    gl.ctx.finish()
    count = GL.glGetQueryObjectuiv(query, GL.GL_QUERY_RESULT)
    GL.glDeleteQueries(1, [query])
    return target.read_rgb().astype(int), count


def test_an_undisplaced_grid_floor_draws_the_same_image_with_fewer_shader_runs(gl, tmp_path, monkeypatch):
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows", "normalmap"}), msaa=0)
    renderer = Renderer(gl, divided_courtyard(tmp_path), settings)
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    try:
        renderer.render(target.fbo, target.size)  # the sun's map made (and cached) before counting
        coarse, coarse_runs = frame_and_invocations(gl, renderer, target)
        with monkeypatch.context() as patch:
            patch.setattr(gpu_scene.GpuGeometry, "coarse_range", lambda self, first, count: (first, count))
            renderer.render(target.fbo, target.size)  # the sun's map drawn from the grid too
            grid, grid_runs = frame_and_invocations(gl, renderer, target)
    finally:
        target.release()
        renderer.release()
    difference = np.abs(coarse - grid).max(axis=2)
    # Rounding only: interpolation of affine attributes, a sample on an edge covered by the other side.
    assert (difference > 2).mean() < 2e-3 and difference.mean() < 0.05, \
        f"max {difference.max()}, {(difference > 2).sum()} pixels over 2"
    assert coarse_runs < 0.9 * grid_runs, (coarse_runs, grid_runs)


def test_displaced_parts_keep_their_grid_for_tessellation(gl, tmp_path, monkeypatch):
    patched = []
    chunks = gpu_scene._patch_commands
    monkeypatch.setattr(gpu_scene, "_patch_commands",
                        lambda first, count, *rest: patched.append((first, count)) or chunks(first, count, *rest))
    settings = RenderSettings(techniques=frozenset({"displacement", "lighting"}), msaa=0, lod="screen:8")
    renderer = Renderer(gl, divided_courtyard(tmp_path, divisions=4), settings)
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    try:
        renderer.render(target.fbo, target.size)
        floor = renderer.gpu_scene.objects[0]
        assert (0, floor.index_count) in floor.geometry.coarse  # it has coarse triangles, and ...
        assert patched and set(patched) == {(0, floor.index_count)}  # ... its patches are its grid's
    finally:
        target.release()
        renderer.release()
