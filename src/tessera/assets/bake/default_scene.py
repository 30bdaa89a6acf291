"""The default scene, baked from code: a small walled courtyard with four fluted columns.

Layout (metres, +Y up, the courtyard centred on the origin):
  floor    a 10.6 m stone-flag plane (0.5 m flags), displaced by up to FLOOR_DISPLACEMENT_M
  walls    brick, 3 m high, 0.3 m thick, on the north (-Z), west (-X) and east (+X) sides;
           open to the south (+Z), where the sun comes from
  columns  four fluted limestone columns on plinths at (±2.2, 0, ±2.2), from `column.fbx`
  sun      travelling along SUN_DIRECTION (from the south-east, ~44° up), casting shadows
  camera   orbiting inside the walls, radius 4 m, eye 1.8 m up, once every 24 s

Everything here is data for the scene file plus the generators of the files it references;
`bake()` writes them into a temporary folder beside the target and renames that into place, so
a bake is all or nothing (an existing folder is refreshed file by file, the manifest last). The output is deterministic: same code, same bytes. The folder name carries a
stamp (BAKE_VERSION and a hash of the code that bakes) so a changed baker bakes afresh.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Callable

import numpy as np

from tessera.errors import TesseraError
from tessera.io import write_text
from tessera.paths import cache_dir
from tessera.scene import primitives
from tessera.scene.material import SurfaceMaterial
from tessera.scene.mesh import Mesh
from tessera.scene.mesh_ops import generate_tangents
from tessera.scene.scene import (Ambient, Camera, DirectionalLight, Material, PointLight, Scene, SceneObject,
                                 ShadowSettings, SpotLight, Transform)

BAKE_VERSION = 3  # 2: point and spot lights (issue 8); 3: column shafts outward and capped (issue 13)
SCENE_FILE = "scene.toml"
MANIFEST_FILE = "manifest.json"
MANIFEST_FORMAT = "tessera.default-scene/1"

# One source of truth for the scene's dimensions: the meshes, textures and scene file use these.
FLOOR_SIZE_M = 10.6
WALL_HEIGHT_M = 3.0
WALL_THICKNESS_M = 0.3
COURTYARD_HALF_M = 5.0  # inner face of the walls
FLOOR_TEXTURE_M = 2.0  # one repeat of the floor texture: 4×4 flags of 0.5 m
WALL_TEXTURE_M = 1.0  # one repeat of the brick texture: 8 courses of 12.5 cm, 4 bricks of 25 cm
COLUMN_TEXTURE_M = 1.0
FLOOR_DISPLACEMENT_M = 0.03  # height 1.0 in the height map = 3 cm up along the normal
WALL_DISPLACEMENT_M = 0.025
COLUMN_SPACING_M = 2.6
SUN_DIRECTION = (-0.45, -0.7, -0.55)  # the way the light travels

TEXTURE_FORMATS = {"albedo": "BC7", "height": "R16", "normal": "BC5"}


# --------------------------------------------------------------------------------------------
# Meshes


def column_mesh() -> Mesh:
    """Plinth, fluted shaft and capital merged into one mesh standing on y = 0, 3 m tall."""
    plinth_h, capital_h = 0.2, 0.2
    shaft = primitives.column(radius=0.26, height=WALL_HEIGHT_M - plinth_h - capital_h, flutes=16, segments=96,
                              rings=12, flute_depth=0.035)
    plinth = primitives.box((0.75, plinth_h, 0.75))
    capital = primitives.box((0.7, capital_h, 0.7))
    parts = [(plinth, 0.5 * plinth_h), (shaft, plinth_h), (capital, WALL_HEIGHT_M - 0.5 * capital_h)]
    return _merge("column", [(mesh, (0.0, lift, 0.0)) for mesh, lift in parts],
                  SurfaceMaterial(name="limestone", albedo_color=(0.78, 0.75, 0.69)))


def wall_mesh(length: float, name: str) -> Mesh:
    """A brick wall slab standing on y = 0, centred on x and z, front face towards +Z.

    A box with its faces subdivided (cells ≤ 0.5 m) so displacement has vertices to move even
    without tessellation, and UVs in texture repeats (metres / WALL_TEXTURE_M) on every face,
    so bricks keep their proportions on the ends and the top. No bottom face: it stands on the floor.
    """
    hl, t, h = 0.5 * length, 0.5 * WALL_THICKNESS_M, WALL_HEIGHT_M
    faces = [  # origin, u axis, v axis, extent along u, extent along v (normal = u × v, outwards)
        ((-hl, 0, t), (1, 0, 0), (0, 1, 0), length, h),  # front, +Z
        ((hl, 0, -t), (-1, 0, 0), (0, 1, 0), length, h),  # back, -Z
        ((hl, 0, t), (0, 0, -1), (0, 1, 0), 2 * t, h),  # east end, +X
        ((-hl, 0, -t), (0, 0, 1), (0, 1, 0), 2 * t, h),  # west end, -X
        ((-hl, h, t), (1, 0, 0), (0, 0, -1), length, 2 * t),  # top, +Y
    ]
    grids = [_face_grid(np.array(o, float), np.array(u, float), np.array(v, float), lu, lv) for o, u, v, lu, lv in faces]
    positions, normals, uvs, indices = [], [], [], []
    for p, n, uv, i in grids:
        indices.append(i + sum(len(q) for q in positions))
        positions.append(p), normals.append(n), uvs.append(uv)
    positions, normals, uvs = (np.concatenate(a).astype(np.float32) for a in (positions, normals, uvs))
    indices = np.concatenate(indices).astype(np.uint32)
    tangents = generate_tangents(positions, normals, uvs, indices)
    return Mesh(name, positions, normals, uvs, tangents, indices,
                materials=[SurfaceMaterial(name="brick", albedo_color=(0.55, 0.25, 0.16))])


def _face_grid(origin, u_axis, v_axis, u_len, v_len, cell: float = 0.5):
    nu, nv = max(1, int(np.ceil(u_len / cell - 1e-9))), max(1, int(np.ceil(v_len / cell - 1e-9)))
    su, sv = np.linspace(0.0, u_len, nu + 1), np.linspace(0.0, v_len, nv + 1)
    gu, gv = np.meshgrid(su, sv)  # row = v
    positions = origin + gu.reshape(-1, 1) * u_axis + gv.reshape(-1, 1) * v_axis
    normal = np.cross(u_axis, v_axis)
    normals = np.tile(normal, (len(positions), 1))
    uvs = np.stack([gu.ravel(), gv.ravel()], axis=1) / WALL_TEXTURE_M
    a = (np.arange(nv)[:, None] * (nu + 1) + np.arange(nu)[None, :]).ravel()
    b, c, d = a + 1, a + nu + 1, a + nu + 2
    indices = np.stack([a, b, d, a, d, c], axis=1).ravel()  # counter-clockwise seen from outside
    return positions, normals, uvs, indices


def _merge(name: str, placed: list[tuple[Mesh, tuple[float, float, float]]], material: SurfaceMaterial) -> Mesh:
    arrays = {key: [] for key in ("positions", "normals", "uvs", "tangents", "indices")}
    offset = 0
    for mesh, shift in placed:
        arrays["positions"].append(mesh.positions + np.asarray(shift, np.float32))
        for key in ("normals", "uvs", "tangents"):
            arrays[key].append(getattr(mesh, key))
        arrays["indices"].append(mesh.indices + offset)
        offset += mesh.vertex_count
    merged = {key: np.concatenate(value) for key, value in arrays.items()}
    return Mesh(name, merged["positions"].astype(np.float32), merged["normals"].astype(np.float32),
                merged["uvs"].astype(np.float32), merged["tangents"].astype(np.float32),
                merged["indices"].astype(np.uint32), materials=[material])


# --------------------------------------------------------------------------------------------
# The scene description


def scene_description(folder: Path) -> Scene:
    """The default scene as data, with its files named inside `folder`."""
    f = folder
    floor = Material(albedo=f / "floor_albedo.dds", height=f / "floor_height.dds", normal=f / "floor_normal.dds",
                     albedo_color=(1.0, 1.0, 1.0), displacement=FLOOR_DISPLACEMENT_M,
                     tiling=(FLOOR_SIZE_M / FLOOR_TEXTURE_M,) * 2, specular_color=(0.08, 0.08, 0.08), shininess=24.0)
    brick = Material(albedo=f / "wall_albedo.dds", height=f / "wall_height.dds", normal=f / "wall_normal.dds",
                     albedo_color=(1.0, 1.0, 1.0), displacement=WALL_DISPLACEMENT_M, tiling=(1.0, 1.0))
    stone = Material(albedo=f / "column_albedo.dds", normal=f / "column_normal.dds", albedo_color=(1.0, 1.0, 1.0),
                     tiling=(1.0 / COLUMN_TEXTURE_M, 1.0 / COLUMN_TEXTURE_M), specular_color=(0.1, 0.1, 0.1))
    side = 0.5 * WALL_THICKNESS_M
    wall_offset = COURTYARD_HALF_M + side
    objects = [
        SceneObject("floor", primitive="plane", primitive_args={"size": FLOOR_SIZE_M, "divisions": 16},
                    material=floor),
        SceneObject("wall_north", model=f / "wall_long.fbx", material=brick,
                    transform=Transform(translation=(0.0, 0.0, -wall_offset))),
        SceneObject("wall_west", model=f / "wall_short.fbx", material=brick,
                    transform=Transform(translation=(-wall_offset, 0.0, side), rotation_deg=(0.0, 90.0, 0.0))),
        SceneObject("wall_east", model=f / "wall_short.fbx", material=brick,
                    transform=Transform(translation=(wall_offset, 0.0, side), rotation_deg=(0.0, -90.0, 0.0))),
    ]
    for name, (x, z) in zip(("column_nw", "column_ne", "column_sw", "column_se"),
                            ((-1, -1), (1, -1), (-1, 1), (1, 1))):
        objects.append(SceneObject(name, model=f / "column.fbx", material=stone, transform=Transform(
            translation=(x * COLUMN_SPACING_M, 0.0, z * COLUMN_SPACING_M))))
    return Scene(
        path=f / SCENE_FILE,
        camera=Camera(mode="orbit", target=(0.0, 1.3, 0.0), radius=2.2, height=1.6, period_s=24.0, fov_deg=60.0,
                      near=0.05, far=60.0),
        ambient=Ambient(color=(0.85, 0.9, 1.0), intensity=0.3),
        sun=DirectionalLight(direction=SUN_DIRECTION, color=(1.0, 0.96, 0.88), intensity=1.0, casts_shadows=True),
        objects=objects, shadows=ShadowSettings(), font=f / "font.png", font_metrics=f / "font.json",
        point_lights=DEFAULT_POINT_LIGHTS, spot_lights=DEFAULT_SPOT_LIGHTS)


# The thesis' future work shows in the default scene too (issue 8): two warm lanterns by the
# north wall (one casting cube-map shadows), and a cool spot from the north-east corner whose
# cone takes in the NE column, so its shadow falls across the courtyard floor.
DEFAULT_POINT_LIGHTS = [
    PointLight(position=(-COLUMN_SPACING_M, 2.2, -COURTYARD_HALF_M + 0.5), color=(1.0, 0.7, 0.4), intensity=2.5,
               range=4.5, casts_shadows=True),
    PointLight(position=(COLUMN_SPACING_M, 2.2, -COURTYARD_HALF_M + 0.5), color=(1.0, 0.7, 0.4), intensity=2.5, range=4.5),
]
DEFAULT_SPOT_LIGHTS = [
    SpotLight(position=(3.8, 2.9, -3.8), direction=(-3.3, -2.9, 4.1), color=(0.75, 0.85, 1.0), intensity=12.0,
              range=10.0, inner_deg=16.0, outer_deg=24.0, casts_shadows=True),
]


# --------------------------------------------------------------------------------------------
# Baking steps: each writes its files into the folder (atomically, one by one)


def _texture_step(stem: str, generator: Callable, texture_m: float, displacement_m: float):
    def step(folder: Path) -> None:
        from tessera.assets.bake import textures
        from tessera.assets.dds import write_dds

        texel_m = texture_m / textures.TEXTURE_SIZE
        maps = generator(strength=displacement_m / texel_m)
        write_dds(folder / f"{stem}_albedo.dds", maps.albedo, TEXTURE_FORMATS["albedo"])
        if displacement_m > 0:
            write_dds(folder / f"{stem}_height.dds", maps.height, TEXTURE_FORMATS["height"])
        write_dds(folder / f"{stem}_normal.dds", maps.normal[:, :, :2], TEXTURE_FORMATS["normal"])
    return step


def _meshes_step(folder: Path) -> None:
    from tessera.assets.bake.fbx_writer import write_fbx

    write_fbx(folder / "column.fbx", [column_mesh()])
    write_fbx(folder / "wall_long.fbx", [wall_mesh(2 * (COURTYARD_HALF_M + WALL_THICKNESS_M), "wall_long")])
    write_fbx(folder / "wall_short.fbx", [wall_mesh(COURTYARD_HALF_M + WALL_THICKNESS_M + COURTYARD_HALF_M,
                                                    "wall_short")])


def _font_step(folder: Path) -> None:
    from tessera.assets.bake.font import build_font_atlas, write_font

    write_font(folder, build_font_atlas())


def _scene_step(folder: Path) -> None:
    from tessera.scene.loader import scene_to_toml

    header = ("# The tessera default scene, baked by `tessera bake` (do not edit: a rebake replaces it).\n"
              "# Format: docs/scene-format.md. Copy this file and its neighbours to make your own.\n\n")
    write_text(folder / SCENE_FILE, header + scene_to_toml(scene_description(folder), folder))


def bake_steps():
    """(description, function(folder)) in order; the scene file comes last, the manifest after it."""
    from tessera.assets.bake import textures

    return [
        ("floor textures (stone flags)", _texture_step("floor", textures.stone_tiles, FLOOR_TEXTURE_M,
                                                       FLOOR_DISPLACEMENT_M)),
        ("wall textures (bricks)", _texture_step("wall", textures.brick_wall, WALL_TEXTURE_M, WALL_DISPLACEMENT_M)),
        ("column textures (limestone)", _texture_step("column", textures.column_stone, COLUMN_TEXTURE_M, 0.0)),
        ("meshes (FBX)", _meshes_step),
        ("font atlas", _font_step),
        ("scene file", _scene_step),
    ]


# --------------------------------------------------------------------------------------------
# Stamp, manifest and the all-or-nothing install


def bake_stamp() -> str:
    """A hash of everything that decides the output bytes: our baking code and the libraries' versions."""
    import PIL

    versions = f"{BAKE_VERSION} {np.__version__} {PIL.__version__} {_version('etcpak')}"  # etcpak: BC7/BC5 bytes
    digest = hashlib.sha256(versions.encode())
    for source in stamp_sources():
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]


