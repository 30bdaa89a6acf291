"""Write the models and scenes of the "at scale" measurements (benchmarks/README.md).

    .venv/bin/python benchmarks/make_scale_scenes.py OUT_DIR

writes into OUT_DIR:

- `engine.glb`: a stand-in for Khronos' 2CylinderEngine.glb (which tessera's test data does not
  hold): 121,000 triangles (to 0.5 %) in 115 placed mesh primitives with 34 base-colour-factor
  materials, in a node hierarchy four levels deep where 29 meshes are used by 1 to 14 nodes
  each (bolts, nuts, valves, springs, pistons, rods: meshes shared by several nodes), one bank
  mirrored, as real assemblies have them. Shapes are lathed profiles (a block, crankshaft, heads,
  pistons, bolts ...), with normals.
- `textured.glb`: a textured model (a lathed vase of about 8,000 triangles, a 512 x 512 base
  colour texture and a normal map, metallic-roughness), and `instances-N.toml` for N = 1, 4, 16,
  64: N copies of it on a grid in one scene, the camera framing them all.
- `distinct-64.toml`: the 64 copies again, each with an `albedo_color` of its own, so no two
  share a material: one upload of the mesh, but 64 draws instead of one instanced draw.

Only numpy and Pillow; deterministic (the same bytes every run).
"""

from __future__ import annotations

import io
import json
import math
import struct
import sys
from pathlib import Path

import numpy as np

TRIANGLES = 121_000
PLACED_PRIMITIVES = 115
MATERIALS = 34


# ---------------------------------------------------------------- geometry


def lathe(profile, segments: int, teeth: int = 0, tooth_depth: float = 0.0):
    """A surface of revolution about +Y from a profile of (radius, y) points: positions,
    normals, indices (2 x segments x (len(profile) - 1) triangles, counter-clockwise outside).
    `teeth` modulates the radius around (gears, splines)."""
    profile = np.asarray(profile, np.float64)
    angles = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    wobble = 1.0 + tooth_depth * np.sign(np.sin(teeth * angles)) if teeth else np.ones(segments)
    radius = profile[:, 0][:, None] * wobble[None, :]
    x, z = radius * np.cos(angles)[None, :], radius * np.sin(angles)[None, :]
    y = np.repeat(profile[:, 1][:, None], segments, axis=1)
    positions = np.stack([x, y, z], axis=2).reshape(-1, 3)
    rings, ring = len(profile), np.arange(segments)
    quads = []
    for r in range(rings - 1):
        a, b = r * segments + ring, r * segments + (ring + 1) % segments
        c, d = a + segments, b + segments
        quads.append(np.stack([a, c, b, b, c, d], axis=1))
    indices = np.concatenate(quads).ravel()
    return positions, smooth_normals(positions, indices), indices


def smooth_normals(positions, indices):
    tri = indices.reshape(-1, 3)
    face = np.cross(positions[tri[:, 1]] - positions[tri[:, 0]], positions[tri[:, 2]] - positions[tri[:, 0]])
    normals = np.zeros_like(positions)
    for corner in range(3):
        np.add.at(normals, tri[:, corner], face)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    return normals / np.where(length > 0, length, 1.0)


def cylinder_profile(radius, height, rings=1, cap=True):
    """Side from y = 0 to height, closed by flat caps made of rings shrinking to the axis."""
    side = [(radius, height * i / rings) for i in range(rings + 1)]
    if not cap:
        return side
    return [(1e-4, 0.0)] + side + [(1e-4, height)]


