"""Opaque draws are grouped by program and material in the order the scene names them, never
by object address: at the floor/wall seam (equal depth) the draw order decides the pixel, and
an address-ordered sort made identical `tessera render` runs differ (3 pixels, up to 20/255)."""

from types import SimpleNamespace

from tessera.gpu_scene import _first_seen_order


def _draw(program, material):
    return SimpleNamespace(shader=SimpleNamespace(program=program), batch=SimpleNamespace(material=material))


def test_groups_follow_the_scene_not_addresses():
    programs = sorted((object() for _ in range(3)), key=id, reverse=True)  # addresses descending
    materials = sorted((object() for _ in range(3)), key=id, reverse=True)
    draws = [
        _draw(programs[0], materials[0]),
        _draw(programs[1], materials[1]),
        _draw(programs[0], materials[2]),
        _draw(programs[2], materials[0]),
        _draw(programs[1], materials[0]),
    ]
    ordered = sorted(draws, key=_first_seen_order(draws))
    # program 0's draws, then program 1's, then 2's; inside a program, materials in scene order
    assert [draws.index(d) for d in ordered] == [0, 2, 4, 1, 3]


def test_the_same_draws_sort_the_same_whatever_their_addresses():
    # Two runs' objects differ in address order; the sorted sequence of scene positions must not.
    for reverse in (False, True):
        programs = sorted((object() for _ in range(2)), key=id, reverse=reverse)
        draws = [_draw(programs[1], "stone"), _draw(programs[0], "brick"), _draw(programs[1], "brick")]
        ordered = sorted(draws, key=_first_seen_order(draws))
        assert [draws.index(d) for d in ordered] == [0, 2, 1]
