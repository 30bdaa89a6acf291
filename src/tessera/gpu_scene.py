"""The scene on the GPU: one vertex/index buffer pair per object, its textures, its matrices,
and `draw_scene`, the one draw loop every pass shares.

Vertex arrays tie a buffer layout to one GL program, so each object caches them by program and
by the program's hot-reload generation.
"""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass, field

from pyglm import glm
import moderngl
import numpy as np

from tessera.errors import TesseraError
from tessera.gl.debug import label
from tessera.gl.uniforms import set_uniforms
from tessera.passes.parallax import SlopeMaps
from tessera.scene.mesh import VERTEX_ATTRIBUTES, VERTEX_FORMAT, Mesh
from tessera.scene.scene import Material, Scene, SceneObject

ALBEDO_UNIT, HEIGHT_UNIT, NORMAL_UNIT = 0, 1, 2
# 3-7 hold the sun's, spots' and point lights' shadow maps, 8 a technique's material map
PARALLAX_HEIGHT_UNIT = 9  # the height map once more, through GpuScene.parallax_sampler
PARALLAX_SLOPE_UNIT = 10  # its slope map (tessera.passes.parallax)


@dataclass
class GpuObject:
    name: str
    mesh: Mesh
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    model: glm.mat4
    normal_matrix: glm.mat3
    material: Material
    albedo: moderngl.Texture
    height: moderngl.Texture
    normal: moderngl.Texture
    has_height_map: bool
    casts_shadows: bool
    bounds: tuple[glm.vec3, glm.vec3]
    height_texels_per_unit: float = 1.0
    vaos: dict = field(default_factory=dict)

    @property
    def index_count(self) -> int:
        return self.mesh.triangle_count * 3

    @property
    def displaced(self) -> bool:
        return self.has_height_map and self.material.displacement != 0.0  # negative: pushed in

    def vertex_array(self, shader) -> moderngl.VertexArray:
        key = (id(shader), shader.generation)
        vao = self.vaos.get(key)
        if vao is None:
            for stale in [k for k in self.vaos if k[0] == id(shader)]:
                self.vaos.pop(stale).release()
            vao = shader.program.ctx.vertex_array(shader.program, [(self.vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)],
                                                  self.ibo, index_element_size=4, skip_errors=True)
            self.vaos[key] = vao
        return vao

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        self.vbo.release()
        self.ibo.release()


def texels_per_unit(mesh: Mesh, model: glm.mat4, tiling: tuple[float, float], texture_width: int) -> float:
    """Mean height-map texels per world unit over the mesh: sqrt(UV area / world area) x size."""
    tri = mesh.indices.reshape(-1, 3)
    if len(tri) == 0:
        return 1.0
    m = np.array(model.to_list(), dtype=np.float64).T  # glm is column-major
    world = mesh.positions.astype(np.float64) @ m[:3, :3].T + m[:3, 3]
    uv = mesh.uvs.astype(np.float64) * np.asarray(tiling, dtype=np.float64)
    world_area = 0.5 * np.linalg.norm(np.cross(world[tri[:, 1]] - world[tri[:, 0]], world[tri[:, 2]] - world[tri[:, 0]]), axis=1).sum()
    e1, e2 = uv[tri[:, 1]] - uv[tri[:, 0]], uv[tri[:, 2]] - uv[tri[:, 0]]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    if world_area <= 0.0 or uv_area <= 0.0:
        return 1.0
    return float(texture_width * np.sqrt(uv_area / world_area))


