"""Scene files: a versioned TOML format (docs/scene-format.md) read into `tessera.scene.scene.Scene`.

The loader is strict on purpose. A scene file is written by hand, and a typo that is silently
ignored ("albedo_colour") costs far more time than an error that names it. So every key is
known, every value is type- and range-checked, every referenced file must exist, and every
error names the file, the key path and the problem:

    scene.toml: object[2].material.height: no such file 'h.dds'

Nothing is loaded here (no textures, no meshes, no GL): the result is plain data with paths
resolved against the scene file's folder.
"""

from __future__ import annotations

import difflib
import inspect
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tessera.errors import TesseraError
from tessera.scene.material import ALPHA_MODES, MAP_KEYS, SHADING_MODELS, TextureRef
from tessera.scene.primitives import PRIMITIVES
from tessera.scene.scene import (MAX_POINT_LIGHTS, MAX_SPOT_LIGHTS, Ambient, Camera, DirectionalLight, Material,
                                 PointLight, Scene, SceneObject, ShadowSettings, SpotLight, Transform)

FORMAT = "tessera.scene/1"
TEXTURE_SUFFIXES = (".dds", ".png", ".jpg", ".jpeg", ".tga")
MODEL_SUFFIXES = (".fbx", ".gltf", ".glb", ".obj")
FONT_SUFFIXES = (".png",)
METRICS_SUFFIXES = (".json",)
MAX_SCENE_BYTES = 4 * 1024 * 1024  # a hand-written scene is a few KiB; refuse what cannot be one
MAX_PRIMITIVE_COUNT = 1024  # divisions/segments/rings/flutes: 1024² vertices is already a lot
SHADOW_MAP_SIZES = tuple(2 ** k for k in range(6, 15))  # 64 .. 16384

TOP_LEVEL_KEYS = ("format", "color_pipeline", "camera", "ambient", "sun", "point_light", "spot_light", "shadows", "font", "object")
CAMERA_KEYS = ("mode", "target", "radius", "height", "period_s", "position", "fov_deg", "near", "far")
ORBIT_ONLY_KEYS = ("radius", "height", "period_s")
AMBIENT_KEYS = ("color", "intensity")
SUN_KEYS = ("direction", "color", "intensity", "casts_shadows")
POINT_LIGHT_KEYS = ("position", "color", "intensity", "range", "casts_shadows")
SPOT_LIGHT_KEYS = ("position", "direction", "color", "intensity", "range", "inner_deg", "outer_deg", "casts_shadows")
SHADOW_KEYS = ("map_size", "darkening", "depth_bias", "slope_bias", "pcf")
FONT_KEYS = ("atlas", "metrics")
OBJECT_KEYS = ("name", "model", "primitive", "args", "transform", "material", "casts_shadows")
TRANSFORM_KEYS = ("translation", "rotation_deg", "scale")
MATERIAL_KEYS = ("albedo", "height", "normal", "albedo_color", "ambient_k", "diffuse_k", "displacement", "tiling",
                 "specular_color", "shininess", "specular_map", "opacity", "normal_scale", "occlusion",
                 "occlusion_strength", "emissive", "emissive_color", "metallic", "roughness", "metallic_roughness",
                 "alpha_mode", "alpha_cutoff", "double_sided", "shading")
EMBEDDED_PREFIX = "embedded:"  # a map naming an image the object's model file holds
COLOR_PIPELINES = ("stored", "linear")


# --------------------------------------------------------------------------------------------
# Public API


