"""`tessera inspect FILE`: what a texture, image, model or scene file holds, and whether it loads.

Dispatch is by extension; each asset module provides its own `inspect_*` summary (a dict), so
the figures shown are the ones the loader itself computed. A scene is inspected deeper: its
objects and lights, and every file it references actually loaded with the real loaders (no
GL needed), each reported as ok or with its error. A broken file is one line on stderr and
exit 2, like every user error; a scene whose references do not all load prints its report
and then exits 2 with one line saying how many failed.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

from tessera.errors import TesseraError

HELP = "summarise a DDS texture, image, model (FBX/glTF/OBJ) or scene file; --json for JSON"

DDS_SUFFIXES = (".dds",)
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".tga")
MODEL_SUFFIXES = (".fbx", ".gltf", ".glb", ".obj")
SCENE_SUFFIXES = (".toml",)
FONT_METRICS_SUFFIXES = (".json",)


def add_arguments(parser) -> None:
    parser.add_argument("file", help="a .dds, .png/.jpg/.tga, .fbx/.gltf/.glb/.obj or scene .toml file")
    parser.add_argument("--json", action="store_true", help="print JSON instead of tables")


def run(args) -> int:
    report = inspect_file(args.file)
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        _print_report(report)
    failed = [f for f in report.get("files", []) if not f["ok"]]
    if failed:
        total = len(report["files"])
        first = failed[0]
        raise TesseraError(args.file, f"{len(failed)} of {total} referenced files do not load "
                                      f"(first: {first['error']})")
    return 0


# --------------------------------------------------------------------------------------------
# Inspection (plain dicts, so --json and the tables show the same figures)


def inspect_file(path: str | os.PathLike) -> dict:
    path = Path(path)
    if not path.exists():
        raise TesseraError(path, "no such file")
    if path.is_dir():
        raise TesseraError(path, "is a folder, not a file")
    suffix = path.suffix.lower()
    if suffix in DDS_SUFFIXES:
        from tessera.assets.dds import inspect_dds

        return {"file": str(path), "kind": "dds", "summary": inspect_dds(path)}
    if suffix in IMAGE_SUFFIXES:
        from tessera.assets.images import inspect_image

        return {"file": str(path), "kind": "image", "summary": inspect_image(path)}
    if suffix in MODEL_SUFFIXES:
        from tessera.assets.models import inspect_model

        summary = inspect_model(path)
        return {"file": str(path), "kind": "model", "files": summary.pop("files"), "summary": summary}
    if suffix in SCENE_SUFFIXES:
        return inspect_scene(path)
    known = DDS_SUFFIXES + IMAGE_SUFFIXES + MODEL_SUFFIXES + SCENE_SUFFIXES
    raise TesseraError(path, f"cannot inspect {suffix or 'files without an extension'!s} files; "
                             f"tessera reads {', '.join(known)}")


@dataclass
class _Reference:
    path: Path
    role: str  # "model", "albedo", "height", "normal", "font atlas", "font metrics"
    users: list[str]


def inspect_scene(path: str | os.PathLike) -> dict:
    """The scene's objects and lights, and each referenced file loaded for real (ok or its error)."""
    from tessera.scene.loader import load_scene

    scene = load_scene(path, check_files=False)
    references = _references(scene)
    files = [_load_reference(ref, Path(path).parent) for ref in references.values()]
    return {
        "file": str(path), "kind": "scene",
        "camera": {k: v for k, v in vars(scene.camera).items()},
        "ambient": vars(scene.ambient),
        "lights": _lights(scene),
        "shadows": vars(scene.shadows),
        "objects": [_object_summary(o, Path(path).parent) for o in scene.objects],
        "files": files,
        "all_files_load": all(f["ok"] for f in files),
        "notes": _notes(scene),
    }


