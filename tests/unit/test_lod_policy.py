"""The --lod grammar and what each policy means for drawing (no GL needed)."""

import pytest

from tessera.errors import TesseraError
from tessera.passes.displacement import (DEFAULT_PARALLAX_TEXELS_PER_STEP, LodPolicy, lod_uniforms, LodView,
                                         parse_lod, patches_per_draw)
from tessera.renderer import RenderSettings
from pyglm import glm


@pytest.mark.parametrize("text, expected", [
    ("parallax", LodPolicy("parallax", DEFAULT_PARALLAX_TEXELS_PER_STEP)),
    ("parallax:2", LodPolicy("parallax", 2.0)),
    (" parallax:0.5 ", LodPolicy("parallax", 0.5)),
    ("screen:4", LodPolicy("screen", 4.0)),
    ("seed", LodPolicy("seed")),
    ("fixed:16", LodPolicy("fixed", 16.0)),
    ("silhouette", LodPolicy("silhouette", DEFAULT_PARALLAX_TEXELS_PER_STEP)),
    ("silhouette:0.5", LodPolicy("silhouette", 0.5)),
])
def test_policies_parse(text, expected):
    assert parse_lod(text) == expected


@pytest.mark.parametrize("text", ["parallax:0", "parallax:17", "parallax:x", "parallax:", "pom", "silhouette:0", "silhouette:20"])
def test_bad_parallax_steps_are_refused_by_name(text):
    with pytest.raises(TesseraError) as error:
        parse_lod(text)
    assert "--lod" in str(error.value)


def test_parallax_draws_no_patches_and_needs_no_chunks():
    policy = parse_lod("parallax")
    assert not policy.tessellates and parse_lod("screen").tessellates and parse_lod("seed").tessellates
    assert policy.max_level(64) == 1.0
    assert patches_per_draw(policy, 64, software=True) is None
    uniforms = lod_uniforms(policy, LodView(glm.vec3(0.0), 100.0), 64)
    assert uniforms["u_parallax_texels_per_step"] == DEFAULT_PARALLAX_TEXELS_PER_STEP
    assert uniforms["u_parallax_max_steps"] >= 8


def test_the_default_is_auto_and_tessellation_stays_one_flag_away():
    assert RenderSettings().lod == "auto"
    assert RenderSettings(lod="screen:5").lod_policy().tessellates


def test_silhouette_marches_from_level_one_patches_and_chunks_for_its_walls():
    """`silhouette` draws patches (the hull, walls at open borders: inner level 3 at most) and
    marches; every patch is one triangle unless walled, so the chunking must allow for 12
    vertices a patch (level 3's), not 3."""
    policy = parse_lod("silhouette")
    assert policy.tessellates and policy.marches and policy.max_level(64) == 3.0
    assert patches_per_draw(policy, 64, software=True) == 65_535 // 12
    uniforms = lod_uniforms(policy, LodView(glm.vec3(0.0), 100.0), 64)
    assert uniforms["u_lod_policy"] == 0 and uniforms["u_lod_fixed"] == 1.0 and uniforms["u_cull_patches"]
