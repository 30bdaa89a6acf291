"""`--texture-filter` (RenderSettings.texture_filter, gpu_materials.TEXTURE_FILTERS): material maps
minified from two mip levels (trilinear) or from the nearer one (bilinear, the default on software
renderers such as llvmpipe, where it saves half the texel fetches).

Tested where the filters' definitions give the answer: stripes one texel wide average to a flat
grey at mip level 1, so a floor seen at a mip level between 0.5 and 1 shows flat grey when one
level is read and part of the stripes when levels 0 and 1 are blended."""

from __future__ import annotations

import moderngl
import numpy as np
import pytest
from PIL import Image

from scenes import courtyard, render, write_textures
from tessera.errors import TesseraError
from tessera.gpu_materials import chosen_texture_filter, texture_filter_text
from tessera.passes.text import hud_lines
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject

STRIPES = 64  # texels across the map: columns alternately black and white


def striped_floor(folder) -> Scene:
    """A 4x4 floor seen from straight above, its map tiled so that ~1.6 texels fall on a pixel at
    160x90 (fov 25 degrees from 6 units: 33.8 pixels a unit; 64 x 3.4 / 4 = 54 texels a unit):
    mip level log2(1.6) = 0.68, between 0.5 and 1."""
    stripes = np.zeros((STRIPES, STRIPES), np.uint8)
    stripes[:, 0::2] = 255
    path = folder / "stripes.png"
    Image.fromarray(np.repeat(stripes[..., None], 3, axis=2)).save(path)
    return Scene(path=None, camera=Camera(mode="fixed", position=(0.0, 6.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=25.0),
                 ambient=Ambient(intensity=0.0), sun=DirectionalLight(direction=(0.0, -1.0, 0.0)),
                 objects=[SceneObject("floor", primitive="plane", primitive_args={"size": 4.0},
                                      material=Material(albedo=path, albedo_color=(1.0, 1.0, 1.0), tiling=(3.4, 3.4)))])


def floor_image(gl, folder, texture_filter: str) -> np.ndarray:
    settings = RenderSettings.from_values(techniques=frozenset(), msaa=0, texture_filter=texture_filter)
    image = render(gl, striped_floor(folder), settings).astype(float)
    return image[:, 20:140]  # the floor: 4 units of the 4.7 across


def test_bilinear_reads_one_mip_level_and_trilinear_blends_two(gl, no_gl_errors, tmp_path):
    one_level = floor_image(gl, tmp_path, "bilinear")
    blended = floor_image(gl, tmp_path, "trilinear")
    # Level 1 of one-texel stripes is their mean: flat grey.
    assert abs(one_level.mean() - 127.5) < 2.0, one_level.mean()
    assert one_level.std() < 1.0, f"bilinear shows stripes (std {one_level.std():.1f}): it read level 0"
    # Blended, level 0's stripes show through, by the share of level 0 (1 - the level's fraction).
    assert abs(blended.mean() - 127.5) < 4.0, blended.mean()
    assert blended.std() > 8.0, f"trilinear is flat (std {blended.std():.1f}): it read one level"


def test_auto_is_bilinear_on_software_and_trilinear_on_hardware():
    assert chosen_texture_filter("auto", software=True) == "bilinear"
    assert chosen_texture_filter("auto", software=False) == "trilinear"
    assert chosen_texture_filter("trilinear", software=True) == "trilinear"
    assert texture_filter_text("auto", True) == "maps bilinear (auto: software renderer)"
    assert texture_filter_text("trilinear", True) == "maps trilinear"


def test_the_filter_follows_the_settings_and_spares_height_maps(gl, no_gl_errors, tmp_path):
    renderer = Renderer(gl, courtyard(write_textures(tmp_path)), RenderSettings.from_values(msaa=0))
    try:
        floor = next(b.material for b in renderer.gpu_scene.batches if b.material.has_map["height"])
        assert gl.caps.software  # CI's llvmpipe: auto means bilinear here
        for setting, minify in (("auto", moderngl.LINEAR_MIPMAP_NEAREST), ("trilinear", moderngl.LINEAR_MIPMAP_LINEAR),
                                ("bilinear", moderngl.LINEAR_MIPMAP_NEAREST)):
            renderer.update(texture_filter=setting)
            assert floor.textures["albedo"].filter[0] == minify, setting
            assert floor.textures["normal"].filter[0] == minify, setting
            assert floor.height.filter[0] == moderngl.LINEAR_MIPMAP_LINEAR, f"{setting}: the height map's filter changed"
    finally:
        renderer.release()


def test_the_hud_says_which_filter_the_maps_use(gl, tmp_path):
    renderer = Renderer(gl, courtyard(write_textures(tmp_path)), RenderSettings.from_values(msaa=0))
    try:
        frame = renderer._frame(renderer.settings, (320, 180), 0.0, None)
        text = " / ".join(line.text for line in hud_lines(frame, {}, gl.caps.renderer))
        assert "maps bilinear (auto: software renderer)" in text
    finally:
        renderer.release()


def test_an_unknown_filter_is_one_line_naming_the_flag():
    with pytest.raises(TesseraError) as caught:
        RenderSettings.from_values(texture_filter="anisotropic")
    assert caught.value.one_line() == ("--texture-filter: unknown filter 'anisotropic'; "
                                       "known: auto, trilinear, bilinear")


def test_a_files_sampler_that_blends_levels_reads_one_under_bilinear(gl, no_gl_errors):
    """glTF samplers are sampler objects (gpu_materials.SamplerCache); they override the texture's
    own filter, so they follow the setting too -- and keep what the file asked for otherwise."""
    from tessera.gpu_materials import SamplerCache
    from tessera.scene.material import Sampler

    samplers = SamplerCache(gl.ctx, software=True)
    try:
        blended = samplers.get(Sampler(wrap_s="mirror", min_filter="linear_mipmap_linear"), mip_count=8)
        nearest = samplers.get(Sampler(wrap_s="mirror", min_filter="nearest_mipmap_linear", mag_filter="nearest"), 8)
        one_level = samplers.get(Sampler(wrap_s="clamp", min_filter="linear_mipmap_nearest"), 8)
        samplers.set_mip_blend(False)
        assert blended.filter == (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
        assert nearest.filter == (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        assert one_level.filter == (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
        samplers.set_mip_blend(True)
        assert blended.filter == (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        assert nearest.filter == (moderngl.NEAREST_MIPMAP_LINEAR, moderngl.NEAREST)
        assert one_level.filter == (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR), "the file's own choice"
    finally:
        samplers.release()
