"""Surface materials as plain data (no GL): what a model file says, and what gets drawn.

One vocabulary for every format. Its names are the scene file's material keys
(docs/scene-format.md), so a scene file's `[object.material]` overrides a model's material
key by key (`resolve_material`); its content is glTF 2.0's metallic-roughness material plus
what tessera's own shading reads (the thesis' k_a / k_d, Blinn-Phong specular, a height map
for displacement). FBX and OBJ materials are translated into it by their loaders:

| key                 | glTF                                  | FBX (ufbx)                     | OBJ .mtl        |
|---------------------|---------------------------------------|--------------------------------|-----------------|
| albedo, albedo_color, opacity | baseColorTexture / Factor (rgb, a) | diffuse / base colour, opacity | map_Kd, Kd, d/Tr |
| normal, normal_scale | normalTexture (+ scale)              | normal map (bump: as height)   | norm, map_Bump, bump (-bm) |
| occlusion, occlusion_strength | occlusionTexture (+ strength) | ambient occlusion map         | -               |
| emissive, emissive_color | emissiveTexture, emissiveFactor x KHR_materials_emissive_strength | emission | map_Ke, Ke |
| metallic, roughness, metallic_roughness | the factors and metallicRoughnessTexture (B, G) | PBR metalness / roughness | Pm, Pr |
| specular_color, shininess, specular_map | - (KHR_materials_specular is listed unsupported) | specular colour x factor, shininess, specular map | Ks, Ns, map_Ks |
| alpha_mode, alpha_cutoff, double_sided | alphaMode, alphaCutoff, doubleSided | - | - |
| shading              | metallic_roughness (always)           | metallic_roughness with a PBR shading model, else classic | metallic_roughness with Pr or Pm, else classic |
| height               | -                                     | displacement map               | disp            |

Every texture is a `TextureRef`: where the image is (a file, or an image the model file
holds), which UV set it reads, its KHR_texture_transform and its sampler. Colour factors are
linear, as glTF defines them. Whether colour *textures* are decoded from sRGB depends on the
scene's colour pipeline (`Scene.color_pipeline`), not on the material: `SRGB_MAPS` names the
maps that hold colour.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np


def linear_from_srgb(values) -> np.ndarray:
    """sRGB-encoded values in [0, 1] (a number, a colour, an array of colours) as linear light,
    the sRGB transfer function's inverse (IEC 61966-2-1), per value; the same shape back."""
    encoded = np.asarray(values, dtype=np.float64)
    return np.where(encoded <= 0.04045, encoded / 12.92, ((np.maximum(encoded, 0.04045) + 0.055) / 1.055) ** 2.4)


ALPHA_MODES = ("opaque", "mask", "blend")
# The reflection model a material describes: "classic" (the thesis' Lambert diffuse, with
# Blinn-Phong specular from specular_color/shininess: scene primitives, OBJ and FBX materials
# without PBR values) or "metallic_roughness" (glTF 2.0's material; FBX PBR shading models, OBJ
# with Pr/Pm), which the `pbr` technique shades while it is on (passes/pbr.py).
SHADING_MODELS = ("classic", "metallic_roughness")
WRAP_MODES = ("repeat", "clamp", "mirror")
MIN_FILTERS = ("nearest", "linear", "nearest_mipmap_nearest", "linear_mipmap_nearest",
               "nearest_mipmap_linear", "linear_mipmap_linear")
MAG_FILTERS = ("nearest", "linear")
MAP_KEYS = ("albedo", "normal", "height", "occlusion", "emissive", "metallic_roughness", "specular_map")
# Maps holding colour: sRGB-encoded by convention (glTF: base colour and emissive), decoded
# when the scene's colour pipeline is linear. Every other map holds data and is read raw.
SRGB_MAPS = ("albedo", "emissive")


@dataclass(frozen=True)
class Sampler:
    """How a texture is sampled (glTF samplers; other formats use the default)."""

    wrap_s: str = "repeat"
    wrap_t: str = "repeat"
    min_filter: str = "linear_mipmap_linear"
    mag_filter: str = "linear"


DEFAULT_SAMPLER = Sampler()


@dataclass(frozen=True)
class UvTransform:
    """KHR_texture_transform, as the file states it: uv' = T(offset) R(rotation) S(scale) uv in
    glTF's UV space (origin top-left, v down). `matrix()` gives the same map in tessera's
    UV convention (origin bottom-left, v up: u_ours = u, v_ours = 1 - v)."""

    offset: tuple[float, float] = (0.0, 0.0)
    rotation: float = 0.0  # radians
    scale: tuple[float, float] = (1.0, 1.0)

    def gltf_matrix(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The two rows of the 2x3 affine map in glTF's UV space: u' = c*sx*u + s*sy*v + ox,
        v' = -s*sx*u + c*sy*v + oy (c, s: cosine and sine of the rotation).

        The sign of the rotation is the one Khronos' TextureTransformTest sample checks (its
        arrow reaches the green marker only so): a positive rotation turns the image clockwise
        as it is seen, which is counter-clockwise in the v-down UV space."""
        c, s = math.cos(self.rotation), math.sin(self.rotation)
        (sx, sy), (ox, oy) = self.scale, self.offset
        return ((c * sx, s * sy, ox), (-s * sx, c * sy, oy))

    def matrix(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """The 2x3 affine map in tessera's UV space: flip v, apply, flip back."""
        (a, b, c), (d, e, f) = self.gltf_matrix()
        # ours -> gltf: (u, 1 - v); gltf -> ours: (u', 1 - v').
        return ((a, -b, b + c), (-d, e, 1.0 - e - f))

    @property
    def is_identity(self) -> bool:
        return self == UvTransform()