def load_scene(path: str | os.PathLike, check_files: bool = True) -> Scene:
    """Read and validate a scene file; referenced files are checked to exist, not loaded."""
    path = Path(path)
    try:
        if path.is_dir():
            raise TesseraError(path, "is a folder, not a scene file")
        size = path.stat().st_size
        if size > MAX_SCENE_BYTES:
            raise TesseraError(path, f"{size} bytes is too large for a scene file (limit {MAX_SCENE_BYTES})")
        data = path.read_bytes()
    except FileNotFoundError:
        raise TesseraError(path, "no such file") from None
    except OSError as exc:
        raise TesseraError(path, f"cannot read: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise TesseraError(path, f"not UTF-8 text (bad byte at offset {exc.start})") from None
    return parse_scene_text(text, path, check_files=check_files)


def parse_scene_text(text: str, source_path: str | os.PathLike, check_files: bool = True) -> Scene:
    """The core of `load_scene`: `source_path` names the file in errors and anchors relative paths.

    Reads nothing but (when `check_files`) the existence of referenced files, so a fuzzer can
    drive it without touching the disk.
    """
    source = Path(source_path)
    document = _parse_toml(text, source)
    context = _Context(source=source, base=Path(os.path.abspath(source.parent)), check_files=check_files)
    return _read_scene(_Table(context, document, ""))


def scene_to_toml(scene: Scene, base_dir: str | os.PathLike) -> str:
    """Write `scene` as scene-file text, paths relative to `base_dir`: `parse_scene_text` reads it back equal."""
    return _Writer(Path(base_dir)).scene(scene)


# --------------------------------------------------------------------------------------------
# TOML and the checked table reader


def _parse_toml(text: str, source: Path) -> dict:
    if len(text) > MAX_SCENE_BYTES:
        raise TesseraError(source, f"{len(text)} characters is too large for a scene file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise TesseraError(source, f"TOML syntax error: {exc}") from None
    except RecursionError:
        raise TesseraError(source, "TOML syntax error: values nested too deeply") from None


@dataclass
class _Context:
    source: Path
    base: Path
    check_files: bool

    def fail(self, where: str, problem: str) -> TesseraError:
        return TesseraError(self.source, f"{where}: {problem}" if where else problem)


class _Table:
    """One TOML table and its key path (`object[2].material`), with typed, range-checked getters."""

    def __init__(self, context: _Context, data: Any, where: str):
        self.context = context
        self.where = where
        if not isinstance(data, dict):
            raise context.fail(where, f"must be a table, not {_describe(data)}")
        self.data = data

    def key_path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key: str, problem: str) -> TesseraError:
        return self.context.fail(self.key_path(key), problem)

    def only(self, allowed: tuple[str, ...]) -> None:
        """Unknown keys are errors, with the closest known key as a suggestion."""
        for key in self.data:
            if key not in allowed:
                hint = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
                suggestion = f"; did you mean '{hint[0]}'?" if hint else f"; known keys: {', '.join(allowed)}"
                raise self.fail(key, f"unknown key{suggestion}")

    def has(self, key: str) -> bool:
        return key in self.data

    def table(self, key: str) -> _Table:
        return _Table(self.context, self.data.get(key, {}), self.key_path(key))

    def tables(self, key: str) -> list[_Table]:
        value = self.data.get(key, [])
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array of tables: write [[{key}]], not [{key}]")
        return [_Table(self.context, item, f"{self.key_path(key)}[{i}]") for i, item in enumerate(value)]

    def string(self, key: str, default: str | None = None, choices: tuple[str, ...] | None = None) -> str | None:
        if key not in self.data:
            return default
        value = self.data[key]
        if not isinstance(value, str):
            raise self.fail(key, f"must be a string, not {_describe(value)}")
        if choices is not None and value not in choices:
            hint = difflib.get_close_matches(value, choices, n=1, cutoff=0.6)
            suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
            raise self.fail(key, f"must be one of {', '.join(repr(c) for c in choices)}, not {value!r}{suggestion}")
        return value

    def boolean(self, key: str, default: bool) -> bool:
        value = self.data.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(key, f"must be true or false, not {_describe(value)}")
        return value

    def number(self, key: str, default: float, low: float | None = None, high: float | None = None,
               low_open: bool = False) -> float:
        if key not in self.data:
            return default
        return _check_number(self, key, self.data[key], low, high, low_open)

    def integer(self, key: str, default: int, low: int, high: int) -> int:
        value = self.data.get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(key, f"must be an integer, not {_describe(value)}")
        if not low <= value <= high:
            raise self.fail(key, f"must be in {low}..{high}, not {value}")
        return value

    def vector(self, key: str, default: tuple, size: int, low: float | None = None, high: float | None = None,
               low_open: bool = False, scalar_ok: bool = False) -> tuple[float, ...]:
        """`size` numbers; `scalar_ok` lets one number stand for all of them (scale = 2)."""
        if key not in self.data:
            return default
        value = self.data[key]
        if scalar_ok and _is_number(value):
            return (_check_number(self, key, value, low, high, low_open),) * size
        if not isinstance(value, list) or len(value) != size:
            shape = f"{size} numbers" + (" or one number" if scalar_ok else "")
            raise self.fail(key, f"must be {shape}, like [{', '.join(['0'] * size)}], not {_describe(value)}")
        return tuple(_check_number(self, f"{key}[{i}]", v, low, high, low_open) for i, v in enumerate(value))

    def direction(self, key: str, default: tuple) -> tuple[float, float, float]:
        value = self.vector(key, default, 3)
        if math.hypot(*value) < 1e-6:
            raise self.fail(key, "must not be the zero vector")
        return value

    def color(self, key: str, default: tuple, high: float | None = None) -> tuple[float, float, float]:
        return self.vector(key, default, 3, low=0.0, high=high)

    def file(self, key: str, suffixes: tuple[str, ...]) -> Path | None:
        """A path relative to the scene file's folder (or absolute) that must exist when checked."""
        written = self.string(key)
        if written is None:
            return None
        if not written.strip() or "\0" in written:
            raise self.fail(key, f"{written!r} is not a file name")
        resolved = self.context.base / written
        if resolved.suffix.lower() not in suffixes:
            raise self.fail(key, f"'{written}' has an unsupported extension; expected one of {', '.join(suffixes)}")
        if self.context.check_files:
            try:
                is_file, is_dir = resolved.is_file(), resolved.is_dir()
            except (OSError, ValueError):
                is_file = is_dir = False
            if is_dir:
                raise self.fail(key, f"'{written}' is a folder, not a file")
            if not is_file:
                raise self.fail(key, f"no such file '{written}'")
        return resolved


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _check_number(table: _Table, key: str, value: Any, low, high, low_open) -> float:
    if not _is_number(value):
        raise table.fail(key, f"must be a number, not {_describe(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise table.fail(key, f"must be a finite number, not {value}")
    if low is not None and (value <= low if low_open else value < low):
        raise table.fail(key, f"must be {'>' if low_open else '>='} {low:g}, not {value:g}")
    if high is not None and value > high:
        raise table.fail(key, f"must be <= {high:g}, not {value:g}")
    return value


def _describe(value: Any) -> str:
    kind = {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "an array",
            dict: "a table"}.get(type(value), type(value).__name__)
    shown = repr(value)
    return kind if len(shown) > 40 or isinstance(value, (dict, list)) else f"{kind} ({shown})"


# --------------------------------------------------------------------------------------------
# The scene's sections


def _read_scene(top: _Table) -> Scene:
    top.only(TOP_LEVEL_KEYS)
    _check_format(top)
    if top.has("sun") and not isinstance(top.data["sun"], dict):
        raise top.fail("sun", f"must be a table [sun], not {_describe(top.data['sun'])}")
    objects = [_read_object(t, i) for i, t in enumerate(top.tables("object"))]
    if not objects:
        raise top.context.fail("", "no [[object]] tables: the scene has nothing to draw")
    atlas, metrics = _read_font(top)
    return Scene(
        path=top.context.source,
        color_pipeline=top.string("color_pipeline", "stored", choices=COLOR_PIPELINES),
        camera=_read_camera(top.table("camera")),
        ambient=_read_ambient(top.table("ambient")),
        sun=_read_sun(top.table("sun")) if top.has("sun") else None,
        point_lights=[_read_point_light(t) for t in _at_most(top, "point_light", MAX_POINT_LIGHTS)],
        spot_lights=[_read_spot_light(t) for t in _at_most(top, "spot_light", MAX_SPOT_LIGHTS)],
        objects=objects,
        shadows=_read_shadows(top.table("shadows")),
        font=atlas,
        font_metrics=metrics,
        camera_given=top.has("camera"),
        lights_given=any(top.has(key) for key in ("sun", "point_light", "spot_light")),
    )


def _at_most(top: _Table, key: str, most: int) -> list[_Table]:
    tables = top.tables(key)
    if len(tables) > most:
        raise top.fail(f"{key}[{most}]", f"{len(tables)} [[{key}]] tables; tessera draws at most {most}")
    return tables


def _check_format(top: _Table) -> None:
    if not top.has("format"):
        raise top.fail("format", f'missing; the first line of a scene file is format = "{FORMAT}"')
    written = top.string("format")
    if written == FORMAT:
        return
    family, _, version = written.partition("/")
    if family == "tessera.scene" and version:
        raise top.fail("format", f"version {version!r} is not supported; this tessera reads {FORMAT!r}")
    raise top.fail("format", f"must be {FORMAT!r}, not {written!r}")


def _read_camera(t: _Table) -> Camera:
    t.only(CAMERA_KEYS)
    d = Camera()
    mode = t.string("mode", d.mode, choices=("orbit", "fixed"))
    wrong = [k for k in (ORBIT_ONLY_KEYS if mode == "fixed" else ("position",)) if t.has(k)]
    if wrong:
        raise t.fail(wrong[0], f"is not used when mode = {mode!r}")
    if mode == "fixed" and not t.has("position"):
        raise t.fail("position", 'required when mode = "fixed"')
    camera = Camera(
        mode=mode,
        target=t.vector("target", d.target, 3),
        radius=t.number("radius", d.radius, low=0.0, low_open=True),
        height=t.number("height", d.height),
        period_s=t.number("period_s", d.period_s, low=0.0),
        position=t.vector("position", d.position, 3),
        fov_deg=t.number("fov_deg", d.fov_deg, low=0.0, high=179.0, low_open=True),
        near=t.number("near", d.near, low=0.0, low_open=True),
        far=t.number("far", d.far, low=0.0, low_open=True),
    )
    if camera.far <= camera.near:
        raise t.fail("far", f"must be greater than near ({camera.near:g}), not {camera.far:g}")
    if mode == "fixed" and math.dist(camera.position, camera.target) < 1e-6:
        raise t.fail("position", "must differ from target")
    return camera


def _read_ambient(t: _Table) -> Ambient:
    t.only(AMBIENT_KEYS)
    d = Ambient()
    return Ambient(color=t.color("color", d.color), intensity=t.number("intensity", d.intensity, low=0.0))


def _read_sun(t: _Table) -> DirectionalLight:
    t.only(SUN_KEYS)
    d = DirectionalLight()
    return DirectionalLight(direction=t.direction("direction", d.direction), color=t.color("color", d.color),
                            intensity=t.number("intensity", d.intensity, low=0.0),
                            casts_shadows=t.boolean("casts_shadows", d.casts_shadows))


def _read_point_light(t: _Table) -> PointLight:
    t.only(POINT_LIGHT_KEYS)
    d = PointLight()
    return PointLight(position=t.vector("position", d.position, 3), color=t.color("color", d.color),
                      intensity=t.number("intensity", d.intensity, low=0.0),
                      range=t.number("range", d.range, low=0.0, low_open=True),
                      casts_shadows=t.boolean("casts_shadows", d.casts_shadows))


def _read_spot_light(t: _Table) -> SpotLight:
    t.only(SPOT_LIGHT_KEYS)
    d = SpotLight()
    light = SpotLight(position=t.vector("position", d.position, 3), direction=t.direction("direction", d.direction),
                      color=t.color("color", d.color), intensity=t.number("intensity", d.intensity, low=0.0),
                      range=t.number("range", d.range, low=0.0, low_open=True),
                      inner_deg=t.number("inner_deg", d.inner_deg, low=0.0, high=90.0),
                      outer_deg=t.number("outer_deg", d.outer_deg, low=0.0, high=90.0, low_open=True),
                      casts_shadows=t.boolean("casts_shadows", d.casts_shadows))
    if light.inner_deg > light.outer_deg:
        raise t.fail("inner_deg", f"must not exceed outer_deg ({light.outer_deg:g}), not {light.inner_deg:g}")
    return light


def _read_shadows(t: _Table) -> ShadowSettings:
    t.only(SHADOW_KEYS)
    d = ShadowSettings()
    size = t.integer("map_size", d.map_size, SHADOW_MAP_SIZES[0], SHADOW_MAP_SIZES[-1])
    if size not in SHADOW_MAP_SIZES:
        raise t.fail("map_size", f"must be a power of two ({SHADOW_MAP_SIZES[0]}..{SHADOW_MAP_SIZES[-1]}), not {size}")
    return ShadowSettings(map_size=size, darkening=t.number("darkening", d.darkening, low=0.0, high=1.0),
                          depth_bias=t.number("depth_bias", d.depth_bias, low=0.0, high=1.0),
                          slope_bias=t.number("slope_bias", d.slope_bias, low=0.0, high=100.0),
                          pcf=t.boolean("pcf", d.pcf))


def _read_font(top: _Table) -> tuple[Path | None, Path | None]:
    if not top.has("font"):
        return None, None
    t = top.table("font")
    t.only(FONT_KEYS)
    for key in FONT_KEYS:
        if not t.has(key):
            raise t.fail(key, "required in [font]")
    return t.file("atlas", FONT_SUFFIXES), t.file("metrics", METRICS_SUFFIXES)


def _read_object(t: _Table, index: int) -> SceneObject:
    t.only(OBJECT_KEYS)
    if t.has("model") == t.has("primitive"):
        raise t.context.fail(t.where, "needs exactly one of model = \"file.fbx\" or primitive = \"plane\"|"
                             "\"box\"|\"sphere\"|\"column\"")
    model = t.file("model", MODEL_SUFFIXES)
    primitive = t.string("primitive", choices=tuple(PRIMITIVES))
    if model is not None and t.has("args"):
        raise t.fail("args", "only for primitive objects (a model file has its own geometry)")
    args = _read_primitive_args(t.table("args"), primitive) if primitive else {}
    default_name = primitive if primitive else model.stem
    return SceneObject(name=t.string("name", f"{default_name}[{index}]"), model=model, primitive=primitive,
                       primitive_args=args, transform=_read_transform(t.table("transform")),
                       material=_read_material(t.table("material"), model is not None),
                       casts_shadows=t.boolean("casts_shadows", True))


def primitive_parameters(primitive: str) -> dict[str, Any]:
    """The arguments a primitive takes (from its signature) and their defaults, `name` excluded."""
    signature = inspect.signature(PRIMITIVES[primitive])
    return {n: p.default for n, p in signature.parameters.items() if n != "name"}


def _read_primitive_args(t: _Table, primitive: str) -> dict[str, Any]:
    parameters = primitive_parameters(primitive)
    t.only(tuple(parameters))
    args: dict[str, Any] = {}
    for key, default in parameters.items():
        if not t.has(key):
            continue
        if isinstance(default, int):
            args[key] = t.integer(key, default, 1, MAX_PRIMITIVE_COUNT)
        elif isinstance(default, tuple):
            args[key] = t.vector(key, default, len(default), low=0.0, low_open=True, scalar_ok=True)
        else:
            can_be_zero = key == "flute_depth"
            args[key] = t.number(key, default, low=0.0, low_open=not can_be_zero)
    if primitive == "column":
        radius = args.get("radius", parameters["radius"])
        depth = args.get("flute_depth", parameters["flute_depth"])
        if depth >= radius:
            raise t.fail("flute_depth", f"must be less than the radius ({radius:g}), not {depth:g}")
    return args


def _read_transform(t: _Table) -> Transform:
    t.only(TRANSFORM_KEYS)
    d = Transform()
    scale = t.vector("scale", d.scale, 3, scalar_ok=True)
    for i, s in enumerate(scale):
        if s == 0.0:
            raise t.fail(f"scale[{i}]", "must not be 0 (the object would be flat)")
    return Transform(translation=t.vector("translation", d.translation, 3),
                     rotation_deg=t.vector("rotation_deg", d.rotation_deg, 3), scale=scale)


def _read_material(t: _Table, has_model: bool) -> Material:
    t.only(MATERIAL_KEYS)
    d = Material()
    maps = {key: _read_map(t, key, has_model) for key in MAP_KEYS}
    return Material(**maps,
                    albedo_color=t.color("albedo_color", d.albedo_color, high=1.0),
                    ambient_k=t.number("ambient_k", d.ambient_k, low=0.0),
                    diffuse_k=t.number("diffuse_k", d.diffuse_k, low=0.0),
                    displacement=t.number("displacement", d.displacement, low=-100.0, high=100.0),
                    tiling=t.vector("tiling", d.tiling, 2, low=0.0, low_open=True, scalar_ok=True),
                    specular_color=t.color("specular_color", d.specular_color, high=1.0),
                    shininess=t.number("shininess", d.shininess, low=0.0, high=10000.0),
                    opacity=t.number("opacity", d.opacity, low=0.0, high=1.0),
                    normal_scale=t.number("normal_scale", d.normal_scale, low=-100.0, high=100.0),
                    occlusion_strength=t.number("occlusion_strength", d.occlusion_strength, low=0.0, high=1.0),
                    emissive_color=t.color("emissive_color", d.emissive_color),
                    metallic=t.number("metallic", d.metallic, low=0.0, high=1.0),
                    roughness=t.number("roughness", d.roughness, low=0.0, high=1.0),
                    alpha_mode=t.string("alpha_mode", d.alpha_mode, choices=ALPHA_MODES),
                    alpha_cutoff=t.number("alpha_cutoff", d.alpha_cutoff, low=0.0, high=1.0),
                    double_sided=t.boolean("double_sided", d.double_sided),
                    shading=t.string("shading", d.shading, choices=SHADING_MODELS),
                    explicit=frozenset(t.data))


def _read_map(t: _Table, key: str, has_model: bool):
    """A texture file, or `embedded:NAME` for an image the object's model file holds (whether
    the model has it is checked when the model is loaded)."""
    written = t.data.get(key)
    if isinstance(written, str) and written.startswith(EMBEDDED_PREFIX):
        name = written[len(EMBEDDED_PREFIX):]
        if not has_model:
            raise t.fail(key, f"{written!r} names an image inside a model file, and this object has no model")
        if not name:
            raise t.fail(key, "embedded: needs the image's name, as `tessera inspect MODEL` lists it")
        return TextureRef(embedded=name, stated=written)
    return t.file(key, TEXTURE_SUFFIXES)


# --------------------------------------------------------------------------------------------
# Writing


class _Writer:
    """Scene -> TOML text. Every value is written, so a baked file documents its own settings."""

    def __init__(self, base: Path):
        self.base = base

    def scene(self, s: Scene) -> str:
        parts = [f'format = "{FORMAT}"\n' + (f'color_pipeline = "{s.color_pipeline}"\n'
                                              if s.color_pipeline != "stored" else ""), self._camera(s.camera),
                 self._table("ambient", [("color", s.ambient.color), ("intensity", s.ambient.intensity)])]
        if s.sun is not None:
            parts.append(self._table("sun", _fields(s.sun)))
        parts += [self._table("point_light", _fields(p), array=True) for p in s.point_lights]
        parts += [self._table("spot_light", _fields(p), array=True) for p in s.spot_lights]
        parts.append(self._table("shadows", _fields(s.shadows)))
        if s.font is not None:
            parts.append(self._table("font", [("atlas", s.font), ("metrics", s.font_metrics)]))
        parts += [self._object(o) for o in s.objects]
        return "\n".join(parts)

    def _camera(self, c: Camera) -> str:
        skip = ("position",) if c.mode == "orbit" else ORBIT_ONLY_KEYS
        return self._table("camera", [(k, v) for k, v in _fields(c) if k not in skip])

    def _object(self, o: SceneObject) -> str:
        head = [("name", o.name), ("model", o.model) if o.model else ("primitive", o.primitive),
                ("casts_shadows", o.casts_shadows)]
        text = self._table("object", head, array=True)
        if o.primitive_args:
            text += self._table("object.args", list(o.primitive_args.items()))
        text += self._table("object.transform", _fields(o.transform))
        material = [(k, v) for k, v in o.material.overrides(every_key=o.model is None).items() if v is not None]
        return text + self._table("object.material", material)

    def _table(self, name: str, items: list[tuple[str, Any]], array: bool = False) -> str:
        lines = [f"[[{name}]]" if array else f"[{name}]"]
        lines += [f"{key} = {self._value(value)}" for key, value in items if value is not None]
        return "\n".join(lines) + "\n"

    def _value(self, value: Any) -> str:
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, Path):
            return _toml_string(Path(os.path.relpath(value, self.base)).as_posix())
        if isinstance(value, TextureRef):  # an image inside the object's model file
            return _toml_string(value.shown if value.embedded else Path(os.path.relpath(value.path, self.base)).as_posix())
        if isinstance(value, str):
            return _toml_string(value)
        if isinstance(value, (tuple, list)):
            return "[" + ", ".join(self._value(v) for v in value) + "]"
        if isinstance(value, float):
            return repr(value) if math.isfinite(value) else ("nan" if value != value else ("inf" if value > 0 else "-inf"))
        return repr(value)


def _fields(obj: Any) -> list[tuple[str, Any]]:
    return list(vars(obj).items())


def _toml_string(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"')
    escaped = "".join(c if c.isprintable() else _toml_escape(c) for c in escaped)
    return f'"{escaped}"'


def _toml_escape(char: str) -> str:
    code = ord(char)
    return f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}"