# Each mesh: its primitives as (profile, segments at scale 1, teeth), and how many nodes place it.
def engine_meshes():
    block = [(cylinder_profile(1.6, 2.4, 12), 96, 0), (cylinder_profile(1.7, 0.2, 2), 96, 24)]
    crank = [(cylinder_profile(0.35, 4.0, 40), 64, 0), (cylinder_profile(0.8, 0.3, 3), 64, 0),
             (cylinder_profile(0.9, 0.15, 2), 96, 60)]
    head = [(cylinder_profile(1.3, 0.9, 10), 80, 0), (cylinder_profile(1.35, 0.1, 2), 80, 16)]
    meshes = [("block", block, 1), ("crankshaft", crank, 1), ("head", head, 2)]
    meshes += [("piston", [(cylinder_profile(0.6, 0.8, 8), 48, 0), (cylinder_profile(0.62, 0.1, 3), 48, 0),
                           (cylinder_profile(0.2, 0.5, 2), 24, 0)], 2)]
    meshes += [("rod", [(cylinder_profile(0.15, 1.6, 10), 24, 0), (cylinder_profile(0.3, 0.2, 2), 32, 0)], 2)]
    meshes += [("valve", [(cylinder_profile(0.05, 0.9, 6), 16, 0), (cylinder_profile(0.18, 0.05, 1), 24, 0)], 8)]
    meshes += [("spring", [(cylinder_profile(0.12, 0.6, 12, cap=False), 24, 10)], 8)]
    meshes += [("bolt", [(cylinder_profile(0.06, 0.35, 3), 12, 0)], 14)]
    meshes += [("nut", [(cylinder_profile(0.1, 0.08, 1), 6, 0)], 11)]
    meshes += [("flywheel", [(cylinder_profile(1.4, 0.25, 4), 128, 0), (cylinder_profile(1.45, 0.12, 2), 128, 90)], 1)]
    meshes += [("pulley", [(cylinder_profile(0.5, 0.3, 6), 48, 0)], 2)]
    meshes += [("gear", [(cylinder_profile(0.45, 0.12, 2), 72, 36), (cylinder_profile(0.1, 0.2, 1), 16, 0)], 3)]
    meshes += [("cam", [(cylinder_profile(0.25, 0.2, 2), 32, 2)], 4)]
    meshes += [("shaft", [(cylinder_profile(0.08, 3.0, 20), 16, 0)], 2)]
    meshes += [("manifold", [(cylinder_profile(0.25, 2.2, 24), 32, 0), (cylinder_profile(0.35, 0.1, 1), 32, 0)], 2)]
    meshes += [("plug", [(cylinder_profile(0.07, 0.4, 4), 12, 6)], 2)]
    meshes += [("cover", [(cylinder_profile(1.2, 0.15, 3), 64, 0)], 2)]
    meshes += [("pump", [(cylinder_profile(0.4, 0.6, 6), 40, 0), (cylinder_profile(0.45, 0.08, 1), 40, 12)], 1)]
    meshes += [("filter", [(cylinder_profile(0.3, 0.7, 8), 40, 30)], 1)]
    meshes += [("sump", [(cylinder_profile(1.5, 0.5, 6), 96, 0)], 1)]
    meshes += [("bearing", [(cylinder_profile(0.4, 0.12, 2, cap=False), 48, 0),
                            (cylinder_profile(0.3, 0.12, 2, cap=False), 48, 0)], 2)]
    meshes += [("washer", [(cylinder_profile(0.12, 0.02, 1), 16, 0)], 6)]
    meshes += [("pin", [(cylinder_profile(0.08, 0.6, 2), 12, 0)], 2)]
    meshes += [("chain", [(cylinder_profile(0.55, 0.06, 1, cap=False), 120, 60)], 1)]
    meshes += [("tensioner", [(cylinder_profile(0.15, 0.4, 4), 24, 0)], 1)]
    meshes += [("dipstick", [(cylinder_profile(0.03, 1.5, 10), 8, 0)], 1)]
    meshes += [("bracket", [(cylinder_profile(0.2, 0.3, 2), 4, 0)], 2)]
    meshes += [("sensor", [(cylinder_profile(0.06, 0.2, 2), 12, 0)], 1)]
    meshes += [("cap", [(cylinder_profile(0.2, 0.1, 2), 24, 0)], 1)]
    return meshes


def primitive_triangles(profile, segments) -> int:
    return 2 * segments * (len(profile) - 1)


def scaled_segments(meshes) -> dict:
    """Segment counts scaled (the small parts kept as they are) so the placed total is TRIANGLES."""
    fixed = variable = 0
    for _, primitives, count in meshes:
        for profile, segments, _ in primitives:
            triangles = primitive_triangles(profile, segments) * count
            if segments >= 40:
                variable += triangles
            else:
                fixed += triangles
    scale = (TRIANGLES - fixed) / variable
    return {(name, k): max(3, round(segments * scale)) if segments >= 40 else segments
            for name, primitives, _ in meshes for k, (_, segments, _) in enumerate(primitives)}


# ---------------------------------------------------------------- glTF writing