def stamp_sources() -> list[Path]:
    """The code files whose bytes decide the bake's: a change in any of them (a fixed mesh, a
    new texture) gives a new stamp, so every user's cache bakes afresh on next use."""
    package = Path(__file__).resolve().parent.parent.parent  # src/tessera
    return sorted((package / "assets" / "bake").glob("*.py")) + [
        package / "assets" / "dds.py", package / "assets" / "images.py", package / "scene" / "primitives.py",
        package / "scene" / "mesh.py", package / "scene" / "mesh_ops.py", package / "scene" / "loader.py",
        package / "scene" / "scene.py", package / "scene" / "material.py", package / "io.py"]


def _version(distribution: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "unknown"


def default_folder(stamp: str | None = None) -> Path:
    """Where the cache keeps the bake of this baker (absolute, so renames never meet a bare '.')."""
    return Path(os.path.abspath(cache_dir())) / f"default-scene-{BAKE_VERSION}-{stamp or bake_stamp()}"


def read_manifest(folder: Path) -> dict | None:
    try:
        manifest = json.loads((folder / MANIFEST_FILE).read_text("utf-8"))
    except (OSError, ValueError):
        return None
    return manifest if isinstance(manifest, dict) and manifest.get("format") == MANIFEST_FORMAT else None


def is_complete(folder: Path, stamp: str) -> bool:
    """A finished, intact bake by this baker: our stamp, and every file it lists there with its hash.

    Hashing the few MiB costs milliseconds and means a damaged cache heals itself on next use.
    """
    manifest = read_manifest(folder)
    if manifest is None or manifest.get("stamp") != stamp or not isinstance(manifest.get("files"), dict):
        return False
    for name, expected in manifest["files"].items():
        try:
            if hashlib.sha256((folder / name).read_bytes()).hexdigest() != expected:
                return False
        except (OSError, TypeError):
            return False
    return True


def _write_manifest(folder: Path, stamp: str) -> None:
    files = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir()) if p.is_file()}
    manifest = {"format": MANIFEST_FORMAT, "bake_version": BAKE_VERSION, "stamp": stamp, "scene": SCENE_FILE,
                "files": files}
    write_text(folder / MANIFEST_FILE, json.dumps(manifest, indent=1, sort_keys=True) + "\n")


