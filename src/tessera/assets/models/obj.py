"""Wavefront OBJ (+ MTL): our own small parser.

Supports v / vt / vn / f (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last
vertex defined so far), o / g / usemtl (a new part whenever one changes), mtllib with map_Kd,
norm / map_Bump / bump (normal map) and disp (height). Polygons are fan-triangulated. OBJ is
already +Y up, counter-clockwise and bottom-left UV; units are taken to be metres.
A face only keeps file normals / UVs if every corner of its part has them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tessera.assets.models.common import Attributes, LoadedModel, Part, fan_triangles, read_regular_file, weld
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from tessera.scene.mesh import MaterialRef


class _Builder:
    """Accumulates corners per (group, material) while the file is read line by line."""

    def __init__(self, source: str, budget: MeshBudget):
        self.source, self.budget = source, budget
        self.positions: list[tuple[float, ...]] = []
        self.uvs: list[tuple[float, ...]] = []
        self.normals: list[tuple[float, ...]] = []
        self.group = "default"
        self.material = ""
        self.parts: dict[tuple[str, str], list[list[tuple[int, int, int]]]] = {}
        self.mtllibs: list[str] = []
        self.corner_total = 0

    def fail(self, line_number: int, reason: str):
        raise TesseraError(f"{self.source}:{line_number}", reason)

    def floats(self, fields: list[str], line_number: int, least: int, most: int, keep: int) -> tuple:
        if not least <= len(fields) <= most:
            self.fail(line_number, f"expected {least} to {most} numbers, got {len(fields)}")
        try:
            values = tuple(float(f) for f in fields[:keep])
        except ValueError:
            self.fail(line_number, f"not a number in {' '.join(fields)!r}")
        if not all(np.isfinite(values)):
            self.fail(line_number, f"non-finite number in {' '.join(fields)!r}")
        return values + (0.0,) * (keep - len(values))

    def resolve(self, text: str, count: int, line_number: int, what: str) -> int:
        try:
            number = int(text)
        except ValueError:
            self.fail(line_number, f"bad {what} index {text!r}")
        index = number - 1 if number > 0 else count + number
        if number == 0 or not 0 <= index < count:
            self.fail(line_number, f"{what} index {number} out of range ({count} defined)")
        return index

    def face(self, fields: list[str], line_number: int) -> None:
        if len(fields) < 3:
            self.fail(line_number, f"a face needs at least 3 corners, got {len(fields)}")
        corners = []
        for field in fields:
            pieces = field.split("/")
            if len(pieces) > 3 or not pieces[0]:
                self.fail(line_number, f"bad face corner {field!r}")
            v = self.resolve(pieces[0], len(self.positions), line_number, "vertex")
            t = self.resolve(pieces[1], len(self.uvs), line_number, "texture") if len(pieces) > 1 and pieces[1] else -1
            n = self.resolve(pieces[2], len(self.normals), line_number, "normal") if len(pieces) > 2 and pieces[2] else -1
            corners.append((v, t, n))
        self.corner_total += len(corners)
        self.budget.check_counts(self.source, self.corner_total, self.corner_total)
        self.parts.setdefault((self.group, self.material), []).append(corners)

    def line(self, text: str, line_number: int) -> None:
        fields = text.split()
        if not fields or fields[0].startswith("#"):
            return
        keyword, rest = fields[0], fields[1:]
        if keyword == "v":
            self.positions.append(self.floats(rest, line_number, 3, 7, 3))  # x y z [w | r g b]
        elif keyword == "vt":
            self.uvs.append(self.floats(rest, line_number, 1, 3, 2))
        elif keyword == "vn":
            self.normals.append(self.floats(rest, line_number, 3, 3, 3))
        elif keyword == "f":
            self.face(rest, line_number)
        elif keyword in ("o", "g"):
            self.group = " ".join(rest) or "default"
        elif keyword == "usemtl":
            self.material = " ".join(rest)
        elif keyword == "mtllib":
            self.mtllibs.append(text.split(None, 1)[1].strip() if rest else "")
        # s, l, p, cstype, ... carry nothing we draw: ignored like other readers do.


def load_obj(path: Path, data: bytes, budget: MeshBudget) -> LoadedModel:
    source = str(path)
    if b"\x00" in data:
        raise TesseraError(source, "not a text OBJ file (contains NUL bytes)")
    text = data.decode("utf-8", errors="replace")
    builder = _Builder(source, budget)
    for line_number, line in enumerate(text.splitlines(), 1):
        builder.line(line, line_number)
        if len(builder.positions) > budget.max_vertices:
            budget.check_counts(source, len(builder.positions), 0)
    if not builder.parts:
        raise TesseraError(source, "no faces in OBJ file")
    material_names = sorted({material for _, material in builder.parts}, key=_first_use(builder))
    library = _read_materials(path, builder.mtllibs)
    materials = [library.get(name, MaterialRef(name=name or "default")) for name in material_names]
    model = LoadedModel(path.stem, [], materials, source_meshes=len({g for g, _ in builder.parts}))
    for (group, material), faces in builder.parts.items():
        part = _part(builder, group, faces, material_names.index(material))
        model.attributes.add(part)
        model.parts.append(part)
    model.textures = sorted({t for m in materials for t in (m.albedo, m.normal, m.height) if t})
    return model


def _first_use(builder: _Builder):
    order = {key[1]: i for i, key in reversed(list(enumerate(builder.parts)))}
    return lambda name: order[name]


def _part(builder: _Builder, group: str, faces: list, material: int) -> Part:
    sizes = np.array([len(f) for f in faces], np.int64)
    corners = np.array([c for f in faces for c in f], np.int64).reshape(-1, 3)
    starts = np.cumsum(sizes) - sizes
    has_uv = bool((corners[:, 1] >= 0).all())
    has_normal = bool((corners[:, 2] >= 0).all())
    keys = corners * np.array([1, int(has_uv), int(has_normal)]) - np.array([0, 1 - has_uv, 1 - has_normal])
    (unique_keys,), corner_to_vertex = weld([keys])
    unique_keys = unique_keys.astype(np.int64)
    positions = np.asarray(builder.positions, np.float64)[unique_keys[:, 0]]
    uvs = np.asarray(builder.uvs, np.float64)[unique_keys[:, 1]] if has_uv else None
    normals = np.asarray(builder.normals, np.float64)[unique_keys[:, 2]] if has_normal else None
    indices = corner_to_vertex[fan_triangles(starts, sizes)]
    return Part(group, positions, indices, normals, uvs, None, material)


MAX_MTL_BYTES = 16 * 1024 * 1024
_MAP_KEYS = {"map_kd": "albedo", "norm": "normal", "map_bump": "normal", "bump": "normal",
             "disp": "height", "map_disp": "height"}
# Texture options and how many values follow each (-o/-s/-t take one to three numbers).
_OPTION_ARGS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-texres": 1, "-type": 1, "-o": 3, "-s": 3, "-t": 3}


def _read_materials(obj_path: Path, libraries: list[str]) -> dict[str, MaterialRef]:
    """Materials from the mtllib files that exist; a missing library is not an error (OBJ
    files are often shipped without one) and the materials keep just their names."""
    materials: dict[str, MaterialRef] = {}
    for library in libraries:
        mtl = obj_path.parent / library.replace("\\", "/")
        try:
            data = read_regular_file(mtl, MAX_MTL_BYTES, str(obj_path), "material library")
        except TesseraError:
            continue  # missing or unreadable: the materials keep their names
        text = data.decode("utf-8", errors="replace")
        _parse_mtl(text, materials)
    return materials


def _parse_mtl(text: str, materials: dict[str, MaterialRef]) -> None:
    current = None
    for line in text.splitlines():
        fields = line.split()
        if not fields or fields[0].startswith("#"):
            continue
        keyword = fields[0].lower()
        if keyword == "newmtl":
            current = materials.setdefault(" ".join(fields[1:]), MaterialRef(name=" ".join(fields[1:])))
        elif current is not None and keyword in _MAP_KEYS:
            name = _texture_file(fields[1:])
            slot = _MAP_KEYS[keyword]
            if name and (getattr(current, slot) is None or keyword == "norm"):
                setattr(current, slot, name)
        elif current is not None and keyword == "kd" and len(fields) >= 4:
            try:
                colour = tuple(float(v) for v in fields[1:4])
            except ValueError:
                continue
            if all(np.isfinite(colour)):
                current.base_color = colour


def _texture_file(tokens: list[str]) -> str | None:
    """The file name after any texture options, with separators made '/'."""
    i = 0
    while i < len(tokens) and tokens[i].lower() in _OPTION_ARGS:
        option = tokens[i].lower()
        i += 1
        if option in ("-o", "-s", "-t"):  # one to three numbers
            taken = 0
            while taken < 3 and i < len(tokens) and _is_number(tokens[i]):
                i, taken = i + 1, taken + 1
        else:
            i += _OPTION_ARGS[option]
    name = " ".join(tokens[i:]).replace("\\", "/")
    return name or None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True