class Glb:
    def __init__(self):
        self.blob = bytearray()
        self.doc = {"asset": {"version": "2.0", "generator": "tessera benchmarks/make_scale_scenes.py"},
                    "buffers": [], "bufferViews": [], "accessors": [], "meshes": [], "nodes": [],
                    "materials": [], "scenes": [{"nodes": [0]}], "scene": 0}

    def view(self, raw: bytes, target: int | None = None) -> int:
        self.blob += bytes(-len(self.blob) % 4)
        entry = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(raw)}
        if target:
            entry["target"] = target
        self.blob += raw
        self.doc["bufferViews"].append(entry)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array, kind: str, component: int, target: int | None = None, bounds: bool = False) -> int:
        entry = {"bufferView": self.view(np.ascontiguousarray(array).tobytes(), target), "componentType": component,
                 "count": len(array), "type": kind}
        if bounds:
            entry["min"], entry["max"] = array.min(axis=0).tolist(), array.max(axis=0).tolist()
        self.doc["accessors"].append(entry)
        return len(self.doc["accessors"]) - 1

    def primitive(self, positions, normals, indices, material, uvs=None, tangents=None) -> dict:
        attributes = {"POSITION": self.accessor(positions.astype(np.float32), "VEC3", 5126, 34962, True),
                      "NORMAL": self.accessor(normals.astype(np.float32), "VEC3", 5126, 34962)}
        if uvs is not None:
            attributes["TEXCOORD_0"] = self.accessor(uvs.astype(np.float32), "VEC2", 5126, 34962)
        return {"attributes": attributes, "material": material,
                "indices": self.accessor(indices.astype(np.uint32), "SCALAR", 5125, 34963)}

    def node(self, **fields) -> int:
        self.doc["nodes"].append(fields)
        return len(self.doc["nodes"]) - 1

    def image(self, png: bytes) -> int:
        self.doc.setdefault("images", []).append({"bufferView": self.view(png), "mimeType": "image/png"})
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1})
        return len(self.doc["textures"]) - 1

    def write(self, path: Path) -> None:
        self.doc["buffers"] = [{"byteLength": len(self.blob)}]
        text = json.dumps(self.doc, separators=(",", ":")).encode()
        text += b" " * (-len(text) % 4)
        blob = bytes(self.blob) + bytes(-len(self.blob) % 4)
        body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
        path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def palette(number: int) -> list[float]:
    """34 base colours far apart (orange, teal, red, blue, ... at two brightness levels)."""
    import colorsys

    hue = (0.07 + number * 0.618033988749895) % 1.0
    return [*colorsys.hsv_to_rgb(hue, 0.8, 0.9 if number % 2 == 0 else 0.55), 1.0]


def rotation_quaternion(axis, degrees) -> list[float]:
    axis = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    half = math.radians(degrees) / 2.0
    return [*(axis * math.sin(half)).tolist(), math.cos(half)]


def engine(path: Path) -> dict:
    meshes = engine_meshes()
    segments = scaled_segments(meshes)
    glb = Glb()
    glb.doc["materials"] = [{"name": f"paint{m}", "pbrMetallicRoughness": {
        "baseColorFactor": palette(m), "metallicFactor": 0.3 if m % 5 == 0 else 0.0, "roughnessFactor": 0.5}}
        for m in range(MATERIALS)]
    material, placed_primitives, placed_triangles = 0, 0, 0
    mesh_numbers = {}
    for name, primitives, count in meshes:
        entry = []
        for k, (profile, _, teeth) in enumerate(primitives):
            positions, normals, indices = lathe(profile, segments[(name, k)], teeth, 0.08 if teeth else 0.0)
            entry.append(glb.primitive(positions, normals, indices, material % MATERIALS))
            material += 1
            placed_triangles += len(indices) // 3 * count
        placed_primitives += len(primitives) * count
        glb.doc["meshes"].append({"name": name, "primitives": entry})
        mesh_numbers[name] = len(glb.doc["meshes"]) - 1
    assert placed_primitives == PLACED_PRIMITIVES, placed_primitives
    assert material >= MATERIALS
    # The hierarchy: engine -> banks / drive / accessories -> assemblies -> parts.
    root = glb.node(name="engine", children=[])
    groups = {g: glb.node(name=g, children=[]) for g in ("bank0", "bank1", "drive", "accessories")}
    glb.doc["nodes"][root]["children"] = list(groups.values())
    glb.doc["nodes"][groups["bank1"]]["translation"] = [2.4, 0.0, 0.0]
    glb.doc["nodes"][groups["bank1"]]["scale"] = [-1.0, 1.0, 1.0]  # the mirrored bank
    glb.doc["nodes"][groups["drive"]]["rotation"] = rotation_quaternion((1, 0, 0), 90.0)
    glb.doc["nodes"][groups["accessories"]]["translation"] = [0.0, 2.6, -1.0]
    placements = {name: count for name, _, count in meshes}
    assemblies = {}
    for number, (name, count) in enumerate(placements.items()):
        group = ("bank0", "bank1", "drive", "accessories")[number % 4]
        assembly = assemblies.get(group)
        if assembly is None:
            assembly = assemblies[group] = glb.node(name=f"{group}-assembly", children=[],
                                                    translation=[0.0, 0.2 * (number % 4), 0.0])
            glb.doc["nodes"][groups[group]]["children"].append(assembly)
        for copy in range(count):
            angle = 360.0 * copy / count
            radius = 0.0 if count == 1 else 0.9 + 0.05 * (number % 5)
            node = glb.node(name=f"{name}{copy}", mesh=mesh_numbers[name],
                            translation=[radius * math.cos(math.radians(angle)), 0.15 * number,
                                         radius * math.sin(math.radians(angle))],
                            rotation=rotation_quaternion((0, 1, 0), angle))
            glb.doc["nodes"][assembly]["children"].append(node)
    glb.write(path)
    return {"triangles": placed_triangles, "placed primitives": placed_primitives, "meshes": len(meshes),
            "materials": MATERIALS, "nodes": len(glb.doc["nodes"])}


