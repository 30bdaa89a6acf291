"""Golden images of the test courtyard (160x90): each technique alone, all together, every
view, both LOD policies and both normal paths. Tolerances live in tests/golden/tolerances.toml.
Approve an intended change with `pytest --approve-golden` after looking at the .actual.png."""

import pytest

from scenes import courtyard, render, write_textures
from tessera.renderer import RenderSettings

ALL = frozenset({"displacement", "lighting", "shadows", "normalmap"})

CASES = {
    "none": RenderSettings(techniques=frozenset()),
    "displacement": RenderSettings(techniques=frozenset({"displacement"})),
    "lighting": RenderSettings(techniques=frozenset({"lighting"})),
    "shadows": RenderSettings(techniques=frozenset({"lighting", "shadows"})),
    "normalmap": RenderSettings(techniques=frozenset({"lighting", "normalmap"})),
    "all": RenderSettings(techniques=ALL),
    "all-seed-lod": RenderSettings(techniques=ALL, lod="seed"),
    "all-height-normals": RenderSettings(techniques=ALL, normals="height"),
    "view-wireframe": RenderSettings(techniques=ALL, view="wireframe", lod="screen:16"),
    "view-wireframe-only": RenderSettings(techniques=ALL, view="wireframe-only", lod="screen:16"),
    "view-normals-gs": RenderSettings(techniques=ALL, view="normals"),
    "view-normals-height": RenderSettings(techniques=ALL, view="normals", normals="height"),
    "view-tesslevel": RenderSettings(techniques=ALL, view="tesslevel"),
    "view-tesslevel-seed": RenderSettings(techniques=ALL, view="tesslevel", lod="seed"),
    "view-shadowmap": RenderSettings(techniques=ALL, view="shadowmap"),
    "view-tbn": RenderSettings(techniques=ALL, view="tbn", lod="fixed:3"),
}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    return courtyard(write_textures(tmp_path_factory.mktemp("textures")))


@pytest.mark.parametrize("case", sorted(CASES))
def test_golden(gl, no_gl_errors, golden, scene, case):
    golden(case, render(gl, scene, CASES[case]))


def test_every_view_and_policy_differs_from_the_plain_lit_image(gl, scene):
    """Guards the goldens themselves: a view that silently renders the lit image is a bug."""
    import numpy as np

    lit = render(gl, scene, CASES["all"])
    for case in ("view-normals-gs", "view-tesslevel", "view-shadowmap", "view-wireframe", "view-tbn", "none", "all-seed-lod"):
        other = render(gl, scene, CASES[case])
        assert np.abs(other.astype(int) - lit.astype(int)).mean() > 0.5, case