def compose_uv(outer, inner) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """outer(inner(uv)) for two 2x3 affine UV maps given as rows."""
    (a, b, c), (d, e, f) = outer
    (g, h, i), (j, k, l) = inner
    return ((a * g + b * j, a * h + b * k, a * i + b * l + c),
            (d * g + e * j, d * h + e * k, d * i + e * l + f))


IDENTITY_UV = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


@dataclass(frozen=True)
class TextureRef:
    """One image a material samples.

    Exactly one of `path` (an image file, resolved against the model or scene file) and
    `embedded` (the name of an image the model file holds, `Mesh.images`) is set. `stated` is
    what the file wrote, for messages (`.\\\\wood.jpg`, `embedded:image0`)."""

    path: Path | None = None
    embedded: str | None = None
    stated: str = ""
    texcoord: int = 0
    transform: UvTransform = UvTransform()
    sampler: Sampler = DEFAULT_SAMPLER

    def __post_init__(self):
        assert (self.path is None) != (self.embedded is None), "a texture is a file or an embedded image"

    @property
    def shown(self) -> str:
        if self.embedded is not None:
            return f"embedded:{self.embedded}"
        return self.stated or str(self.path)


@dataclass
class SurfaceMaterial:
    """A material as drawn. Field names are the scene file's material keys (see the module
    docstring for where each comes from in glTF, FBX and OBJ); defaults are glTF's, except
    the thesis' own terms (k_a, k_d, no specular) which no model format sets."""

    name: str = "default"
    albedo: TextureRef | None = None  # base colour texture
    albedo_color: tuple[float, float, float] = (1.0, 1.0, 1.0)  # base colour factor (linear)
    opacity: float = 1.0  # base colour factor's alpha
    normal: TextureRef | None = None
    normal_scale: float = 1.0
    height: TextureRef | None = None
    displacement: float = 0.0
    occlusion: TextureRef | None = None
    occlusion_strength: float = 1.0
    emissive: TextureRef | None = None
    emissive_color: tuple[float, float, float] = (0.0, 0.0, 0.0)  # factor x emissive strength
    metallic: float = 1.0
    roughness: float = 1.0
    metallic_roughness: TextureRef | None = None  # glTF: roughness in G, metalness in B
    specular_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 32.0
    specular_map: TextureRef | None = None
    alpha_mode: str = "opaque"
    alpha_cutoff: float = 0.5
    double_sided: bool = False
    shading: str = "classic"  # SHADING_MODELS: which reflection model the values describe
    ambient_k: float = 1.0
    diffuse_k: float = 1.0
    tiling: tuple[float, float] = (1.0, 1.0)
    # What the file asks for that tessera does not read (extensions, texture formats,
    # properties), by name: listed once by render/view and inspect, never dropped silently.
    unsupported: tuple[str, ...] = ()

    def maps(self) -> dict[str, TextureRef]:
        """The textures this material samples, by key."""
        return {key: getattr(self, key) for key in MAP_KEYS if getattr(self, key) is not None}

    def uv_transform(self):
        """The one UV map tessera's existing shading applies to every texture of the material:
        the base colour texture's KHR_texture_transform (the normal and specular maps share it
        in every file we know), then the scene's `tiling`."""
        inner = self.albedo.transform.matrix() if self.albedo is not None else IDENTITY_UV
        tiling = ((self.tiling[0], 0.0, 0.0), (0.0, self.tiling[1], 0.0))
        return compose_uv(tiling, inner)


MATERIAL_KEYS = tuple(f.name for f in fields(SurfaceMaterial) if f.name not in ("name", "unsupported"))


def texture_from_path(path: Path | None) -> TextureRef | None:
    return None if path is None else TextureRef(path=Path(path), stated=Path(path).name)


def resolve_material(model_material: SurfaceMaterial | None, overrides: dict) -> SurfaceMaterial:
    """The material drawn: the model's (or the defaults, for a primitive) with every key the
    scene file set replaced. `overrides` maps scene keys to values, a map to a path or a
    TextureRef (an `embedded:` name becomes a TextureRef already)."""
    base = model_material if model_material is not None else SurfaceMaterial()
    changes = {}
    for key, value in overrides.items():
        assert key in MATERIAL_KEYS, key
        if key in MAP_KEYS and value is not None and not isinstance(value, TextureRef):
            value = texture_from_path(value)
        changes[key] = value
    return replace(base, **changes)


@dataclass(frozen=True)
class EmbeddedImage:
    """Image bytes a model file carries (glTF bufferView or data: uri, FBX embedded content)."""

    name: str
    data: bytes = field(repr=False)
    mime: str | None = None  # as the file states it, if it does