# ---------------------------------------------------------------- the textured model and its scenes


def png(pixels: np.ndarray) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels, np.uint8)).save(out, format="PNG")
    return out.getvalue()


def textured(path: Path) -> dict:
    profile = [(1e-4, 0.0)] + [(0.35 + 0.25 * math.sin(t * 2.8) + 0.1 * t, 1.6 * t) for t in np.linspace(0, 1, 33)] \
        + [(1e-4, 1.6)]
    positions, normals, indices = lathe(profile, 120)
    rings = len(profile)
    u = np.tile(np.linspace(0.0, 1.0, 120, endpoint=False), rings)
    v = np.repeat(np.linspace(0.0, 1.0, rings), 120)
    size = 512
    y, x = np.mgrid[0:size, 0:size] / size
    checker = ((np.floor(x * 16) + np.floor(y * 8)) % 2)[..., None]
    base = (checker * np.array([200, 120, 60]) + (1 - checker) * np.array([60, 90, 160])).astype(np.uint8)
    ridges = np.sin(2 * np.pi * 32 * x) * 0.4
    normal = np.stack([ridges, np.zeros_like(x), np.sqrt(1 - ridges ** 2)], axis=2)
    glb = Glb()
    base_texture, normal_texture = glb.image(png(base)), glb.image(png((normal * 0.5 + 0.5) * 255))
    glb.doc["materials"] = [{"name": "glazed", "normalTexture": {"index": normal_texture},
                             "pbrMetallicRoughness": {"baseColorTexture": {"index": base_texture},
                                                      "metallicFactor": 0.0, "roughnessFactor": 0.35}}]
    glb.doc["meshes"] = [{"name": "vase", "primitives": [glb.primitive(positions, normals, indices, 0,
                                                                        uvs=np.stack([u, v], axis=1))]}]
    glb.node(name="vase", mesh=0)
    glb.write(path)
    return {"triangles": len(indices) // 3}


def instances_scene(path: Path, count: int, distinct: bool = False) -> None:
    side = math.ceil(math.sqrt(count))
    spacing = 1.6
    extent = spacing * (side - 1)
    lines = ['format = "tessera.scene/1"', 'color_pipeline = "linear"', "",
             "[camera]", 'mode = "fixed"', f"position = [{extent / 2:.3f}, {1.2 + 0.9 * extent:.3f}, {2.8 + 1.2 * extent:.3f}]",
             f"target = [{extent / 2:.3f}, 0.5, {extent / 2:.3f}]", "fov_deg = 50", f"far = {20 + 4 * extent:.1f}", "",
             "[sun]", "direction = [-0.4, -1.0, -0.3]", ""]
    for number in range(count):
        row, column = divmod(number, side)
        lines += ["[[object]]", f'name = "vase{number}"', 'model = "textured.glb"',
                  f"transform = {{ translation = [{column * spacing:.2f}, 0, {row * spacing:.2f}] }}"]
        if distinct:
            grey = 0.5 + 0.5 * number / max(count - 1, 1)
            lines += ["[object.material]", f"albedo_color = [{grey:.4f}, 1.0, 1.0]"]
        lines.append("")
    path.write_text("\n".join(lines))


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    print("engine.glb:", engine(out / "engine.glb"))
    print("textured.glb:", textured(out / "textured.glb"))
    for count in (1, 4, 16, 64):
        instances_scene(out / f"instances-{count}.toml", count)
    instances_scene(out / "distinct-64.toml", 64, distinct=True)
    print(f"wrote {out}/instances-{{1,4,16,64}}.toml and distinct-64.toml")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