def bake(out_dir: str | os.PathLike | None = None, force: bool = False, progress: bool = True) -> Path:
    """Bake the default scene (into the cache, or `out_dir`) and return its scene file's path.

    Nothing happens when an up-to-date bake is already there, unless `force`. A folder that is
    neither empty nor an earlier bake is refused rather than overwritten.
    """
    stamp = bake_stamp()
    target = Path(os.path.abspath(out_dir)) if out_dir is not None else default_folder(stamp)
    if not force and is_complete(target, stamp):
        return target / SCENE_FILE
    _check_target(target)
    staging = _make_staging(target)
    try:
        _run_steps(staging, stamp, progress)
        _install(staging, target, stamp)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    if out_dir is None:
        _prune_older_bakes(target)
    return target / SCENE_FILE


def default_scene_path(bake_if_missing: bool = True) -> Path:
    """The baked default scene file; baked on first use (and after the baker changed)."""
    stamp = bake_stamp()
    folder = default_folder(stamp)
    if is_complete(folder, stamp):
        _mark_used(folder)
        return folder / SCENE_FILE
    if not bake_if_missing:
        raise TesseraError(folder / SCENE_FILE, "the default scene is not baked yet; run `tessera bake`")
    return bake(progress=True)


# A bake by another baker is removed only when no process has used it for this long: two
# installed versions of tessera (a reviewer comparing them, two checkouts' venvs) share the
# cache, and pruning on sight deleted the other one's textures while it was rendering.
PRUNE_UNUSED_S = 7 * 24 * 3600


