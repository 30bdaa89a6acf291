"""Where `--lod silhouette` clips its march (tessera.passes.parallax.open_uv_domain): the sides of
a part's UV rectangle at which its surface ends, and not those where it goes on across a seam."""

import math
from types import SimpleNamespace

import numpy as np

from tessera.passes.parallax import open_uv_domain, uv_domain_uniforms
from tessera.scene import primitives


def domain(mesh) -> tuple:
    return open_uv_domain(mesh, 0, len(mesh.indices))


def test_a_box_face_ends_on_every_side():
    """Each face is its own UV square, meeting the next at a crease: all four sides are borders."""
    assert domain(primitives.box()) == (0.0, 0.0, 1.0, 1.0)


def test_a_plane_ends_on_every_side():
    assert domain(primitives.plane(2.0, divisions=4)) == (0.0, 0.0, 1.0, 1.0)


def test_a_sphere_has_no_border_its_seam_and_poles_go_on():
    """u = 0 and 1 are one meridian (twins with the same normal); the poles are one point each."""
    assert all(math.isinf(x) for x in domain(primitives.sphere()))


def test_a_column_goes_on_around_its_seam_and_ends_at_its_caps():
    """The side's u seam is no border; where the side meets a cap (a crease) it is."""
    mesh = primitives.column()
    low_u, low_v, high_u, high_v = domain(mesh)
    assert math.isinf(low_u) and math.isinf(high_u)
    assert math.isfinite(low_v) and math.isfinite(high_v)


def test_the_domain_follows_the_materials_tiling():
    """The shaders read tiled UVs: a floor tiled 4 x 2 ends at u = 4 and v = 2."""
    surface = SimpleNamespace(uv_transform=lambda: ((4.0, 0.0, 0.0), (0.0, 2.0, 0.0)))
    uniforms = uv_domain_uniforms((0.0, 0.0, 1.0, 1.0), SimpleNamespace(surface=surface, uniforms={"u_uv_set": 0}))
    assert uniforms["u_uv_domain"] == (0.0, 0.0, 4.0, 2.0)
    closed = uv_domain_uniforms((-np.inf, -np.inf, np.inf, np.inf), SimpleNamespace(surface=surface, uniforms={}))
    assert closed["u_uv_domain"] == (-1e30, -1e30, 1e30, 1e30)
