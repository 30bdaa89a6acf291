"""`tessera inspect` on scenes (in process): the default scene's report, and the table output."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tessera.cli import main
from tessera.commands.inspect import inspect_file, inspect_scene


@pytest.fixture(scope="module")
def default_scene(tmp_path_factory) -> Path:
    from tessera.assets.bake import bake

    return bake(out_dir=tmp_path_factory.mktemp("inspect") / "baked", progress=False)


def test_bake_then_inspect_every_referenced_file_loads_and_columns_are_fbx(default_scene, capsys):
    assert main(["bake", "--out", str(default_scene.parent)]) == 0
    assert capsys.readouterr().out.strip() == str(default_scene)
    assert main(["inspect", str(default_scene), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["all_files_load"] and all(f["ok"] for f in report["files"])
    by_path = {f["path"]: f for f in report["files"]}
    column = by_path["column.fbx"]
    assert column["role"] == "model" and sorted(column["used_by"]) == ["column_ne", "column_nw", "column_se", "column_sw"]
    from tessera.assets.bake.default_scene import column_mesh

    reference = column_mesh()
    assert column["detail"] == f"{reference.vertex_count} vertices, {reference.triangle_count} triangles"
    assert by_path["floor_height.dds"]["detail"] == "R16 512x512, 10 levels"
    assert by_path["font.json"]["detail"].startswith("95 glyphs")
    assert [o["source"] for o in report["objects"]].count("column.fbx") == 4
    assert report["lights"][0]["type"] == "sun" and report["lights"][0]["casts_shadows"]


def test_table_output_names_objects_and_file_status(default_scene, capsys):
    assert main(["inspect", str(default_scene)]) == 0
    out = capsys.readouterr().out
    assert "8 objects" in out and "referenced files: 13 of 13 load" in out and "column.fbx" in out


def test_missing_reference_is_reported_per_file(tmp_path, capsys):
    (tmp_path / "ok.png").write_bytes(_tiny_png())
    scene = tmp_path / "s.toml"
    scene.write_text('format = "tessera.scene/1"\n[[object]]\nprimitive = "plane"\n[object.material]\n'
                     'albedo = "ok.png"\nnormal = "gone.dds"\n')
    report = inspect_scene(scene)
    status = {f["path"]: f["ok"] for f in report["files"]}
    assert status == {"ok.png": True, "gone.dds": False} and not report["all_files_load"]
    assert main(["inspect", str(scene)]) == 2
    captured = capsys.readouterr()
    assert "1 of 2 referenced files do not load" in captured.err and "gone.dds" in captured.err
    assert "referenced files: 1 of 2 load" in captured.out


def test_image_and_dds_dispatch(tmp_path):
    from tessera.assets.dds import write_dds
    import numpy as np

    (tmp_path / "a.png").write_bytes(_tiny_png())
    write_dds(tmp_path / "b.dds", np.zeros((16, 16), np.uint16), "R16")
    assert inspect_file(tmp_path / "a.png")["summary"]["width"] == 4
    summary = inspect_file(tmp_path / "b.dds")["summary"]
    assert (summary["format"], summary["levels"]) == ("R16", 5)


def _tiny_png() -> bytes:
    import io

    import numpy as np
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.full((4, 4, 3), 200, np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


CUBE_OBJ = """v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6
"""


def _inside_out(obj_text: str) -> str:
    """Each face's corners in reverse order: winding (and so the generated normals) turned in."""
    lines = [("f " + " ".join(reversed(line.split()[1:]))) if line.startswith("f ") else line
             for line in obj_text.splitlines()]
    return "\n".join(lines) + "\n"


def test_inspect_says_whether_a_model_faces_outward(tmp_path, capsys):
    (tmp_path / "cube.obj").write_text(CUBE_OBJ)
    (tmp_path / "inside-out.obj").write_text(_inside_out(CUBE_OBJ))
    good = inspect_file(tmp_path / "cube.obj")["summary"]["orientation"]
    assert good == "winding agrees with the normals, no part inside-out (1 part: 1 closed, 0 flat)"
    bad = inspect_file(tmp_path / "inside-out.obj")["summary"]["orientation"]
    assert bad.startswith("1 of 1 parts inside-out (negative volume)")
    scene = tmp_path / "s.toml"
    scene.write_text('format = "tessera.scene/1"\n[[object]]\nmodel = "inside-out.obj"\n')
    detail = {f["path"]: f for f in inspect_scene(scene)["files"]}["inside-out.obj"]["detail"]
    assert detail == "8 vertices, 12 triangles; " + bad
