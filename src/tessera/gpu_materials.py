"""Materials on the GPU: their textures (each image uploaded once), samplers and uniforms.

A `GpuMaterial` is a `SurfaceMaterial` (tessera.scene.material) made drawable: a texture bound
for every map key (a 1x1 stand-in where the material has none, so every program binds the same
samplers), a sampler object where the file asks for other wrapping or filtering than the
textures' own (repeat, trilinear), and the uniforms of its factors, computed once.

Colour pipeline (README.md "Colours"): with the scene's `color_pipeline = "stored"` (the
thesis' look, the default scene) every map is sampled as stored. With "linear" (models opened
directly, or a scene that asks) the colour maps (`SRGB_MAPS`: base colour and emissive) are
uploaded as sRGB textures, so sampling decodes them to linear; the other maps hold data and are
always read raw. The image is then encoded for display by an sRGB framebuffer (renderer.py).

What the lit pass itself reads of a material: the base colour (texture x factor, its alpha x
opacity for the alpha modes), the normal map with its scale, k_a/k_d, the height map, each map's
UV set and transform. Techniques bind the rest per part (Technique.bind_object): specular its
map and k_s/n, pbr the metallic-roughness, occlusion and emissive maps and factors.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from functools import cached_property

import moderngl
from pyglm import glm

from tessera.errors import TesseraError
from tessera.gl.debug import label
from tessera.scene.material import DEFAULT_SAMPLER, MAP_KEYS, SRGB_MAPS, Sampler, SurfaceMaterial, TextureRef

# Texture units of the maps the core lit pass samples. The other maps of a material are bound
# by the techniques that read them, each on units it declares in its own module (specular: 8,
# pbr: 11-13); 3-7 hold the shadow maps (sun, spots, points), 9 and 10 parallax's height and
# slope maps (gpu_scene), 14 AO's result.
MAP_UNITS = {"albedo": 0, "height": 1, "normal": 2}
CORE_MAPS = tuple(MAP_UNITS)  # what the lit pass itself samples; techniques bind the rest
MAP_UNIFORMS = {"albedo": "u_albedo_map", "height": "u_height_map", "normal": "u_normal_map"}
# Material terms only a shading model's technique draws: on a material of another model (an OBJ
# or FBX material with Lambert/Phong values has an occlusion or emissive map), listed per model
# by render/view as carried but not shaded.
SHADING_MODEL_TERMS = ("occlusion", "emissive")

_WRAP = {"repeat": 0x2901, "clamp": 0x812F, "mirror": 0x8370}  # GL_REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT
_FILTER = {"nearest": moderngl.NEAREST, "linear": moderngl.LINEAR,
           "nearest_mipmap_nearest": moderngl.NEAREST_MIPMAP_NEAREST,
           "linear_mipmap_nearest": moderngl.LINEAR_MIPMAP_NEAREST,
           "nearest_mipmap_linear": moderngl.NEAREST_MIPMAP_LINEAR,
           "linear_mipmap_linear": moderngl.LINEAR_MIPMAP_LINEAR}
_WITHOUT_MIPS = {"nearest_mipmap_nearest": "nearest", "nearest_mipmap_linear": "nearest",
                 "linear_mipmap_nearest": "linear", "linear_mipmap_linear": "linear"}
# A minification filter reading one mip level instead of blending two (`--texture-filter bilinear`).
_ONE_LEVEL = {"nearest_mipmap_linear": "nearest_mipmap_nearest", "linear_mipmap_linear": "linear_mipmap_nearest"}

# How material maps are minified (RenderSettings.texture_filter): trilinear blends the two mip
# levels nearest the footprint, bilinear reads the nearer one -- half the texel fetches. auto:
# bilinear on software renderers, where every fetch is paid on the CPU (llvmpipe, 1280x720:
# lighting+shadows+normalmap ~0.83x, 40-48 dB PSNR against trilinear, benchmarks/README.md),
# trilinear on hardware, where the blend is free. Height maps keep their filter: displacement
# reads them per vertex, the parallax march through its own one-level sampler (gpu_scene).
TEXTURE_FILTERS = ("auto", "trilinear", "bilinear")


def chosen_texture_filter(setting: str, software: bool) -> str:
    """`trilinear` or `bilinear`: the setting, `auto` resolved for the device class."""
    if setting != "auto":
        return setting
    return "bilinear" if software else "trilinear"


def texture_filter_text(setting: str, software: bool) -> str:
    """What the HUD and `tessera render` print: `maps bilinear (auto: software renderer)`."""
    chosen = chosen_texture_filter(setting, software)
    return f"maps {chosen} (auto: {'software' if software else 'hardware'} renderer)" if setting == "auto" else f"maps {chosen}"


class DefaultTextures:
    """1x1 stand-ins so every material binds the same samplers: white albedo (and occlusion,
    emissive and metallic-roughness: the factors stand alone), height 0, flat normal."""

    def __init__(self, ctx):
        white = ctx.texture((1, 1), 4, bytes([255, 255, 255, 255]))
        self.by_key = {"albedo": white, "height": ctx.texture((1, 1), 1, bytes([0])),
                       "normal": ctx.texture((1, 1), 4, bytes([128, 128, 255, 255]))}
        for key in MAP_KEYS:
            self.by_key.setdefault(key, white)
        label(white, "default white")
        label(self.by_key["height"], "default height")
        label(self.by_key["normal"], "default normal")

    @property
    def albedo(self):
        return self.by_key["albedo"]

    @property
    def height(self):
        return self.by_key["height"]

    @property
    def normal(self):
        return self.by_key["normal"]

    def release(self) -> None:
        for texture in {id(t): t for t in self.by_key.values()}.values():
            texture.release()


def software_textures(glcontext) -> bool:
    """Whether to store textures the way a software rasterizer samples fastest: compressed
    blocks decoded once by the driver, no anisotropic filtering (llvmpipe: BC7/BC5 sampling
    ~30x and 16x anisotropy ~2.5x the cost of plain trilinear RGBA8; benchmarks/README.md).
    TESSERA_TEXTURES=compressed|decoded overrides the choice made from the renderer."""
    choice = os.environ.get("TESSERA_TEXTURES", "auto")
    if choice not in ("auto", "compressed", "decoded"):
        raise TesseraError("TESSERA_TEXTURES", f"{choice!r} is not one of auto, compressed, decoded")
    return glcontext.caps.software if choice == "auto" else choice == "decoded"


@dataclass
class CachedTexture:
    texture: moderngl.Texture
    mip_count: int


class TextureCache:
    """Loads each image once per scene, per colour space (several objects share the brick
    maps; a glTF may read one image as base colour, sRGB, and as metallic-roughness, raw).
    Files are keyed by path, embedded images by their content (SHA-1), so two materials or two
    models naming the same bytes share one texture."""

    def __init__(self, glcontext):
        self.glcontext = glcontext
        self.software = software_textures(glcontext)
        self._textures: dict = {}

    def get(self, path, srgb: bool = False) -> moderngl.Texture:
        """A texture file (the scene file's own maps)."""
        return self.get_ref(TextureRef(path=path), {}, srgb).texture

    def get_ref(self, ref: TextureRef, images: dict, srgb: bool) -> CachedTexture:
        if ref.embedded is not None and ref.embedded in images:
            key = ("embedded", hashlib.sha1(images[ref.embedded].data).hexdigest(), srgb)
        else:
            key = ("file", str(ref.path) if ref.path is not None else ref.shown, srgb)
        if key not in self._textures:
            self._textures[key] = self._upload(ref, images, srgb)
        return self._textures[key]

    def _upload(self, ref: TextureRef, images: dict, srgb: bool) -> CachedTexture:
        from tessera.assets.dds import DDSTexture
        from tessera.assets.maps import read_map
        from tessera.gl.textures import decompressed_copy, is_compressed, upload_dds, upload_image

        image = read_map(ref, images)
        if isinstance(image, DDSTexture):
            # sRGB only where the format has an sRGB twin: BC4/BC5/float data stays as it is.
            wants = srgb if image.pixel_format.srgb_twin is not None or image.pixel_format.srgb == srgb else None
            texture, levels = upload_dds(self.glcontext, image, srgb=wants), image.mip_count
        else:
            texture, levels = upload_image(self.glcontext, image, srgb=srgb), image.mip_count
        if self.software:
            if is_compressed(texture):
                decoded = decompressed_copy(self.glcontext, texture)
                if decoded is not texture:
                    texture.release()
                    texture = decoded
            texture.anisotropy = 1.0
        return CachedTexture(texture, levels)

    def set_mip_blend(self, blend: bool, keep: set) -> None:
        """Every mipmapped texture but those in `keep` (ids: the height maps) minified from two
        mip levels (`blend`) or from one. Our uploads are trilinear (gl/textures.py)."""
        minify = moderngl.LINEAR_MIPMAP_LINEAR if blend else moderngl.LINEAR_MIPMAP_NEAREST
        for cached in self._textures.values():
            if cached.mip_count > 1 and id(cached.texture) not in keep:
                cached.texture.filter = (minify, cached.texture.filter[1])

    def release(self) -> None:
        for cached in self._textures.values():
            cached.texture.release()
        self._textures.clear()


class SamplerCache:
    """One sampler object per distinct glTF sampler state (most files use one or none)."""

    def __init__(self, ctx, software: bool):
        self.ctx, self.software = ctx, software
        self._samplers: dict = {}

    @property
    def used(self) -> bool:
        return bool(self._samplers)

    def get(self, sampler: Sampler, mip_count: int) -> moderngl.Sampler | None:
        """None for the default state: the texture's own parameters already say it."""
        if sampler == DEFAULT_SAMPLER:
            return None
        minify = sampler.min_filter if mip_count > 1 else _WITHOUT_MIPS.get(sampler.min_filter, sampler.min_filter)
        key = (sampler.wrap_s, sampler.wrap_t, minify, sampler.mag_filter)
        if key not in self._samplers:
            self._samplers[key] = self._create(*key)
        return self._samplers[key]

    def set_mip_blend(self, blend: bool) -> None:
        """The files' samplers that blend two mip levels read one where `blend` is off (the file's
        own filter otherwise; glTF has no height maps, so no sampler here serves one)."""
        for (_, _, minify, magnify), sampler in self._samplers.items():
            used = minify if blend else _ONE_LEVEL.get(minify, minify)
            sampler.filter = (_FILTER[used], _FILTER[magnify])

    def _create(self, wrap_s: str, wrap_t: str, minify: str, magnify: str) -> moderngl.Sampler:
        from OpenGL import GL

        from tessera.gl.textures import MAX_ANISOTROPY

        sampler = self.ctx.sampler(filter=(_FILTER[minify], _FILTER[magnify]))
        anisotropic = not self.software and minify.endswith("mipmap_linear") and self.ctx.max_anisotropy > 1.0
        sampler.anisotropy = min(MAX_ANISOTROPY, self.ctx.max_anisotropy) if anisotropic else 1.0
        # moderngl's repeat_x/y know repeat and clamp only; mirrored repeat needs the GL call,
        # on the GL name moderngl keeps (5.x exposes no public `glo` for samplers).
        name = sampler._glo
        GL.glSamplerParameteri(name, GL.GL_TEXTURE_WRAP_S, _WRAP[wrap_s])
        GL.glSamplerParameteri(name, GL.GL_TEXTURE_WRAP_T, _WRAP[wrap_t])
        label(sampler, f"sampler {wrap_s}/{wrap_t} {minify}/{magnify}")
        return sampler

    def release(self) -> None:
        for sampler in self._samplers.values():
            sampler.release()
        self._samplers.clear()


@dataclass
class GpuMaterial:
    """A material ready to bind: a texture (and sampler or None) per map key, its uniforms."""

    surface: SurfaceMaterial
    textures: dict[str, moderngl.Texture]
    samplers: dict[str, moderngl.Sampler | None]
    has_map: dict[str, bool]
    uniforms: dict = field(default_factory=dict)

    @property
    def height(self) -> moderngl.Texture:
        return self.textures["height"]

    @property
    def displaced(self) -> bool:
        return self.has_map["height"] and self.surface.displacement != 0.0  # negative: pushed in

    def map_uv(self, key: str) -> tuple[int, glm.mat3]:
        """(UV set, UV transform with the scene's tiling) of one map: glTF allows a UV set and a
        KHR_texture_transform per map."""
        set_number, rows = self._map_rows(key)
        return set_number, uv_matrix(rows)

    def _map_rows(self, key: str):
        from tessera.scene.material import IDENTITY_UV, compose_uv

        ref = getattr(self.surface, key)
        tiling = ((self.surface.tiling[0], 0.0, 0.0), (0.0, self.surface.tiling[1], 0.0))
        inner = ref.transform.matrix() if ref is not None else IDENTITY_UV
        return (ref.texcoord if ref is not None else 0), compose_uv(tiling, inner)

    def map_uniforms(self, key: str, prefix: str) -> dict:
        """`{prefix}_uv` and `{prefix}_uv_other` for common/map_uv.glsl: how map `key` reaches its
        coordinates from the surface's (the base colour map's, which may have moved: parallax)."""
        ref = getattr(self.surface, key)
        base = self.surface.albedo
        base_set = base.texcoord if base is not None else 0
        if ref is None:
            return {f"{prefix}_uv": glm.mat3(1.0), f"{prefix}_uv_other": False}
        set_number, rows = self._map_rows(key)
        if set_number != base_set:
            return {f"{prefix}_uv": uv_matrix(rows), f"{prefix}_uv_other": True}
        return {f"{prefix}_uv": relative_uv(uv_matrix(rows), uv_matrix(self.surface.uv_transform())),
                f"{prefix}_uv_other": False}

    @cached_property
    def own_map_uvs(self) -> bool:
        """Whether any map it has reads coordinates other than the base colour map's (another UV
        set, or a transform of its own): map_uniforms is then not the identity for it."""
        identity = {"_uv": glm.mat3(1.0), "_uv_other": False}  # what a map without a reference gets
        return any(self.map_uniforms(key, "") != identity for key, mapped in self.has_map.items() if mapped)

    def bind(self, with_maps: bool) -> None:
        """Bind the maps the core lit pass reads: the height map always (displacement needs it
        in every pass), base colour and normal map when the pass shades (`with_maps`). The
        other maps are for the techniques that read them (Technique.bind_object, bind_map)."""
        for key in CORE_MAPS if with_maps else ("height",):
            self.bind_map(key, MAP_UNITS[key])

    def bind_map(self, key: str, unit: int) -> None:
        """Map `key` (or its stand-in) on `unit`, with its sampler object or none (draw_scene
        unbinds sampler objects after the pass)."""
        self.textures[key].use(unit)
        sampler = self.samplers[key]
        if sampler is not None:
            sampler.use(unit)
        else:
            self.textures[key].ctx.clear_samplers(unit, unit + 1)


def upload_material(surface: SurfaceMaterial, images: dict, textures: TextureCache, samplers: SamplerCache,
                    defaults: DefaultTextures, linear_pipeline: bool, source: str,
                    left_out: list[str] | None = None) -> GpuMaterial:
    """Every map of `surface` uploaded (or a stand-in); a map that does not load is one line
    naming `source` (the model or scene file), the material, the map and the image -- an
    error, or with `left_out` given, a line appended there and the map left out."""
    from tessera.assets.maps import map_error

    bound, chosen_samplers, has_map = {}, {}, {}
    for key in MAP_KEYS:
        ref = getattr(surface, key)
        has_map[key] = ref is not None
        if ref is None:
            bound[key], chosen_samplers[key] = defaults.by_key[key], None
            continue
        try:
            cached = textures.get_ref(ref, images, srgb=linear_pipeline and key in SRGB_MAPS)
        except TesseraError as error:
            failure = map_error(source, surface.name, key, ref, error)
            if left_out is None:
                raise failure from None
            left_out.append(f"{failure.one_line()} (left out)")
            has_map[key] = False
            bound[key], chosen_samplers[key] = defaults.by_key[key], None
            continue
        bound[key], chosen_samplers[key] = cached.texture, samplers.get(ref.sampler, cached.mip_count)
    # Height maps are sampled per vertex with an explicit mip (textureLod). Anisotropic
    # filtering has no meaning there, and llvmpipe applies it anyway with made-up
    # derivatives, so neighbouring patches read different heights and the seams crack.
    bound["height"].anisotropy = 1.0
    material = GpuMaterial(surface, bound, chosen_samplers, has_map)
    material.uniforms = material_uniforms(material)
    return material


def material_uniforms(material: GpuMaterial) -> dict:
    """The uniforms of the core lit pass: the UV map, base colour, k_a and k_d. A technique
    returns its own from `surface` in Technique.bind_object (specular: k_s and n)."""
    s = material.surface
    texcoord = s.albedo.texcoord if s.albedo is not None else 0
    uniforms = {
        "u_uv_transform": uv_matrix(s.uv_transform()),
        "u_uv_set": texcoord,
        "u_albedo_color": glm.vec3(*s.albedo_color),
        "u_opacity": s.opacity,
        "u_alpha_cutoff": s.alpha_cutoff,
        "u_ambient_k": s.ambient_k,
        "u_diffuse_k": s.diffuse_k,
        "u_normal_scale": s.normal_scale,
    }
    uniforms.update(material.map_uniforms("normal", "u_normal"))
    for key, name in MAP_UNIFORMS.items():
        uniforms[name] = MAP_UNITS[key]
    return uniforms


def relative_uv(target: glm.mat3, base: glm.mat3) -> glm.mat3:
    """target o base^-1: from the base map's coordinates to the target map's (same UV set). The
    identity for equal transforms; a singular base (scale 0: one texel everywhere) keeps the
    base's coordinates."""
    if target == base:
        return glm.mat3(1.0)
    if abs(glm.determinant(base)) < 1e-12:
        return glm.mat3(1.0)
    return target * glm.inverse(base)


def uv_matrix(rows) -> glm.mat3:
    """A 2x3 affine UV map (rows) as the mat3 a shader multiplies vec3(uv, 1) with."""
    (a, b, c), (d, e, f) = rows
    return glm.mat3(a, d, 0.0, b, e, 0.0, c, f, 1.0)  # glm takes columns
