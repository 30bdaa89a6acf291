"""Wavefront OBJ (+ MTL): our own small parser.

Supports v / vt / vn / f (v, v/vt, v//vn, v/vt/vn; negative indices count back from the last
vertex defined so far), o / g / usemtl (a new part whenever one changes), and mtllib: Kd / map_Kd,
Ks / Ns / map_Ks, Ke / map_Ke, d / Tr, norm / map_Bump / bump (a normal map, -bm its scale),
disp (height) and the PBR extension's Pr / Pm, into `SurfaceMaterial`s (what else a .mtl says
is listed as unsupported). Texture paths are resolved the forgiving way real files need
(`common.resolve_texture_path`). Polygons are fan-triangulated where convex and ear-clipped
where not (`triangulate`). OBJ is already +Y up, counter-clockwise and bottom-left UV; units are
taken to be metres.
A face only keeps file normals / UVs if every corner of its part has them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tessera.assets.models.common import (Attributes, LoadedModel, Part, read_regular_file, resolve_texture_path,
                                          weld)
from tessera.assets.models.triangulate import triangulate_polygons
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from tessera.scene.material import SurfaceMaterial, TextureRef, UvTransform


_WIDTHS = {"v": (3, 7, 3), "vt": (1, 3, 2), "vn": (3, 3, 3)}  # fields allowed, fields kept
_CORNER_KINDS = (("vertex", "v"), ("texture", "vt"), ("normal", "vn"))


class _Builder:
    """Collects the file's fields as strings while reading it line by line; `finish` converts
    and checks them all at once with numpy (a per-value Python loop took 18 us per face)."""

    def __init__(self, source: str, budget: MeshBudget):
        self.source, self.budget = source, budget
        self.numbers: dict[str, list[str]] = {"v": [], "vt": [], "vn": []}
        self.number_lines: dict[str, list[int]] = {"v": [], "vt": [], "vn": []}
        self.corner_fields: list[str] = []
        self.face_sizes: list[int] = []
        self.face_lines: list[int] = []
        self.face_parts: list[int] = []
        self.face_counts: list[tuple[int, int, int]] = []  # v, vt, vn defined before the face
        self.part_keys: dict[tuple[str, str], int] = {}
        self.group = "default"
        self.material = ""
        self.mtllibs: list[str] = []

    def fail(self, line_number: int, reason: str):
        raise TesseraError(f"{self.source}:{line_number}", reason)

    def line(self, text: str, line_number: int) -> None:
        fields = text.split()
        if not fields or fields[0].startswith("#"):
            return
        keyword, rest = fields[0], fields[1:]
        if keyword in _WIDTHS:
            least, most, keep = _WIDTHS[keyword]
            if not least <= len(rest) <= most:
                self.fail(line_number, f"expected {least} to {most} numbers, got {len(rest)}")
            self.numbers[keyword].extend((rest + ["0"])[:keep])
            self.number_lines[keyword].append(line_number)
        elif keyword == "f":
            if len(rest) < 3:
                self.fail(line_number, f"a face needs at least 3 corners, got {len(rest)}")
            self.corner_fields.extend(rest)
            if len(self.corner_fields) > self.budget.max_vertices:
                self.budget.check_counts(self.source, len(self.corner_fields), 0)
            self.face_sizes.append(len(rest))
            self.face_lines.append(line_number)
            self.face_parts.append(self.part_number())
            self.face_counts.append((len(self.number_lines["v"]), len(self.number_lines["vt"]),
                                     len(self.number_lines["vn"])))
        elif keyword in ("o", "g"):
            self.group = " ".join(rest) or "default"
        elif keyword == "usemtl":
            self.material = " ".join(rest)
        elif keyword == "mtllib":
            self.mtllibs.append(text.split(None, 1)[1].strip() if rest else "")
        # s, l, p, cstype, ... carry nothing we draw: ignored like other readers do.

    def part_number(self) -> int:
        """The part (group, material) faces go to now; each costs a fixed amount of work, so
        their number is bounded like mesh instances are."""
        key = (self.group, self.material)
        if key not in self.part_keys:
            self.part_keys[key] = len(self.part_keys)
            self.budget.check_instances(self.source, len(self.part_keys))
        return self.part_keys[key]

    def vectors(self, keyword: str) -> np.ndarray:
        """All v / vt / vn values as float64 rows, refusing text and non-finite numbers."""
        width = _WIDTHS[keyword][2]
        strings = self.numbers[keyword]
        try:
            values = np.array(strings, dtype=np.float64)
        except ValueError:
            bad = next(i for i, text in enumerate(strings) if not _is_number(text))
            self.fail(self.number_lines[keyword][bad // width], f"not a number: {strings[bad]!r}")
        finite = np.isfinite(values)
        if not finite.all():
            bad = int(np.argmin(finite))
            self.fail(self.number_lines[keyword][bad // width], f"non-finite number {strings[bad]!r}")
        return values.reshape(-1, width)

    def corners(self) -> np.ndarray:
        """(C, 3) zero-based v, vt, vn of every face corner; -1 where a corner has no vt / vn."""
        fields = self.corner_fields
        if any("/" in f for f in fields):
            pieces = [f.split("/") for f in fields]
            for number, piece in enumerate(pieces):
                if len(piece) > 3 or not piece[0]:
                    self.fail(self._line_of_corner(number), f"bad face corner {fields[number]!r}")
            columns = [[p[0] for p in pieces], [p[1] if len(p) > 1 else "" for p in pieces],
                       [p[2] if len(p) > 2 else "" for p in pieces]]
        else:
            columns = [fields, [""] * len(fields), [""] * len(fields)]
        counts = np.repeat(np.array(self.face_counts, np.int64).reshape(-1, 3), self.face_sizes, axis=0)
        resolved = np.empty((len(fields), 3), np.int64)
        for k, (what, _) in enumerate(_CORNER_KINDS):
            resolved[:, k] = self._resolve(columns[k], counts[:, k], what)
        return resolved

    def _resolve(self, strings: list[str], counts: np.ndarray, what: str) -> np.ndarray:
        present = np.array([bool(s) for s in strings]) if what != "vertex" else np.ones(len(strings), bool)
        padded = [s or "0" for s in strings]
        try:  # map(int) is ~10x faster than numpy's own string-to-integer conversion
            raw = np.fromiter(map(int, padded), np.int64, len(padded))
        except (ValueError, OverflowError):
            bad = next(i for i, text in enumerate(padded) if not _is_int(text))
            self.fail(self._line_of_corner(bad), f"bad {what} index {strings[bad]!r}")
        index = np.where(raw > 0, raw - 1, counts + raw)
        wrong = present & ((raw == 0) | (index < 0) | (index >= counts))
        if wrong.any():
            bad = int(np.argmax(wrong))
            self.fail(self._line_of_corner(bad),
                      f"{what} index {int(raw[bad])} out of range ({int(counts[bad])} defined)")
        return np.where(present, index, -1)

    def _line_of_corner(self, corner: int) -> int:
        face = int(np.searchsorted(np.cumsum(self.face_sizes), corner, side="right"))
        return self.face_lines[face]


def load_obj(path: Path, data: bytes, budget: MeshBudget) -> LoadedModel:
    source = str(path)
    if b"\x00" in data:
        raise TesseraError(source, "not a text OBJ file (contains NUL bytes)")
    text = data.decode("utf-8", errors="replace")
    builder = _Builder(source, budget)
    for line_number, line in enumerate(text.splitlines(), 1):
        builder.line(line, line_number)
    budget.check_counts(source, len(builder.number_lines["v"]), 0)
    vectors = {keyword: builder.vectors(keyword) for keyword in _WIDTHS}
    if not builder.face_sizes:
        raise TesseraError(source, "no faces in OBJ file")
    corners = builder.corners()
    part_keys = list(builder.part_keys)
    material_names = list(dict.fromkeys(material for _, material in part_keys))
    model = LoadedModel(path.stem, [], [], source_meshes=len({g for g, _ in part_keys}))
    library = _read_materials(path, builder.mtllibs, model)
    model.materials = [library.get(name, SurfaceMaterial(name=name or "default", metallic=0.0))
                       for name in material_names]
    sizes = np.array(builder.face_sizes, np.int64)
    face_parts = np.array(builder.face_parts, np.int64)
    corner_parts = np.repeat(face_parts, sizes)
    for number, (group, material) in enumerate(part_keys):
        part = _part(vectors, group, corners[corner_parts == number], sizes[face_parts == number],
                     material_names.index(material))
        model.attributes.add(part)
        model.parts.append(part)
    return model


def _part(vectors: dict, group: str, corners: np.ndarray, sizes: np.ndarray, material: int) -> Part:
    starts = np.cumsum(sizes) - sizes
    has_uv = bool((corners[:, 1] >= 0).all())
    has_normal = bool((corners[:, 2] >= 0).all())
    keys = corners * np.array([1, int(has_uv), int(has_normal)]) - np.array([0, 1 - has_uv, 1 - has_normal])
    (unique_keys,), corner_to_vertex = weld([keys])
    unique_keys = unique_keys.astype(np.int64)
    positions = vectors["v"][unique_keys[:, 0]]
    uvs = vectors["vt"][unique_keys[:, 1]] if has_uv else None
    normals = vectors["vn"][unique_keys[:, 2]] if has_normal else None
    indices = corner_to_vertex[triangulate_polygons(vectors["v"][corners[:, 0]], starts, sizes)]
    return Part(group, positions, indices, normals, uvs, None, material)


def _is_int(text: str) -> bool:
    """An index the int64 arrays can hold: a longer run of digits is as bad as a letter."""
    try:
        value = int(text)
    except ValueError:
        return False
    return -2**63 <= value < 2**63


MAX_MTL_BYTES = 16 * 1024 * 1024
_MAP_KEYS = {"map_kd": "albedo", "norm": "normal", "map_bump": "normal", "bump": "normal",
             "disp": "height", "map_disp": "height", "map_ke": "emissive", "map_ks": "specular_map"}
_COLOR_KEYS = {"kd": "albedo_color", "ks": "specular_color", "ke": "emissive_color"}
_NUMBER_KEYS = {"ns": ("shininess", 0.0, 10000.0), "pr": ("roughness", 0.0, 1.0), "pm": ("metallic", 0.0, 1.0)}
# Read and not drawn, so listed as unsupported (once per file): ambient colour and map,
# index of refraction, transmission filter, illumination model, opacity and reflection maps, ...
_NOTED_KEYS = {"ka": "Ka (ambient colour)", "map_ka": "map_Ka", "ni": "Ni (index of refraction)",
               "tf": "Tf (transmission filter)", "map_d": "map_d (opacity map)", "map_ns": "map_Ns",
               "refl": "refl (reflection map)", "map_pr": "map_Pr", "map_pm": "map_Pm", "ps": "Ps (sheen)",
               "pc": "Pc (clearcoat)", "aniso": "aniso"}
# Texture options and how many values follow each (-o/-s/-t take one to three numbers).
_OPTION_ARGS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
                "-imfchan": 1, "-mm": 2, "-texres": 1, "-type": 1, "-o": 3, "-s": 3, "-t": 3}


def _read_materials(obj_path: Path, libraries: list[str], model: LoadedModel) -> dict[str, SurfaceMaterial]:
    """Materials from the mtllib files that exist; a missing library is not an error (OBJ
    files are often shipped without one): the materials keep their names, and it is listed."""
    materials: dict[str, SurfaceMaterial] = {}
    for library in libraries:
        mtl = resolve_texture_path(obj_path.parent, library)
        try:
            data = read_regular_file(mtl, MAX_MTL_BYTES, str(obj_path), "material library")
        except TesseraError:
            model.note_unsupported(f"material library {library!r} (not found)")
            continue
        text = data.decode("utf-8", errors="replace")
        _parse_mtl(text, mtl.parent, materials, model)
    return materials


class _MtlMaterial:
    """One newmtl block while it is read: the keys set so far, and what it ignored."""

    def __init__(self, name: str):
        self.name = name
        self.values: dict = {"metallic": 0.0}  # MTL describes dielectrics unless Pm says otherwise
        self.unsupported: list[str] = []
        self.dissolve_seen = False
        self.stated: set[str] = set()  # keys the block wrote (metallic has a default of its own)

    def finish(self) -> SurfaceMaterial:
        values = dict(self.values)
        if values.get("opacity", 1.0) < 1.0:
            values["alpha_mode"] = "blend"
        if "roughness" in values or "metallic" in self.stated:
            values["shading"] = "metallic_roughness"  # the PBR extension's Pr / Pm describe it
        if "roughness" not in values and "shininess" in values:
            # Blinn-Phong exponent -> roughness, the usual n = 2 / alpha^2 - 2 with alpha = r^2.
            values["roughness"] = float((2.0 / (values["shininess"] + 2.0)) ** 0.25)
        return SurfaceMaterial(name=self.name, unsupported=tuple(self.unsupported), **values)


def _parse_mtl(text: str, folder: Path, materials: dict[str, SurfaceMaterial], model: LoadedModel) -> None:
    current: _MtlMaterial | None = None
    pending: list[_MtlMaterial] = []
    for line in text.splitlines():
        fields = line.split()
        if not fields or fields[0].startswith("#"):
            continue
        keyword = fields[0].lower()
        if keyword == "newmtl":
            current = _MtlMaterial(" ".join(fields[1:]))
            pending.append(current)
        elif current is not None:
            _mtl_statement(current, keyword, fields, folder, model)
    for block in pending:
        materials.setdefault(block.name, block.finish())


def _mtl_statement(current: _MtlMaterial, keyword: str, fields: list[str], folder: Path, model: LoadedModel) -> None:
    values = current.values
    if keyword in _MAP_KEYS:
        reference, bump = _texture_reference(fields[1:], folder)
        slot = _MAP_KEYS[keyword]
        if reference is not None and (slot not in values or keyword == "norm"):
            values[slot] = reference
            if slot == "normal" and bump is not None:
                values["normal_scale"] = bump
    elif keyword in _COLOR_KEYS:
        colour = _numbers(fields[1:4])
        if colour is not None and len(colour) == 3:
            values[_COLOR_KEYS[keyword]] = tuple(min(max(c, 0.0), 1.0 if keyword != "ke" else 1e6) for c in colour)
    elif keyword in _NUMBER_KEYS:
        key, low, high = _NUMBER_KEYS[keyword]
        number = _numbers(fields[1:2])
        if number:
            values[key] = min(max(number[0], low), high)
            current.stated.add(key)
    elif keyword in ("d", "tr"):
        number = _numbers(fields[-1:])  # `d -halo 0.5`: the value is last
        if number and (keyword == "d" or not current.dissolve_seen):  # d wins over Tr
            opacity = number[0] if keyword == "d" else 1.0 - number[0]
            values["opacity"] = min(max(opacity, 0.0), 1.0)
            current.dissolve_seen |= keyword == "d"
    elif keyword in _NOTED_KEYS:
        model.note_unsupported(f"MTL {_NOTED_KEYS[keyword]}")
    elif keyword != "illum":  # the illumination model: tessera's techniques decide the shading
        model.note_unsupported(f"MTL {fields[0]}")


def _numbers(tokens: list[str]) -> list[float] | None:
    try:
        values = [float(t) for t in tokens]
    except ValueError:
        return None
    return values if values and all(np.isfinite(values)) else None


def _texture_reference(tokens: list[str], folder: Path) -> tuple[TextureRef | None, float | None]:
    """The map a texture statement names, after its options (-bm: the bump multiplier,
    returned; -o/-s: a UV offset and scale, kept as the texture's transform)."""
    i, bump, offset, scale = 0, None, (0.0, 0.0), (1.0, 1.0)
    while i < len(tokens) and tokens[i].lower() in _OPTION_ARGS:
        option = tokens[i].lower()
        i += 1
        if option in ("-o", "-s", "-t"):  # one to three numbers
            taken = []
            while len(taken) < 3 and i < len(tokens) and _is_number(tokens[i]):
                taken.append(float(tokens[i]))
                i += 1
            if option == "-o" and taken:
                offset = (taken[0], taken[1] if len(taken) > 1 else 0.0)
            elif option == "-s" and taken:
                scale = (taken[0], taken[1] if len(taken) > 1 else taken[0])
        else:
            arguments = tokens[i:i + _OPTION_ARGS[option]]
            if option == "-bm" and arguments and _is_number(arguments[0]):
                bump = float(arguments[0])
            i += _OPTION_ARGS[option]
    stated = " ".join(tokens[i:])
    if not stated:
        return None, bump
    # MTL's UVs are tessera's (origin bottom-left): uv' = scale * uv + offset there, which in
    # glTF's terms (UvTransform) is the same scale with the v offset measured from the top.
    transform = UvTransform(offset=(offset[0], 1.0 - scale[1] - offset[1]), scale=scale)
    if transform == UvTransform(offset=(0.0, 0.0), scale=(1.0, 1.0)):
        transform = UvTransform()
    return TextureRef(path=resolve_texture_path(folder, stated), stated=stated, transform=transform), bump


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True

