"""Every built-in primitive and every mesh of the baked default scene faces outward.

Invariants, not goldens: the columns were inside-out (normals and winding both turned in, so
they agreed and lit plausibly) and golden images were approved with them. These checks cannot
be approved wrong: (a) counter-clockwise winding agrees with the stored normals, (b) every
connected part encloses a positive volume (closed parts exactly; open ones about their
centroid, see scene/orientation.py), flat parts face the way their primitive says.
The rendered half (a face turned to the sun is brighter with `lighting`) is tests/gl/test_orientation.py.
"""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

from tessera.assets.bake import default_scene as ds
from tessera.scene import orientation
from tessera.scene.mesh import Mesh
from tessera.scene.primitives import PRIMITIVES

# Where a flat primitive faces (it has no inside to measure): its docstring's promise.
FLAT_FACING = {"plane": (0.0, 1.0, 0.0)}

# Each primitive with its defaults and with unusual arguments (coarse, thin, deep flutes).
PRIMITIVE_CASES = [(name, {}) for name in PRIMITIVES] + [
    ("plane", {"size": 3.0, "divisions": 5}),
    ("box", {"size": (2.0, 0.1, 0.5)}),
    ("sphere", {"segments": 5, "rings": 3}),
    ("column", {"flutes": 3, "segments": 7, "rings": 1, "flute_depth": 0.2}),
    ("column", {"flute_depth": 0.0}),
]


def baked_scene_meshes(folder) -> dict[str, tuple[Mesh, str | None]]:
    """Every distinct mesh the baked scene draws, as the renderer loads it (FBX files through
    the model loader, so the writer's and reader's conventions are checked too)."""
    from tessera.assets.models import load_model

    ds._meshes_step(folder)
    meshes = {}
    for obj in ds.scene_description(folder).objects:
        if obj.model is not None:
            meshes.setdefault(obj.model.name, (load_model(obj.model), None))
        else:
            meshes.setdefault(f"{obj.name} ({obj.primitive})",
                              (PRIMITIVES[obj.primitive](**obj.primitive_args), obj.primitive))
    return meshes


@pytest.fixture(scope="module")
def baked_meshes(tmp_path_factory):
    return baked_scene_meshes(tmp_path_factory.mktemp("baked-meshes"))


def assert_faces_outward(mesh: Mesh, label: str, primitive: str | None) -> None:
    wrong = orientation.winding_disagreements(mesh)
    assert wrong == 0, f"{label}: {wrong} of {mesh.triangle_count} triangles are wound against their normals"
    found = orientation.parts(mesh)
    assert found, f"{label}: no triangles"
    for number, part in enumerate(found):
        where = f"{label} part {number} ({part.triangles} triangles, {'closed' if part.closed else 'open'})"
        if part.flat:
            expected = FLAT_FACING.get(primitive)
            assert expected is not None, f"{where} is flat: say which way it faces in FLAT_FACING"
            assert np.dot(part.facing, expected) > 0.999, f"{where} faces {part.facing}, not {expected}"
        else:
            assert part.volume > 0.0, f"{where} is inside-out: signed volume {part.volume:.4f}"


@pytest.mark.parametrize("name,args", PRIMITIVE_CASES, ids=lambda v: str(v) if not isinstance(v, dict) else
                         ",".join(f"{k}={a}" for k, a in v.items()) or "defaults")
def test_every_primitive_faces_outward(name, args):
    assert_faces_outward(PRIMITIVES[name](**args), f"primitive {name}{args or ''}", name)


def test_the_cases_cover_every_primitive():
    assert {name for name, _ in PRIMITIVE_CASES} == set(PRIMITIVES)


def test_every_mesh_of_the_baked_scene_faces_outward(baked_meshes):
    assert {"column.fbx", "wall_long.fbx", "wall_short.fbx"} <= set(baked_meshes)
    for label, (mesh, primitive) in baked_meshes.items():
        assert_faces_outward(mesh, label, primitive)


def test_solid_primitives_are_closed_with_their_exact_volume():
    """Closed, so the signed volume is exact: it must be the solid's own, not just positive."""
    box = orientation.parts(PRIMITIVES["box"](size=(1.0, 2.0, 3.0)))
    assert [p.closed for p in box] == [True] and box[0].volume == pytest.approx(6.0, rel=1e-6)
    sphere = orientation.parts(PRIMITIVES["sphere"](radius=1.0, segments=64, rings=32))
    assert [p.closed for p in sphere] == [True] and sphere[0].volume == pytest.approx(4 / 3 * math.pi, rel=0.01)
    column = orientation.parts(PRIMITIVES["column"](radius=0.5, height=2.0, flute_depth=0.0, segments=96))
    assert [p.closed for p in column] == [True] and column[0].volume == pytest.approx(math.pi * 0.5, rel=0.01)


def test_the_checks_catch_an_inside_out_mesh():
    """Flip a sphere's winding and normals together (they still agree): the volume catches it.
    Flip only the winding: the winding check catches it."""
    sphere = PRIMITIVES["sphere"]()
    both = Mesh("flipped", sphere.positions, -sphere.normals, sphere.uvs, sphere.tangents,
                sphere.indices.reshape(-1, 3)[:, ::-1].ravel().copy())
    assert orientation.winding_disagreements(both) == 0
    assert [p.outward for p in orientation.parts(both)] == [False]
    winding = Mesh("wound", sphere.positions, sphere.normals, sphere.uvs, sphere.tangents, both.indices)
    poles = 2 * 32  # the fans at the poles have no area, so no winding
    assert orientation.winding_disagreements(winding) == sphere.triangle_count - poles
    with pytest.raises(AssertionError, match="inside-out"):
        assert_faces_outward(both, "flipped sphere", "sphere")


def test_open_parts_are_measured_about_their_centroid():
    """A box without its bottom face: open, and still outward (the missing face's cone adds)."""
    box = PRIMITIVES["box"]()
    triangles = box.indices.reshape(-1, 3)
    keep = box.normals[triangles[:, 0], 1] > -0.5
    open_box = Mesh("open", box.positions, box.normals, box.uvs, box.tangents, triangles[keep].ravel().copy())
    (part,) = orientation.parts(open_box)
    assert not part.closed and part.volume > 0.0


def test_merged_solids_are_separate_parts():
    column = ds.column_mesh()  # plinth, shaft and capital: three solids in one mesh
    assert [p.closed for p in orientation.parts(column)] == [True, True, True]


def test_primitive_parameters_stay_readable_by_the_scene_loader():
    """The loader reads a primitive's arguments from its signature (numbers and vectors only)."""
    for function in PRIMITIVES.values():
        for parameter in inspect.signature(function).parameters.values():
            if parameter.name != "name":
                assert type(parameter.default) in (int, float, tuple), f"{function.__name__}({parameter.name})"


def test_a_part_of_nothing_but_slivers_is_open_and_flat():
    """Damaged files can weld a part's corners together: the checks must still answer."""
    positions = np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0]], np.float32)
    sliver = Mesh("sliver", positions, np.tile([0.0, 1.0, 0.0], (3, 1)).astype(np.float32),
                  np.zeros((3, 2), np.float32), np.zeros((3, 4), np.float32), np.array([0, 1, 2], np.uint32))
    (part,) = orientation.parts(sliver)
    assert not part.closed and part.flat and orientation.winding_disagreements(sliver) == 0
    assert orientation.summary(sliver).endswith("(1 part: 0 closed, 1 flat)")