def world_bounds(mesh: Mesh, model: glm.mat4, margin: float) -> tuple[glm.vec3, glm.vec3]:
    lo, hi = mesh.bounds()
    corners = [glm.vec3(model * glm.vec4(x, y, z, 1.0)) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    margin = abs(margin)  # a negative displacement pushes the surface in by as much
    low = glm.vec3(min(c.x for c in corners), min(c.y for c in corners), min(c.z for c in corners)) - margin
    high = glm.vec3(max(c.x for c in corners), max(c.y for c in corners), max(c.z for c in corners)) + margin
    return low, high


class DefaultTextures:
    """1x1 stand-ins so every material binds the same samplers: white albedo, height 0, flat normal."""

    def __init__(self, ctx):
        self.albedo = ctx.texture((1, 1), 4, bytes([255, 255, 255, 255]))
        self.height = ctx.texture((1, 1), 1, bytes([0]))
        self.normal = ctx.texture((1, 1), 4, bytes([128, 128, 255, 255]))
        for name, tex in (("default albedo", self.albedo), ("default height", self.height), ("default normal", self.normal)):
            label(tex, name)

    def release(self) -> None:
        for tex in (self.albedo, self.height, self.normal):
            tex.release()


def software_textures(glcontext) -> bool:
    """Whether to store textures the way a software rasterizer samples fastest: compressed
    blocks decoded once by the driver, no anisotropic filtering (llvmpipe: BC7/BC5 sampling
    ~30x and 16x anisotropy ~2.5x the cost of plain trilinear RGBA8; benchmarks/README.md).
    TESSERA_TEXTURES=compressed|decoded overrides the choice made from the renderer."""
    choice = os.environ.get("TESSERA_TEXTURES", "auto")
    if choice not in ("auto", "compressed", "decoded"):
        raise TesseraError("TESSERA_TEXTURES", f"{choice!r} is not one of auto, compressed, decoded")
    return glcontext.caps.software if choice == "auto" else choice == "decoded"


class TextureCache:
    """Loads each texture file once per scene (several objects share the brick maps).

    Every map is sampled as stored (no sRGB decode): like the thesis, tessera lights in the
    values the files hold and writes the result without gamma, so an unlit texture shows as
    authored and the analytic tests can predict pixel values. Normal and height maps must be
    read raw in any case.
    """

    def __init__(self, glcontext):
        self.glcontext = glcontext
        self.software = software_textures(glcontext)
        self._textures: dict = {}

    def get(self, path) -> moderngl.Texture:
        key = str(path)
        if key not in self._textures:
            from tessera.gl.textures import decompressed_copy, is_compressed, load_texture

            texture = load_texture(self.glcontext, path, srgb=False)
            if self.software:
                if is_compressed(texture):
                    decoded = decompressed_copy(self.glcontext, texture)
                    if decoded is not texture:
                        texture.release()
                        texture = decoded
                texture.anisotropy = 1.0
            self._textures[key] = texture
        return self._textures[key]

    def release(self) -> None:
        for tex in self._textures.values():
            tex.release()
        self._textures.clear()


def object_mesh(obj: SceneObject, models: dict | None = None) -> Mesh:
    """The object's mesh; `models` caches loaded files (four columns share one FBX). Meshes
    are never modified after loading, so sharing one is safe."""
    if obj.model is not None:
        from tessera.assets.models import load_model

        if models is None:
            return load_model(obj.model)
        key = str(obj.model)
        if key not in models:
            models[key] = load_model(obj.model)
        return models[key]
    from tessera.scene.primitives import PRIMITIVES

    return PRIMITIVES[obj.primitive](**obj.primitive_args)


class GpuScene:
    """`mesh_subdivision` splits displaced objects' triangles 4^n-fold before upload: the
    quality benchmark's ground truth, where tessellation at the maximum level alone cannot get
    finer than a pixel."""

    _revisions = itertools.count(1)

    def __init__(self, glcontext, scene: Scene, mesh_subdivision: int = 0):
        self.scene = scene
        self.revision = next(GpuScene._revisions)  # names these uploads in cache keys (shadow maps)
        self.mesh_subdivision = mesh_subdivision
        ctx = glcontext.ctx
        self.defaults = DefaultTextures(ctx)
        self.textures = TextureCache(glcontext)
        self._models: dict = {}
        self.objects = [self._upload(ctx, obj) for obj in scene.objects]
        # Parallax marches read the height map at each pixel's own level: nearest-mip filtering
        # (one level per lookup) is cheaper on llvmpipe and costs a search nothing
        # (benchmarks/README.md, levers).
        self.parallax_sampler = ctx.sampler(filter=(moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR), anisotropy=1.0)
        label(self.parallax_sampler, "parallax height sampler")
        self.slope_maps = SlopeMaps(ctx)

    def _upload(self, ctx, obj: SceneObject) -> GpuObject:
        mesh = object_mesh(obj, self._models)
        if self.mesh_subdivision and obj.material.height is not None and obj.material.displacement != 0.0:
            from tessera.scene.mesh_ops import subdivide

            mesh = subdivide(mesh, self.mesh_subdivision)
        vbo = ctx.buffer(mesh.interleaved().tobytes())
        ibo = ctx.buffer(np.ascontiguousarray(mesh.indices, dtype=np.uint32).tobytes())
        label(vbo, f"{obj.name} vertices")
        label(ibo, f"{obj.name} indices")
        model = obj.transform.matrix()
        material = obj.material
        height = self.textures.get(material.height) if material.height else self.defaults.height
        # Height maps are sampled per vertex with an explicit mip (textureLod). Anisotropic
        # filtering has no meaning there, and llvmpipe applies it anyway with made-up
        # derivatives, so neighbouring patches read different heights and the seams crack.
        height.anisotropy = 1.0
        return GpuObject(
            name=obj.name, mesh=mesh, vbo=vbo, ibo=ibo, model=model,
            normal_matrix=glm.transpose(glm.inverse(glm.mat3(model))), material=material,
            albedo=self.textures.get(material.albedo) if material.albedo else self.defaults.albedo,
            height=height,
            normal=self.textures.get(material.normal) if material.normal else self.defaults.normal,
            has_height_map=material.height is not None, casts_shadows=obj.casts_shadows,
            bounds=world_bounds(mesh, model, material.displacement if material.height else 0.0),
            height_texels_per_unit=texels_per_unit(mesh, model, material.tiling, height.size[0]),
        )

    def material_map(self, path) -> moderngl.Texture:
        """A material's optional map (loaded once per file), or white where it has none."""
        return self.textures.get(path) if path else self.defaults.albedo

    def bounds(self) -> tuple[glm.vec3, glm.vec3]:
        if not self.objects:
            return glm.vec3(-1), glm.vec3(1)
        lows = [o.bounds[0] for o in self.objects]
        highs = [o.bounds[1] for o in self.objects]
        return (glm.vec3(min(v.x for v in lows), min(v.y for v in lows), min(v.z for v in lows)),
                glm.vec3(max(v.x for v in highs), max(v.y for v in highs), max(v.z for v in highs)))

    def release(self) -> None:
        for obj in self.objects:
            obj.release()
        self.parallax_sampler.release()
        self.slope_maps.release()
        self.textures.release()
        self.defaults.release()


@dataclass
class DrawPass:
    """How one pass draws the scene: its programs, its uniforms, which objects, how chunked."""

    name: str
    plain: object  # ShaderProgram for meshes drawn as triangles
    tessellated: object | None  # ShaderProgram for displaced objects (None: displacement off)
    uniforms: dict
    patches: bool = True  # displaced objects drawn as patches (tessellated), or as triangles (parallax)
    patches_per_draw: int | None = None
    shadow_casters_only: bool = False
    bind_materials: bool = True
    displacement_scale: float = 1.0
    # Per object, after its own uniforms: what techniques bind for it (Technique.bind_object:
    # their material maps and values); each returns uniforms.
    object_binders: tuple = ()


def draw_scene(gpu_scene: GpuScene, draw: DrawPass) -> None:
    """Draw every object with the pass' programs. State (depth, culling, targets) is the pass'."""
    prepared: set[int] = set()
    parallax = draw.tessellated is not None and not draw.patches
    if parallax:
        gpu_scene.parallax_sampler.use(PARALLAX_HEIGHT_UNIT)
    for obj in gpu_scene.objects:
        if draw.shadow_casters_only and not obj.casts_shadows:
            continue
        displaced = draw.tessellated is not None and obj.displaced
        shader = draw.tessellated if displaced else draw.plain
        program = shader.program
        if id(program) not in prepared:
            set_uniforms(program, draw.uniforms)
            prepared.add(id(program))
        displacement = obj.material.displacement * draw.displacement_scale if displaced else 0.0
        set_uniforms(program, object_uniforms(obj, displacement))
        bind_textures(obj, draw.bind_materials or displaced)
        for bind in draw.object_binders:
            set_uniforms(program, bind(obj))
        if displaced and parallax:
            slope_map, mean_height = gpu_scene.slope_maps.get(obj.height)
            obj.height.use(PARALLAX_HEIGHT_UNIT)
            slope_map.use(PARALLAX_SLOPE_UNIT)
            set_uniforms(program, parallax_shell_uniforms(mean_height, displacement))
        vao = obj.vertex_array(shader)
        if displaced and draw.patches:
            draw_patches(vao, obj.index_count, draw.patches_per_draw)
        else:
            vao.render(moderngl.TRIANGLES, vertices=obj.index_count)


def parallax_shell_uniforms(mean_height: float, displacement: float) -> dict:
    """Where the parallax shell lies: in world units along the normal (the vertex shaders), and
    as a height in the slab measured from its bottom (the march: with a negative displacement
    height 1 is the lowest point, so the march reads 1 - height)."""
    return {"u_parallax_shell_offset": displacement * mean_height,
            "u_parallax_shell": mean_height if displacement >= 0.0 else 1.0 - mean_height}


def object_uniforms(obj: GpuObject, displacement: float) -> dict:
    material = obj.material
    return {
        "u_model": obj.model,
        "u_normal_matrix": obj.normal_matrix,
        "u_tiling": glm.vec2(*material.tiling),
        "u_albedo_color": glm.vec3(*material.albedo_color),
        "u_ambient_k": material.ambient_k,
        "u_diffuse_k": material.diffuse_k,
        "u_displacement": displacement,
        "u_cull_margin": abs(displacement),
        "u_max_displacement": abs(displacement),
        "u_height_texels_per_unit": obj.height_texels_per_unit,
        "u_albedo_map": ALBEDO_UNIT,
        "u_height_map": HEIGHT_UNIT,
        "u_normal_map": NORMAL_UNIT,
        "u_parallax_height": PARALLAX_HEIGHT_UNIT,
        "u_parallax_slope": PARALLAX_SLOPE_UNIT,
    }


def bind_textures(obj: GpuObject, materials: bool) -> None:
    obj.height.use(HEIGHT_UNIT)
    if materials:
        obj.albedo.use(ALBEDO_UNIT)
        obj.normal.use(NORMAL_UNIT)


def draw_patches(vao: moderngl.VertexArray, index_count: int, patches_per_draw: int | None) -> None:
    """Triangle patches, split into chunks of whole patches where the renderer needs it."""
    if patches_per_draw is None:
        vao.render(moderngl.PATCHES, vertices=index_count)
        return
    step = patches_per_draw * 3
    for first in range(0, index_count, step):
        vao.render(moderngl.PATCHES, vertices=min(step, index_count - first), first=first)