def _mark_used(folder: Path) -> None:
    """Touch the manifest, so other bakers see this bake is in use (a read-only cache is fine)."""
    try:
        os.utime(folder / MANIFEST_FILE)
    except OSError:
        pass


def _prune_older_bakes(current: Path) -> None:
    """Remove the cache's bakes by other bakers (a few MiB each) unused for PRUNE_UNUSED_S; only
    folders that are ours."""
    now = time.time()
    for folder in current.parent.glob("default-scene-*"):
        if folder == current or not folder.is_dir() or read_manifest(folder) is None:
            continue
        try:
            unused_s = now - (folder / MANIFEST_FILE).stat().st_mtime
        except OSError:
            continue
        if unused_s > PRUNE_UNUSED_S:
            shutil.rmtree(folder, ignore_errors=True)


def _check_target(target: Path) -> None:
    if target.exists() and not target.is_dir():
        raise TesseraError(target, "exists and is not a folder")
    if target.is_dir() and read_manifest(target) is None and any(target.iterdir()):
        raise TesseraError(target, "is not empty and holds no earlier tessera bake; refusing to overwrite it "
                                   "(choose a new or empty folder)")


def _make_staging(target: Path) -> Path:
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{target.name}.", suffix=".baking"))
        umask = os.umask(0)
        os.umask(umask)
        staging.chmod(0o777 & ~umask)  # mkdtemp makes it private; a baked folder is an ordinary one
        return staging
    except OSError as exc:
        raise TesseraError(target, f"cannot create the bake folder: {exc.strerror or exc}") from None


