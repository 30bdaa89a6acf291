"""The scene on the GPU: one vertex/index buffer pair per object, its materials (one per
sub-mesh, tessera.gpu_materials), its matrices, and `draw_scene`, the one draw loop every pass
shares.

An object is drawn part by part: each `GpuPart` is a run of the index buffer with one material
(a model's sub-mesh; a primitive has one part). A model's own materials are drawn, each with
the keys the scene file set for the object laid over it (`resolve_material`).

Vertex arrays tie a buffer layout to one GL program, so each object caches them by program and
by the program's hot-reload generation.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

from pyglm import glm
import moderngl
import numpy as np

from tessera.gl.debug import label
from tessera.gl.uniforms import set_uniforms
from tessera.gpu_materials import (MAP_UNITS, UNSHADED, DefaultTextures, GpuMaterial, SamplerCache, TextureCache,
                                   upload_material)
from tessera.passes.parallax import SlopeMaps
from tessera.scene.material import SurfaceMaterial, resolve_material
from tessera.scene.mesh import (EXTRA_VERTEX_ATTRIBUTES, EXTRA_VERTEX_FORMAT, VERTEX_ATTRIBUTES, VERTEX_FORMAT,
                                Mesh)
from tessera.scene.scene import Scene, SceneObject

ALBEDO_UNIT, HEIGHT_UNIT, NORMAL_UNIT = MAP_UNITS["albedo"], MAP_UNITS["height"], MAP_UNITS["normal"]
# 3-7 hold the sun's, spots' and point lights' shadow maps, 8 and 11-13 techniques' material maps
PARALLAX_HEIGHT_UNIT = 9  # the height map once more, through GpuScene.parallax_sampler
PARALLAX_SLOPE_UNIT = 10  # its slope map (tessera.passes.parallax)

@dataclass
class GpuPart:
    """Triangles `first .. first + count` of an object's index buffer, with one material."""

    first: int
    count: int
    material: GpuMaterial
    height_texels_per_unit: float = 1.0

    @property
    def displaced(self) -> bool:
        return self.material.displaced


@dataclass
class GpuObject:
    name: str
    mesh: Mesh
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    model: glm.mat4
    normal_matrix: glm.mat3
    parts: list[GpuPart]
    casts_shadows: bool
    bounds: tuple[glm.vec3, glm.vec3]
    extra_vbo: moderngl.Buffer | None = None  # uv1 + vertex colour, for meshes that have them
    vaos: dict = field(default_factory=dict)

    @property
    def index_count(self) -> int:
        return self.mesh.triangle_count * 3

    @property
    def displaced(self) -> bool:
        return any(part.displaced for part in self.parts)

    @property
    def has_vertex_colors(self) -> bool:
        return self.mesh.colors is not None

    def vertex_array(self, shader) -> moderngl.VertexArray:
        key = (id(shader), shader.generation)
        vao = self.vaos.get(key)
        if vao is None:
            for stale in [k for k in self.vaos if k[0] == id(shader)]:
                self.vaos.pop(stale).release()
            content = [(self.vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)]
            if self.extra_vbo is not None:
                content.append((self.extra_vbo, EXTRA_VERTEX_FORMAT, *EXTRA_VERTEX_ATTRIBUTES))
            vao = shader.program.ctx.vertex_array(shader.program, content, self.ibo, index_element_size=4,
                                                  skip_errors=True)
            self.vaos[key] = vao
        return vao

    def release(self) -> None:
        for vao in self.vaos.values():
            vao.release()
        self.vaos.clear()
        self.vbo.release()
        self.ibo.release()
        if self.extra_vbo is not None:
            self.extra_vbo.release()


def texels_per_unit(mesh: Mesh, model: glm.mat4, tiling: tuple[float, float], texture_width: int,
                    first: int = 0, count: int | None = None) -> float:
    """Mean height-map texels per world unit over the mesh (or the triangles of indices
    first .. first + count): sqrt(UV area / world area) x size."""
    end = len(mesh.indices) if count is None else first + count
    tri = mesh.indices[first:end].reshape(-1, 3)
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