def _notes(scene) -> list[str]:
    """What renders otherwise than the file might suggest (not errors: the file is valid)."""
    from tessera.scene.scene import MAX_SHADOWED_POINT_LIGHTS, MAX_SHADOWED_SPOT_LIGHTS

    notes = []
    for lights, most, key in ((scene.point_lights, MAX_SHADOWED_POINT_LIGHTS, "point_light"),
                              (scene.spot_lights, MAX_SHADOWED_SPOT_LIGHTS, "spot_light")):
        casting = [i for i, light in enumerate(lights) if light.casts_shadows]
        if len(casting) > most:
            unshadowed = ", ".join(f"{key}[{i}]" for i in casting[most:])
            verb = "casts" if len(casting) - most == 1 else "cast"
            notes.append(f"{len(casting)} [[{key}]] tables cast shadows; tessera gives the first {most} a shadow map, "
                         f"so {unshadowed} {verb} none")
    return notes


def _references(scene) -> dict[Path, _Reference]:
    found: dict[Path, _Reference] = {}

    def add(file: Path | None, role: str, user: str) -> None:
        if file is not None:
            found.setdefault(file, _Reference(file, role, [])).users.append(user)

    from tessera.scene.material import MAP_KEYS

    for obj in scene.objects:
        add(obj.model, "model", obj.name)
        for role in MAP_KEYS:
            value = getattr(obj.material, role)
            if isinstance(value, Path):  # embedded: images are checked with the model
                add(value, role, obj.name)
    add(scene.font, "font atlas", "text")
    add(scene.font_metrics, "font metrics", "text")
    return found


def _load_reference(ref: _Reference, base: Path) -> dict:
    entry = {"path": _shown(ref.path, base), "role": ref.role, "used_by": ref.users}
    try:
        entry["detail"] = _load_for_real(ref.path)
        entry["ok"] = True
    except TesseraError as exc:
        entry["ok"] = False
        entry["error"] = exc.one_line()
    return entry


def _load_for_real(path: Path) -> str:
    """Load with the loader the renderer uses and describe what came out in a few words."""
    if not path.is_file():
        raise TesseraError(path, "no such file")
    suffix = path.suffix.lower()
    if suffix in DDS_SUFFIXES:
        from tessera.assets.dds import load_dds

        tex = load_dds(path)
        return f"{tex.format} {tex.width}x{tex.height}, {tex.mip_count} levels"
    if suffix in IMAGE_SUFFIXES:
        from tessera.assets.images import load_image

        image = load_image(path)
        return f"{image.format} {image.width}x{image.height} {image.mode}, {image.mip_count} levels"
    if suffix in MODEL_SUFFIXES:
        from tessera.assets.models import load_model

        from tessera.scene import orientation

        mesh = load_model(path)
        counts = f"{mesh.vertex_count} vertices, {mesh.triangle_count} triangles"
        wrong = orientation.winding_disagreements(mesh) or any(p.outward is False for p in orientation.parts(mesh))
        return f"{counts}; {orientation.summary(mesh)}" if wrong else counts
    if suffix in FONT_METRICS_SUFFIXES:
        from tessera.assets.bake.font import load_font_metrics

        metrics = load_font_metrics(path)
        return f"{len(metrics['glyphs'])} glyphs, {metrics.get('font', '?')} {metrics.get('size_px', '?')} px"
    raise TesseraError(path, f"no loader for {suffix} files")


def _lights(scene) -> list[dict]:
    lights = []
    if scene.sun is not None:
        lights.append({"type": "sun", **vars(scene.sun)})
    lights += [{"type": "point", **vars(p)} for p in scene.point_lights]
    lights += [{"type": "spot", **vars(s)} for s in scene.spot_lights]
    return lights


def _object_summary(obj, base: Path) -> dict:
    from tessera.scene.material import MAP_KEYS

    material = obj.material
    return {
        "name": obj.name,
        "source": _shown(obj.model, base) if obj.model else obj.primitive,
        "args": obj.primitive_args,
        "translation": obj.transform.translation, "rotation_deg": obj.transform.rotation_deg,
        "scale": obj.transform.scale,
        "maps": {role: _map_shown(getattr(material, role), base) for role in MAP_KEYS
                 if getattr(material, role) is not None},
        "displacement": material.displacement, "tiling": material.tiling,
        "casts_shadows": obj.casts_shadows,
    }


