"""validate_mesh: the checks every loaded mesh passes, and their messages."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tessera.assets.validate import MeshBudget, validate_mesh
from tessera.errors import TesseraError
from tessera.scene.material import SurfaceMaterial
from tessera.scene.mesh import Mesh, SubMesh
from tessera.scene.primitives import box


def _cube() -> Mesh:
    mesh = box()
    mesh.materials = [SurfaceMaterial(name="m")]
    return mesh


def _eight_vertex_mesh(indices) -> Mesh:
    zeros = lambda width: np.zeros((8, width), np.float32)  # noqa: E731
    return Mesh("box", zeros(3), zeros(3), zeros(2), zeros(4), np.asarray(indices, np.uint32))


def test_a_good_mesh_is_returned_unchanged():
    mesh = _cube()
    assert validate_mesh(mesh, "cube.obj") is mesh


def test_index_out_of_range_names_file_index_and_triangle():
    indices = [0, 1, 2] * 3 + [0, 9, 1]
    with pytest.raises(TesseraError) as caught:
        validate_mesh(_eight_vertex_mesh(indices), "box.obj")
    assert str(caught.value) == "box.obj: index 9 out of range (8 vertices) in triangle 3"


@pytest.mark.parametrize("field, value, message", [
    ("positions", np.zeros((24, 3), np.float64), "positions has dtype float64, expected float32"),
    ("normals", np.zeros((24, 4), np.float32), r"normals has shape \(24, 4\), expected \(N, 3\)"),
    ("uvs", np.zeros((23, 2), np.float32), "uvs has 23 rows but positions has 24"),
    ("tangents", [[0, 0, 0, 1]] * 24, "tangents is not an array"),
    ("indices", np.zeros(36, np.int32), "indices have dtype int32, expected uint32"),
    ("indices", np.zeros(35, np.uint32), "35 indices is not a whole number of triangles"),
    ("indices", np.zeros((12, 3), np.uint32), r"indices have shape \(12, 3\)"),
])
def test_wrong_arrays_are_named(field, value, message):
    mesh = _cube()
    setattr(mesh, field, value)
    with pytest.raises(TesseraError, match=r"^cube\.fbx: " + message):
        validate_mesh(mesh, "cube.fbx")


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_values_are_refused(bad):
    mesh = _cube()
    mesh.positions = mesh.positions.copy()
    mesh.positions[5, 1] = bad
    with pytest.raises(TesseraError, match=r"cube\.glb: non-finite value in positions of vertex 5"):
        validate_mesh(mesh, "cube.glb")


@pytest.mark.parametrize("submesh, message", [
    (SubMesh(30, 9, 0), "submesh 0 covers indices 30..39, outside the 36 indices"),
    (SubMesh(-3, 3, 0), "submesh 0 covers indices -3..0"),
    (SubMesh(1, 3, 0), "submesh 0 does not start and end on a triangle"),
    (SubMesh(0, 36, 4), "submesh 0 uses material 4 of 1"),
])
def test_submesh_ranges_are_checked(submesh, message):
    mesh = _cube()
    mesh.submeshes = [submesh]
    with pytest.raises(TesseraError, match=message):
        validate_mesh(mesh, "cube.obj")


def test_budget_limits_vertices_triangles_and_bytes():
    mesh = _cube()
    with pytest.raises(TesseraError, match="24 vertices is over the limit of 23"):
        validate_mesh(mesh, "cube.obj", MeshBudget(max_vertices=23))
    with pytest.raises(TesseraError, match="12 triangles is over the limit of 11"):
        validate_mesh(mesh, "cube.obj", MeshBudget(max_triangles=11))
    with pytest.raises(TesseraError, match="mesh needs 1296 bytes, over the limit of 1000"):
        validate_mesh(mesh, "cube.obj", MeshBudget(max_bytes=1000))


_floats = st.sampled_from([np.float32, np.float64])
_rows = st.integers(0, 12)


@st.composite
def _random_meshes(draw):
    rows = draw(_rows)
    arrays = []
    for width in (3, 3, 2, 4):
        shape = (draw(st.sampled_from([rows, rows + 1])), draw(st.sampled_from([width, width, width + 1])))
        arrays.append(draw(hnp.arrays(draw(_floats), shape,
                                      elements=st.floats(allow_nan=True, allow_infinity=True, width=32))))
    index_count = draw(st.integers(0, 18))
    index_dtype = draw(st.sampled_from([np.uint32, np.uint32, np.int64, np.uint16]))
    indices = draw(hnp.arrays(index_dtype, (index_count,), elements=st.integers(0, 15)))
    submeshes = [SubMesh(draw(st.integers(-3, 20)), draw(st.integers(0, 20)), draw(st.integers(0, 2)))
                 for _ in range(draw(st.integers(1, 3)))]
    materials = [SurfaceMaterial(name=str(i)) for i in range(draw(st.integers(0, 2)))]
    return Mesh("random", *arrays, indices, submeshes, materials)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_random_meshes())
def test_random_arrays_are_accepted_only_when_safe(mesh):
    try:
        result = validate_mesh(mesh, "random.obj")
    except TesseraError as error:
        assert str(error).startswith("random.obj: ")
        return
    # Accepted: everything a renderer relies on holds.
    count = len(result.positions)
    for array, width in ((result.positions, 3), (result.normals, 3), (result.uvs, 2), (result.tangents, 4)):
        assert array.dtype == np.float32 and array.shape == (count, width) and np.isfinite(array).all()
    assert result.indices.dtype == np.uint32 and len(result.indices) % 3 == 0
    assert (result.indices < count).all()
    for sub in result.submeshes:
        assert 0 <= sub.first and sub.first + sub.count <= len(result.indices)