def object_mesh(obj: SceneObject, models: dict | None = None) -> Mesh:
    """The object's mesh; `models` caches loaded files (four columns share one FBX). Meshes
    are never modified after loading, so sharing one is safe."""
    if obj.mesh is not None:
        return obj.mesh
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
    finer than a pixel.

    `notes` lists, once each, what the scene's models ask for that tessera does not draw (an
    extension, a primitive mode, a material term no current technique shades)."""

    _revisions = itertools.count(1)

    def __init__(self, glcontext, scene: Scene, mesh_subdivision: int = 0):
        self.scene = scene
        self.revision = next(GpuScene._revisions)  # names these uploads in cache keys (shadow maps)
        self.mesh_subdivision = mesh_subdivision
        ctx = glcontext.ctx
        self.defaults = DefaultTextures(ctx)
        self.textures = TextureCache(glcontext)
        self.samplers = SamplerCache(ctx, self.textures.software)
        self._models: dict = {}
        self.notes: list[str] = list(scene.notes)
        try:
            self.objects = [self._upload(ctx, obj) for obj in scene.objects]
        except Exception:
            self.release_textures()
            raise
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
        extra = mesh.extra_attributes()
        extra_vbo = ctx.buffer(extra.tobytes()) if extra is not None else None
        label(vbo, f"{obj.name} vertices")
        label(ibo, f"{obj.name} indices")
        model = obj.transform.matrix()
        materials = self._materials(obj, mesh)
        parts = []
        for sub in mesh.submeshes:
            material = materials[sub.material] if sub.material < len(materials) else materials[0]
            density = texels_per_unit(mesh, model, material.surface.tiling, material.height.size[0], sub.first, sub.count)
            parts.append(GpuPart(sub.first, sub.count, material, density))
        margin = max((abs(p.material.surface.displacement) for p in parts if p.material.has_map["height"]), default=0.0)
        self._note_unshaded(obj, mesh, [m.surface for m in materials])
        return GpuObject(name=obj.name, mesh=mesh, vbo=vbo, ibo=ibo, model=model,
                         normal_matrix=glm.transpose(glm.inverse(glm.mat3(model))), parts=parts,
                         casts_shadows=obj.casts_shadows, bounds=world_bounds(mesh, model, margin), extra_vbo=extra_vbo)

    def _materials(self, obj: SceneObject, mesh: Mesh) -> list[GpuMaterial]:
        """The object's materials as drawn: a primitive's from the scene file alone; a model's
        own, each with the keys the scene file set laid over it."""
        if obj.model is None:
            surfaces = [resolve_material(None, obj.material.overrides(every_key=True))]
            surfaces[0].name = obj.name
        else:
            overrides = obj.material.overrides()
            surfaces = [resolve_material(m, overrides) for m in (mesh.materials or [SurfaceMaterial()])]
        source = str(obj.model) if obj.model is not None else (str(self.scene.path) if self.scene.path else obj.name)
        linear = self.scene.color_pipeline == "linear"
        left_out = self.notes if self.scene.ignore_missing_textures and obj.model is not None else None
        return [upload_material(s, mesh.images, self.textures, self.samplers, self.defaults, linear, source, left_out)
                for s in surfaces]

    def _note_unshaded(self, obj: SceneObject, mesh: Mesh, surfaces: list[SurfaceMaterial]) -> None:
        """List what the object's file asks for and tessera does not draw, once per scene."""
        where = obj.model.name if obj.model is not None else obj.name
        lines = [f"{where}: {what} (not drawn)" for what in mesh.unsupported]
        by_feature: dict[str, list[str]] = {}
        for surface in surfaces:
            for what in surface.unsupported:
                by_feature.setdefault(what, []).append(surface.name)
        for what, names in by_feature.items():
            shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
            lines.append(f"{where}: {what} (not drawn; material{'s' if len(names) > 1 else ''} {shown})")
        carried = _unshaded_terms(surfaces, mesh)
        if carried:
            lines.append(f"{where}: {', '.join(carried)}: uploaded, not shaded by the current techniques")
        for line in lines:
            if line not in self.notes:
                self.notes.append(line)

    def bounds(self, casters_only: bool = False) -> tuple[glm.vec3, glm.vec3]:
        """The box around every object (`casters_only`: around those casting shadows; all of
        them if none does)."""
        objects = [o for o in self.objects if o.casts_shadows] if casters_only else []
        objects = objects or self.objects
        if not objects:
            return glm.vec3(-1), glm.vec3(1)
        lows = [o.bounds[0] for o in objects]
        highs = [o.bounds[1] for o in objects]
        return (glm.vec3(min(v.x for v in lows), min(v.y for v in lows), min(v.z for v in lows)),
                glm.vec3(max(v.x for v in highs), max(v.y for v in highs), max(v.z for v in highs)))

    def release_textures(self) -> None:
        self.samplers.release()
        self.textures.release()
        self.defaults.release()

    def release(self) -> None:
        for obj in self.objects:
            obj.release()
        self.parallax_sampler.release()
        self.slope_maps.release()
        self.release_textures()


def _unshaded_terms(surfaces: list[SurfaceMaterial], mesh: Mesh) -> list[str]:
    """The material terms in use that no current technique shades (gpu_materials.UNSHADED)."""
    used = {
        "occlusion": any(s.occlusion is not None for s in surfaces),
        "emissive": any(s.emissive is not None or max(s.emissive_color) > 0.0 for s in surfaces),
        "metallic_roughness": any(s.metallic_roughness is not None or s.metallic > 0.0 for s in surfaces),
        "alpha_mode": any(s.alpha_mode != "opaque" for s in surfaces),
        "double_sided": False,  # drawn: culling is off for those parts, and lit.frag lights either side
        "vertex colours": mesh.colors is not None,
    }
    names = {"metallic_roughness": "metallic-roughness", "alpha_mode": "alpha mask/blend"}
    return [names.get(term, term) for term in UNSHADED if used[term]]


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
    # Per object part, after its own uniforms: what techniques bind for it
    # (Technique.bind_object(obj, part): their material maps and values); each returns uniforms.
    object_binders: tuple = ()