def _map_shown(value, base: Path) -> str:
    return _shown(value, base) if isinstance(value, Path) else value.shown  # an embedded: image


def _shown(path: Path | None, base: Path) -> str | None:
    if path is None:
        return None
    try:
        return Path(os.path.relpath(path, os.path.abspath(base))).as_posix()
    except ValueError:  # another drive on Windows
        return str(path)


# --------------------------------------------------------------------------------------------
# Tables


def _print_report(report: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    if report["kind"] != "scene":
        table = Table(title=f"{report['file']} ({report['kind']})", show_header=False, title_justify="left")
        for key, value in report["summary"].items():
            if key != "materials":
                table.add_row(key, _text(value))
        console.print(table)
        if report["kind"] == "model":
            console.print(_materials_table(report["summary"]["materials"]))
        return
    objects = Table(title=f"{report['file']}: {len(report['objects'])} objects", title_justify="left")
    for column in ("name", "source", "maps", "displacement", "tiling", "translation"):
        objects.add_column(column)
    for o in report["objects"]:
        source = o["source"] + (f" {_text(o['args'])}" if o["args"] else "")
        objects.add_row(o["name"], source, ", ".join(f"{k}={v}" for k, v in o["maps"].items()) or "-",
                        f"{o['displacement']:g}", _text(o["tiling"]), _text(o["translation"]))
    lights = Table(title=f"{len(report['lights'])} lights", title_justify="left")
    for column in ("type", "direction / position", "color", "intensity", "shadows"):
        lights.add_column(column)
    for light in report["lights"]:
        where = light.get("direction") if light["type"] == "sun" else light.get("position")
        lights.add_row(light["type"], _text(where), _text(light["color"]), f"{light['intensity']:g}",
                       "yes" if light["casts_shadows"] else "no")
    ok = sum(f["ok"] for f in report["files"])
    files = Table(title=f"referenced files: {ok} of {len(report['files'])} load", title_justify="left")
    for column in ("file", "role", "used by", "status"):
        files.add_column(column)
    for f in report["files"]:
        status = f"[green]ok[/green] {f['detail']}" if f["ok"] else f"[red]error[/red] {f['error']}"
        files.add_row(f["path"], f["role"], ", ".join(f["used_by"]), status)
    camera = report["camera"]
    console.print(objects, lights, files)
    console.print(f"camera: {camera['mode']}, target {_text(camera['target'])}, fov {camera['fov_deg']:g}°")
    for note in report["notes"]:
        console.print(f"note: {note}", markup=False)


def _materials_table(materials: list[dict]):
    """A model's materials: colours and factors, then each map and whether it loads."""
    from rich.table import Table

    table = Table(title=f"{len(materials)} materials", title_justify="left")
    for column in ("material", "shading", "base colour", "metallic / roughness", "alpha", "maps"):
        table.add_column(column)
    for m in materials:
        maps = []
        for key, entry in m["maps"].items():
            status = f"[green]ok[/green] {entry['detail']}" if entry["ok"] else f"[red]error[/red] {entry['error']}"
            uv = f" TEXCOORD_{entry['texcoord']}" + (" transformed" if "transform" in entry else "")
            maps.append(f"{key}={entry['path']}{uv}: {status}")
        alpha = m["alpha_mode"] + (f" {m['opacity']:g}" if m["opacity"] < 1 else "") + (" double-sided" if m["double_sided"] else "")
        shading = "pbr" if m.get("shading") == "metallic_roughness" else "Lambert/Phong"
        table.add_row(m["name"], shading, _text(m["albedo_color"]), f"{m['metallic']:g} / {m['roughness']:g}", alpha,
                      "\n".join(maps) or "-")
    return table


def _text(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_text(v) for v in value) + ")"
    if isinstance(value, dict):
        return ", ".join(f"{k}={_text(v)}" for k, v in value.items())
    return str(value)
