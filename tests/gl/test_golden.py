"""Golden images of the test courtyard (160x90): each technique alone, all together, every
view, both LOD policies and both normal paths. The courtyard gets a warm point light by the box
and a cool spot light behind the column (its shadow falls towards the camera), both casting shadows, and glossy materials; the seed's
cases do not switch those techniques on, so their images are as before. Tolerances live in tests/golden/tolerances.toml.
Approve an intended change with `pytest --approve-golden` after looking at the .actual.png."""

import pytest

from scenes import courtyard, render, write_textures
from tessera.renderer import RenderSettings
from tessera.scene.scene import PointLight, SpotLight

ALL = frozenset({"displacement", "lighting", "shadows", "normalmap"})
FUTURE = frozenset({"specular", "pointlights", "spotlights", "ao"})



def thesis(**settings) -> RenderSettings:
    """The thesis' normals (geometry shader), shadow tessellation (as the camera sees) and
    trilinear maps, so these images stay fixed when tessera's measured defaults move (and alike
    on every device class: `--texture-filter auto` is bilinear on software renderers only);
    `defaults` covers those."""
    settings.setdefault("normals", "gs")
    settings.setdefault("texture_filter", "trilinear")
    settings.setdefault("lod", "screen:8")
    settings.setdefault("shadow_lod", None)
    return RenderSettings(**settings)


CASES = {
    "none": thesis(techniques=frozenset()),
    "displacement": thesis(techniques=frozenset({"displacement"})),
    "lighting": thesis(techniques=frozenset({"lighting"})),
    "shadows": thesis(techniques=frozenset({"lighting", "shadows"})),
    "normalmap": thesis(techniques=frozenset({"lighting", "normalmap"})),
    "all": thesis(techniques=ALL),
    "all-seed-lod": thesis(techniques=ALL, lod="seed"),
    "all-height-normals": thesis(techniques=ALL, normals="height"),
    "all-parallax": thesis(techniques=ALL, lod="parallax"),
    "view-normals-parallax": thesis(techniques=ALL, view="normals", lod="parallax"),
    "view-wireframe": thesis(techniques=ALL, view="wireframe", lod="screen:16"),
    "view-wireframe-only": thesis(techniques=ALL, view="wireframe-only", lod="screen:16"),
    "view-normals-gs": thesis(techniques=ALL, view="normals"),
    "view-normals-height": thesis(techniques=ALL, view="normals", normals="height"),
    "view-tesslevel": thesis(techniques=ALL, view="tesslevel"),
    "view-tesslevel-seed": thesis(techniques=ALL, view="tesslevel", lod="seed"),
    "view-shadowmap": thesis(techniques=ALL, view="shadowmap"),
    "view-tbn": thesis(techniques=ALL, view="tbn", lod="fixed:3"),
    "specular": thesis(techniques=frozenset({"lighting", "specular"})),
    "specular-pointlights": thesis(techniques=frozenset({"pointlights", "specular"})),
    "pointlights": thesis(techniques=frozenset({"pointlights"})),
    "pointlights-shadows": thesis(techniques=frozenset({"pointlights", "shadows"})),
    "spotlights": thesis(techniques=frozenset({"spotlights"})),
    "spotlights-shadows": thesis(techniques=frozenset({"spotlights", "shadows"})),
    "ao": thesis(techniques=frozenset({"lighting", "ao"})),
    "view-ao": thesis(techniques=ALL | FUTURE, view="ao"),
    "future-all": thesis(techniques=ALL | FUTURE),
    "defaults": RenderSettings(techniques=ALL),  # tessera's measured defaults (parallax, coarse shadow LOD)
}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    scene = courtyard(write_textures(tmp_path_factory.mktemp("textures")))
    scene.point_lights = [PointLight(position=(1.1, 0.7, 0.5), color=(1.0, 0.65, 0.35), intensity=2.5, range=3.5, casts_shadows=True)]
    scene.spot_lights = [SpotLight(position=(-1.8, 2.2, -1.5), direction=(1.6, -2.2, 2.1), color=(0.75, 0.85, 1.0),
                                   intensity=14.0, range=8.0, inner_deg=18.0, outer_deg=26.0, casts_shadows=True)]
    for obj in scene.objects:
        obj.material.specular_color, obj.material.shininess = (0.35, 0.35, 0.35), 64.0
    return scene


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden(gl, no_gl_errors, golden, scene, case):
    golden(case, render(gl, scene, CASES[case]))


def test_every_view_and_policy_differs_from_the_plain_lit_image(gl, scene):
    """Guards the goldens themselves: a view that silently renders the lit image is a bug."""
    import numpy as np

    lit = render(gl, scene, CASES["all"])
    for case in ("view-normals-gs", "view-tesslevel", "view-shadowmap", "view-wireframe", "view-tbn", "none", "all-seed-lod",
                 "future-all", "view-ao", "all-parallax", "view-normals-parallax"):
        other = render(gl, scene, CASES[case])
        assert np.abs(other.astype(int) - lit.astype(int)).mean() > 0.5, case