def draw_scene(gpu_scene: GpuScene, draw: DrawPass) -> None:
    """Draw every object, part by part, with the pass' programs. State (depth, culling,
    targets) is the pass', except that a double-sided material's part is drawn unculled."""
    prepared: set[int] = set()
    parallax = draw.tessellated is not None and not draw.patches
    if parallax:
        gpu_scene.parallax_sampler.use(PARALLAX_HEIGHT_UNIT)
    culling = _DoubleSided(gpu_scene)
    for obj in gpu_scene.objects:
        if draw.shadow_casters_only and not obj.casts_shadows:
            continue
        for part in obj.parts:
            displaced = draw.tessellated is not None and part.displaced
            shader = draw.tessellated if displaced else draw.plain
            program = shader.program
            if id(program) not in prepared:
                set_uniforms(program, draw.uniforms)
                prepared.add(id(program))
            material = part.material
            displacement = material.surface.displacement * draw.displacement_scale if displaced else 0.0
            set_uniforms(program, object_uniforms(obj, part, displacement))
            material.bind(draw.bind_materials or displaced)
            if draw.bind_materials:
                for bind in draw.object_binders:
                    set_uniforms(program, bind(obj, part))
            if displaced and parallax:
                slope_map, mean_height = gpu_scene.slope_maps.get(material.height)
                material.height.use(PARALLAX_HEIGHT_UNIT)
                slope_map.use(PARALLAX_SLOPE_UNIT)
                set_uniforms(program, parallax_shell_uniforms(mean_height, displacement))
            vao = obj.vertex_array(shader)
            culling.set_for(material)
            if displaced and draw.patches:
                draw_patches(vao, part.count, draw.patches_per_draw, part.first)
            else:
                vao.render(moderngl.TRIANGLES, vertices=part.count, first=part.first)
    culling.restore()
    if gpu_scene.samplers.used:
        # A sampler object left on a unit overrides whatever the next pass binds there (a
        # glTF's mipmapped one on AO's mip-less targets reads black).
        gpu_scene.defaults.albedo.ctx.clear_samplers()


class _DoubleSided:
    """Back-face culling off for double-sided materials' parts, back to the pass' state after."""

    def __init__(self, gpu_scene: GpuScene):
        self.ctx = None
        self.pass_culls = False
        self.culling = False
        if any(p.material.surface.double_sided for o in gpu_scene.objects for p in o.parts):
            from OpenGL import GL

            self.ctx = gpu_scene.objects[0].vbo.ctx
            self.pass_culls = self.culling = bool(GL.glIsEnabled(GL.GL_CULL_FACE))

    def set_for(self, material: GpuMaterial) -> None:
        wanted = self.pass_culls and not material.surface.double_sided
        if self.ctx is not None and wanted != self.culling:
            (self.ctx.enable if wanted else self.ctx.disable)(moderngl.CULL_FACE)
            self.culling = wanted

    def restore(self) -> None:
        if self.ctx is not None and self.culling != self.pass_culls:
            self.ctx.enable(moderngl.CULL_FACE)
            self.culling = self.pass_culls


def parallax_shell_uniforms(mean_height: float, displacement: float) -> dict:
    """Where the parallax shell lies: in world units along the normal (the vertex shaders), and
    as a height in the slab measured from its bottom (the march: with a negative displacement
    height 1 is the lowest point, so the march reads 1 - height)."""
    return {"u_parallax_shell_offset": displacement * mean_height,
            "u_parallax_shell": mean_height if displacement >= 0.0 else 1.0 - mean_height}


def object_uniforms(obj: GpuObject, part: GpuPart, displacement: float) -> dict:
    uniforms = dict(part.material.uniforms)
    uniforms.update({
        "u_model": obj.model,
        "u_normal_matrix": obj.normal_matrix,
        "u_displacement": displacement,
        "u_cull_margin": abs(displacement),
        "u_max_displacement": abs(displacement),
        "u_height_texels_per_unit": part.height_texels_per_unit,
        "u_parallax_height": PARALLAX_HEIGHT_UNIT,
        "u_parallax_slope": PARALLAX_SLOPE_UNIT,
    })
    return uniforms


def draw_patches(vao: moderngl.VertexArray, index_count: int, patches_per_draw: int | None, start: int = 0) -> None:
    """Triangle patches (indices start .. start + index_count), split into chunks of whole
    patches where the renderer needs it."""
    if patches_per_draw is None:
        vao.render(moderngl.PATCHES, vertices=index_count, first=start)
        return
    step = patches_per_draw * 3
    for first in range(0, index_count, step):
        vao.render(moderngl.PATCHES, vertices=min(step, index_count - first), first=start + first)
