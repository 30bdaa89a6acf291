"""The baked default scene: deterministic, complete, cached, and never destructive."""

from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from tessera.assets.bake import bake, default_scene_path
from tessera.assets.bake import default_scene as ds
from tessera.errors import TesseraError
from tessera.scene.loader import load_scene


def digest(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def baked(tmp_path_factory) -> Path:
    return bake(out_dir=tmp_path_factory.mktemp("bake") / "scene", progress=False)


def test_bake_is_deterministic_to_the_byte(baked, tmp_path):
    again = bake(out_dir=tmp_path / "again", progress=False)
    assert digest(again.parent) == digest(baked.parent)


def test_the_scene_file_loads_and_references_only_files_in_the_bake(baked):
    scene = load_scene(baked)
    referenced = {scene.font, scene.font_metrics}
    for obj in scene.objects:
        referenced |= {obj.model, obj.material.albedo, obj.material.height, obj.material.normal}
    referenced.discard(None)
    assert {p.parent for p in referenced} == {baked.parent}
    manifest = json.loads((baked.parent / ds.MANIFEST_FILE).read_text())
    assert {p.name for p in referenced} | {ds.SCENE_FILE} == set(manifest["files"])
    assert manifest["files"] == {k: v for k, v in digest(baked.parent).items() if k != ds.MANIFEST_FILE}


def test_layout_floor_three_walls_four_fbx_columns_and_a_shadowing_sun(baked):
    scene = load_scene(baked)
    names = [o.name for o in scene.objects]
    assert names[0] == "floor" and scene.objects[0].primitive == "plane"
    walls = [o for o in scene.objects if o.name.startswith("wall")]
    columns = [o for o in scene.objects if o.name.startswith("column")]
    assert len(walls) == 3 and all(o.model.suffix == ".fbx" for o in walls)
    assert len(columns) == 4 and {o.model.name for o in columns} == {"column.fbx"}
    assert len({o.transform.translation for o in columns}) == 4
    assert scene.sun is not None and scene.sun.casts_shadows and scene.sun.direction[1] < 0
    assert scene.camera.mode == "orbit" and scene.camera.radius < ds.COURTYARD_HALF_M  # inside the walls
    for obj in scene.objects:
        if obj.material.height is not None:
            assert obj.material.displacement > 0


def test_dds_files_have_full_mip_chains_in_the_planned_formats(baked):
    from tessera.assets.dds import inspect_dds

    for kind, fmt in ds.TEXTURE_FORMATS.items():
        for path in baked.parent.glob(f"*_{kind}.dds"):
            info = inspect_dds(path)
            assert (info["format"], info["width"], info["height"], info["levels"]) == (fmt, 512, 512, 10), path.name


def test_fbx_files_read_back_through_ufbx_with_our_counts_and_numbers(baked):
    import ufbx

    expected = {"column.fbx": ds.column_mesh(),
                "wall_long.fbx": ds.wall_mesh(2 * (ds.COURTYARD_HALF_M + ds.WALL_THICKNESS_M), "wall_long")}
    for name, mesh in expected.items():
        fbx = ufbx.load_file(str(baked.parent / name))
        assert fbx.settings.unit_meters == pytest.approx(1.0)
        (read,) = fbx.meshes
        assert (read.num_vertices, read.num_triangles) == (mesh.vertex_count, mesh.triangle_count)
        assert np.array_equal(np.asarray(read.indices), mesh.indices)  # corner -> control point, as written
        assert all(count == 3 for _, count in read.faces)
        # (pyufbx 0.0.7 exposes vertex values as float32 views of doubles, so values are compared
        # through tessera.assets.models below, which reads them from the file itself.)


def test_models_loader_reads_the_columns_when_it_is_there(baked):
    models = pytest.importorskip("tessera.assets.models")
    if not hasattr(models, "load_model"):
        pytest.skip("tessera.assets.models.load_model is not written yet")
    mesh = models.load_model(baked.parent / "column.fbx")
    reference = ds.column_mesh()
    assert mesh.triangle_count == reference.triangle_count
    lo, hi = mesh.bounds()
    assert np.allclose(lo, reference.bounds()[0], atol=1e-4) and np.allclose(hi, reference.bounds()[1], atol=1e-4)


def test_wall_mesh_faces_point_outwards_and_uvs_are_metres(baked):
    mesh = ds.wall_mesh(4.0, "w")
    triangles = mesh.positions[mesh.indices.reshape(-1, 3)]
    winding_normal = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    vertex_normal = mesh.normals[mesh.indices.reshape(-1, 3)[:, 0]]
    assert np.all(np.einsum("ij,ij->i", winding_normal, vertex_normal) > 0)  # CCW seen from outside
    lo, hi = mesh.bounds()
    assert np.allclose(lo, [-2.0, 0.0, -0.15]) and np.allclose(hi, [2.0, ds.WALL_HEIGHT_M, 0.15])
    front = mesh.normals[:, 2] > 0.5
    assert np.ptp(mesh.uvs[front, 0]) == pytest.approx(4.0 / ds.WALL_TEXTURE_M)


def test_the_cache_bakes_once_and_reuses(monkeypatch, tmp_path):
    monkeypatch.setenv("TESSERA_CACHE", str(tmp_path / "cache"))
    older = tmp_path / "cache" / "default-scene-0-0123456789abcdef"
    in_use = tmp_path / "cache" / "default-scene-0-fedcba9876543210"  # another version's, used an hour ago
    for folder, age_s in ((older, ds.PRUNE_UNUSED_S + 60), (in_use, 3600)):
        folder.mkdir(parents=True)
        manifest = folder / ds.MANIFEST_FILE
        manifest.write_text(json.dumps({"format": ds.MANIFEST_FORMAT, "stamp": "old", "files": {}}))
        os.utime(manifest, (time.time() - age_s,) * 2)
    unrelated = tmp_path / "cache" / "default-scene-mine"
    unrelated.mkdir()
    with pytest.raises(TesseraError, match="not baked yet; run `tessera bake`"):
        default_scene_path(bake_if_missing=False)
    first = default_scene_path()
    assert first.is_file() and first.parent.parent == tmp_path / "cache"
    assert first.parent.name == f"default-scene-{ds.BAKE_VERSION}-{ds.bake_stamp()}"
    mtime = first.stat().st_mtime_ns
    assert default_scene_path(bake_if_missing=False) == first and first.stat().st_mtime_ns == mtime
    # A bake by another baker unused for a week is pruned; one in use stays (pruning it on sight broke
    # a second installed version mid-render); a folder that is not ours stays; no staging is left.
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == sorted(
        [first.parent.name, in_use.name, unrelated.name])
    manifest = first.parent / ds.MANIFEST_FILE
    os.utime(manifest, (time.time() - 3 * 3600,) * 2)
    default_scene_path(bake_if_missing=False)
    assert time.time() - manifest.stat().st_mtime < 600  # each use marks the bake as in use


def test_force_rebakes_in_place_keeps_user_files_and_prints_nothing_off_a_terminal(baked, tmp_path, capsys):
    target = tmp_path / "mine"
    bake(out_dir=target, progress=True)
    (target / "notes.txt").write_text("mine")
    mtime = (target / "scene.toml").stat().st_mtime_ns
    bake(out_dir=target, force=True, progress=True)
    assert (target / "scene.toml").stat().st_mtime_ns != mtime  # really baked again
    assert (target / "notes.txt").read_text() == "mine"
    assert {k: v for k, v in digest(target).items() if k != "notes.txt"} == digest(baked.parent)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]  # no staging folder left
    captured = capsys.readouterr()
    assert captured.err == "" and captured.out == ""  # stderr is not a terminal under pytest