def _run_steps(folder: Path, stamp: str, progress: bool) -> None:
    steps = bake_steps()
    from rich.console import Console

    console = Console(stderr=True)
    if not (progress and console.is_terminal):
        for _, step in steps:
            step(folder)
    else:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        columns = (TextColumn("[bold]baking[/bold] {task.description:<30}"), BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn())
        with Progress(*columns, console=console, transient=False) as bar:
            task = bar.add_task(steps[0][0], total=len(steps))
            for description, step in steps:
                bar.update(task, description=description)
                step(folder)
                bar.advance(task)
            bar.update(task, description="done")
    _write_manifest(folder, stamp)


def _install(staging: Path, target: Path, stamp: str) -> None:
    """Put the finished bake in place.

    A new folder is one rename: all or nothing. An existing one (empty, or an earlier bake) is
    refreshed file by file, each replaced atomically, with the manifest removed first and
    written last, so an interrupted refresh reads as incomplete and is baked again. Files an
    earlier bake listed and this one does not are removed; anything else is left alone.
    """
    try:
        if not target.exists():
            os.rename(staging, target)
            return
        old = read_manifest(target) or {}
        (target / MANIFEST_FILE).unlink(missing_ok=True)
        new_files = sorted(p.name for p in staging.iterdir() if p.name != MANIFEST_FILE)
        for name in new_files:
            os.replace(staging / name, target / name)
        for name in old.get("files", {}):
            if name not in new_files and "/" not in name and name != MANIFEST_FILE:
                (target / name).unlink(missing_ok=True)
        os.replace(staging / MANIFEST_FILE, target / MANIFEST_FILE)
    except OSError as exc:
        if is_complete(target, stamp):  # another process installed the same bake first
            return
        raise TesseraError(target, f"cannot install the bake: {exc.strerror or exc}") from None