def test_a_stale_damaged_or_incomplete_bake_is_not_taken_for_done(baked, tmp_path):
    target = tmp_path / "s"
    bake(out_dir=target, progress=False)
    assert ds.is_complete(target, ds.bake_stamp())
    assert not ds.is_complete(target, "another-stamp")
    os.remove(target / "column.fbx")
    (target / "floor_albedo.dds").write_bytes(b"damaged")
    assert not ds.is_complete(target, ds.bake_stamp())
    bake(out_dir=target, progress=False)  # finds it broken and bakes it again, without --force
    assert digest(target) == digest(baked.parent)


def test_a_folder_with_user_files_is_refused_and_left_alone(tmp_path):
    target = tmp_path / "photos"
    target.mkdir()
    (target / "holiday.jpg").write_bytes(b"precious")
    with pytest.raises(TesseraError, match="is not empty and holds no earlier tessera bake"):
        bake(out_dir=target, progress=False)
    assert [p.name for p in target.iterdir()] == ["holiday.jpg"]
    assert (target / "holiday.jpg").read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["photos"]


def test_a_file_in_the_way_is_refused(tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(TesseraError, match="exists and is not a folder"):
        bake(out_dir=tmp_path / "f", progress=False)


def test_stamp_changes_when_the_baker_changes(monkeypatch):
    before = ds.bake_stamp()
    monkeypatch.setattr(ds, "BAKE_VERSION", ds.BAKE_VERSION + 1)
    assert ds.bake_stamp() != before


# Modules a bake imports that cannot change its bytes (messages, where the cache is, packages).
NOT_IN_THE_STAMP = {"tessera/__init__.py", "tessera/errors.py", "tessera/paths.py", "tessera/assets/__init__.py",
                    "tessera/scene/__init__.py", "tessera/assets/models/__init__.py"}


def test_every_module_a_bake_runs_is_in_the_stamp(tmp_path):
    """A fixed mesh (the inside-out columns of issue 13) must re-bake users' caches: the stamp
    hashes the code that bakes, so every module a bake imports is in it or known not to matter."""
    import subprocess
    import sys

    script = ("import sys, tessera.assets.bake.default_scene as ds; "
              f"ds.bake(out_dir={str(tmp_path / 'bake')!r}, progress=False); "
              "print('\\n'.join(m.__file__ for n, m in sys.modules.items() if n.startswith('tessera')))")
    loaded = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, text=True).stdout.split()
    package = Path(ds.__file__).resolve().parents[2]
    stamped = {p.resolve() for p in ds.stamp_sources()}
    missing = [str(Path(f).resolve().relative_to(package.parent)) for f in loaded if Path(f).resolve() not in stamped]
    assert sorted(set(missing) - NOT_IN_THE_STAMP) == []
