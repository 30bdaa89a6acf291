"""The scene on the GPU: each mesh's vertices once (however many objects draw it), its
materials (one per sub-mesh, tessera.gpu_materials), every object's matrices, and `draw_scene`,
the one draw loop every pass shares.

An object is drawn part by part: each `GpuPart` is a run of its mesh's index buffer with one
material (a model's sub-mesh; a primitive has one part). A model's own materials are drawn,
each with the keys the scene file set for the object laid over it (`resolve_material`).

At scale (benchmarks/README.md): parts that draw the same triangles of the same mesh with the
same material -- a model placed several times, glTF meshes used by several nodes -- form one
`DrawBatch`, drawn instanced: each instance's model and normal matrices are per-instance vertex
attributes (common/vertex_inputs.glsl). Every pass culls instances against its own frustum (the
camera's, a light's), writes the visible ones' matrices once into a ring buffer, and draws each
batch with one indirect command whose base instance points at its rows. Batches are drawn
sorted by program and material, so state changes only where it must; blended materials come
after the opaque ones, back to front, without depth writes.

Vertex arrays tie a buffer layout to one GL program, so each mesh caches them by program and by
the program's hot-reload generation.

The lit image culls local lights by where they reach (passes/light_reach.py): each part's
triangles are clusters of a few consecutive ones (scene/clusters.py) with world boxes, each box
gets the code of the lights that may reach it, and a part is drawn in pieces -- runs of clusters
of one code, in the file's order, at most MAX_PIECES -- each by the program of its code, which
holds only those lights. Pieces sort with the part's unculled program, so parts keep their order.

Draws that neither tessellate nor march (every part without displacement on, and every pass's
undisplaced parts: lit, shadow maps, AO's pre-pass) read each part's coarse triangles, stored
after the mesh's own indices (coarse_index_buffer, scene/coplanar.py): flat regions with affine
attributes as fans over their corners. llvmpipe shades whole 4x4 blocks per triangle, so the
default scene's gridded floor and walls cost 1.2-1.5 shader runs a pixel at 1280x720 against
1.0-1.2 as fans (benchmarks/README.md). Displaced parts keep their grid for their patches and
shells, and a part split into light-reach pieces draws the pieces from its own triangles.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field, replace
from functools import cached_property

from pyglm import glm
import moderngl
import numpy as np

from tessera.gl import subroutines
from tessera.gl.debug import label
from tessera.gl.uniforms import set_uniforms
from tessera.gpu_materials import (MAP_UNITS, SHADING_MODEL_TERMS, DefaultTextures, GpuMaterial, SamplerCache,
                                   TextureCache, upload_material)
from tessera.passes.parallax import PositionTwins, SlopeMaps, open_uv_domain, uv_domain_uniforms
from tessera.scene.clusters import Clusters, cluster_range
from tessera.scene.coplanar import coarse_ranges
from tessera.scene.material import SurfaceMaterial, resolve_material
from tessera.scene.mesh import (EXTRA_VERTEX_ATTRIBUTES, EXTRA_VERTEX_FORMAT, VERTEX_ATTRIBUTES, VERTEX_FORMAT,
                                Mesh)
from tessera.scene.scene import Scene, SceneObject

ALBEDO_UNIT, HEIGHT_UNIT, NORMAL_UNIT = MAP_UNITS["albedo"], MAP_UNITS["height"], MAP_UNITS["normal"]
# 3-7 hold the sun's, spots' and point lights' shadow maps, 8 and 11-13 techniques' material maps
PARALLAX_HEIGHT_UNIT = 9  # the height map once more, through GpuScene.parallax_sampler
PARALLAX_SLOPE_UNIT = 10  # its slope map (tessera.passes.parallax)
CLASSIC = "classic"  # the shading model of every material no technique's shading model claims
INSTANCE_FORMAT = "16f 9f/i"  # per instance: model matrix, normal matrix (column-major)
INSTANCE_ATTRIBUTES = ("in_model", "in_normal_matrix")
INSTANCE_FLOATS = 25
COMMAND_BYTES = 20  # DrawElementsIndirectCommand: count, instances, first index, base vertex, base instance
RING_PASSES = 32  # passes' worth of instance rows and commands before the rings are orphaned
# The most pieces (draws) a part is split into by the lights reaching its clusters (_fewer_pieces).
MAX_PIECES = 16


@dataclass(frozen=True)
class MaterialVariant:
    """What a part's material asks of the programs that draw it: its shading model (the one of
    a technique on, else classic), its alpha mode, whether its mesh has the second vertex
    buffer (vertex colours, a second UV set), and whether any of its maps reads coordinates of
    its own (a UV set or transform other than the base colour map's: common/map_uv.glsl)."""

    shading: str = CLASSIC
    alpha: str = "opaque"
    extras: bool = False
    # False: every map reads the base colour's coordinates (every thesis material), so map_uv's
    # per-map transform and set selection are compiled out -- pixel for pixel the same (an
    # identity transform), and on llvmpipe about 3 % of lighting+shadows+normalmap
    # (benchmarks/README, 'What 1ab42d7 cost').
    own_map_uvs: bool = True

    def defines(self) -> dict:
        defines = {}
        if self.shading != CLASSIC:
            defines["SHADING_MODEL"] = True
        if self.alpha == "mask":
            defines["ALPHA_MASK"] = True
        elif self.alpha == "blend":
            defines["ALPHA_BLEND"] = True
        if self.extras:
            defines["VERTEX_EXTRAS"] = True
        if not self.own_map_uvs:
            defines["MAPS_ON_BASE_UV"] = True
        return defines


@dataclass
class GpuGeometry:
    """One mesh's vertices and indices on the GPU, shared by every object that draws it."""

    mesh: Mesh
    vbo: moderngl.Buffer
    ibo: moderngl.Buffer
    extra_vbo: moderngl.Buffer | None = None  # uv1 + vertex colour, for meshes that have them
    vaos: dict = field(default_factory=dict)
    clusters: dict = field(default_factory=dict)  # (first, count) -> scene.clusters.Clusters
    # (first, count) of a sub-mesh -> the range of its coarse triangles (scene/coplanar.py),
    # stored after the mesh's own indices in `ibo`; a range with nothing to merge is itself.
    coarse: dict = field(default_factory=dict)

    @property
    def has_extras(self) -> bool:
        return self.extra_vbo is not None

    def coarse_range(self, first: int, count: int) -> tuple[int, int]:
        """Where the triangles first .. first + count are drawn from by draws that neither
        tessellate nor march: the same surface in fewer triangles, where it has flat parts."""
        return self.coarse.get((first, count), (first, count))

    def cluster_table(self, first: int, count: int) -> Clusters:
        """Indices first .. first + count (a part's) as clusters, for culling lights by them."""
        if (first, count) not in self.clusters:
            self.clusters[(first, count)] = cluster_range(self.mesh.positions, self.mesh.indices, first, count,
                                                          self.mesh.normals)
        return self.clusters[(first, count)]

    def vertex_array(self, shader, instances: moderngl.Buffer) -> moderngl.VertexArray:
        key = (id(shader), shader.generation)
        vao = self.vaos.get(key)
        if vao is None:
            for stale in [k for k in self.vaos if k[0] == id(shader)]:
                self.vaos.pop(stale).release()
            content = [(self.vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES), (instances, INSTANCE_FORMAT, *INSTANCE_ATTRIBUTES)]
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
        for buffer in (self.vbo, self.ibo, self.extra_vbo):
            if buffer is not None:
                buffer.release()


@dataclass
class GpuPart:
    """Triangles `first .. first + count` of an object's geometry, with one material, placed by
    `model` (the object's matrix, times the node's for a shared part). `instance` is its row in
    the scene's instance arrays."""

    first: int
    count: int
    material: GpuMaterial
    model: glm.mat4
    height_texels_per_unit: float = 1.0
    instance: int = -1
    # Its UV domain's open borders (umin, vmin, umax, vmax; infinite where closed), before the
    # material's UV map: passes.parallax.open_uv_domain, where `silhouette` clips its march.
    uv_domain: tuple = (-np.inf, -np.inf, np.inf, np.inf)

    @cached_property
    def uv_domain_uniforms(self) -> dict:
        """uv_domain as its displaced draws' uniforms (passes.parallax.uv_domain_uniforms), worked
        out once: the domain and the material's UV map are fixed for the part."""
        return uv_domain_uniforms(self.uv_domain, self.material)

    @property
    def normal_matrix(self) -> glm.mat3:
        return glm.transpose(glm.inverse(glm.mat3(self.model)))

    @property
    def mirrored(self) -> bool:
        """Its matrix turns space inside out (a negative scale): front faces wind the other way."""
        return glm.determinant(glm.mat3(self.model)) < 0.0

    @property
    def displaced(self) -> bool:
        return self.material.displaced


@dataclass
class GpuObject:
    """A scene object: its mesh as placed (bounds, counts) and the geometry its parts draw
    (the same mesh, or its SharedGeometry)."""

    name: str
    mesh: Mesh
    geometry: GpuGeometry
    model: glm.mat4
    normal_matrix: glm.mat3
    parts: list[GpuPart]
    casts_shadows: bool
    bounds: tuple[glm.vec3, glm.vec3]

    @property
    def index_count(self) -> int:
        return self.mesh.triangle_count * 3

    @property
    def displaced(self) -> bool:
        return any(part.displaced for part in self.parts)

    @property
    def has_vertex_colors(self) -> bool:
        return self.mesh.colors is not None


@dataclass
class DrawBatch:
    """Parts that draw the same triangles of one geometry with one material: one instanced
    draw. Its instances are rows `start .. stop` of the scene's instance arrays, one per member."""

    geometry: GpuGeometry
    first: int
    count: int
    material: GpuMaterial
    members: list[tuple[GpuObject, GpuPart]]
    mirrored: bool = False  # its instances' matrices mirror: front faces wind clockwise
    start: int = 0
    stop: int = 0
    # Where its members' cluster boxes start in GpuScene.cluster_boxes (member-major), once made.
    box_start: int = 0

    @property
    def displaced(self) -> bool:
        return self.material.displaced

    def variant(self, shadings: frozenset) -> MaterialVariant:
        surface = self.material.surface
        return MaterialVariant(surface.shading if surface.shading in shadings else CLASSIC, surface.alpha_mode,
                               self.geometry.has_extras, self.material.own_map_uvs)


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


def _uv_domain(mesh: Mesh, first: int, count: int, twins: dict) -> tuple:
    """open_uv_domain of a displaced part, the mesh's PositionTwins worked out once (`twins`)."""
    if id(mesh) not in twins:
        twins[id(mesh)] = PositionTwins.of(mesh)
    return open_uv_domain(mesh, first, count, twins[id(mesh)])


def coarse_index_buffer(mesh: Mesh) -> tuple[np.ndarray, dict]:
    """The mesh's indices followed by each sub-mesh's coarse triangles (scene.coplanar: flat,
    affine, convex sets as fans), and where each sub-mesh's are: {(first, count): (first, count)}
    for those with fewer triangles. Drawn where the grid is not needed (not tessellated, not
    marched): on llvmpipe every triangle touching a 4x4 block shades all of it."""
    attributes = [mesh.normals, mesh.uvs, mesh.tangents] + [a for a in (mesh.uvs1, mesh.colors) if a is not None]
    values = np.hstack(attributes)
    pieces, coarse, end = [np.ascontiguousarray(mesh.indices, dtype=np.uint32)], {}, len(mesh.indices)
    ranges = list(dict.fromkeys((sub.first, sub.count) for sub in mesh.submeshes))
    for (first, count), fewer in zip(ranges, coarse_ranges(mesh.positions, values, mesh.indices, ranges)):
        if len(fewer) < count:
            coarse[(first, count)] = (end, len(fewer))
            pieces.append(fewer)
            end += len(fewer)
    return np.concatenate(pieces), coarse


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
    extension, a primitive mode, a material term no technique shades on that material)."""

    _revisions = itertools.count(1)

    def __init__(self, glcontext, scene: Scene, mesh_subdivision: int = 0):
        self.scene = scene
        self.revision = next(GpuScene._revisions)  # names these uploads in cache keys (shadow maps)
        self.mesh_subdivision = mesh_subdivision
        ctx = glcontext.ctx
        self.ctx = ctx
        self.defaults = DefaultTextures(ctx)
        self.textures = TextureCache(glcontext)
        self.samplers = SamplerCache(ctx, self.textures.software)
        self._models: dict = {}
        self._geometries: dict[int, GpuGeometry] = {}  # id(mesh) -> its upload
        self._materials_by_content: dict = {}  # equal materials of equal sources: one GpuMaterial
        self._part_bounds: dict = {}  # (id(mesh), first, count) -> model-space corners
        self._cluster_boxes = None  # cluster_boxes(), once made
        self._reach_codes: dict = {}  # (lights' key, scale) -> reach_codes()' codes of the boxes no march moves
        self.piece_memo: dict = {}  # a part's cluster codes -> its pieces (gpu_scene._pieces_of)
        self.notes: list[str] = list(scene.notes)
        try:
            self.objects = [self._upload(ctx, obj) for obj in scene.objects]
        except Exception:
            self.release_textures()
            self._release_geometries()
            raise
        self._build_instances(ctx)
        self._note_stored_pipeline()
        # Parallax marches read the height map at each pixel's own level: nearest-mip filtering
        # (one level per lookup) is cheaper on llvmpipe and costs a search nothing
        # (benchmarks/README.md, levers).
        self.parallax_sampler = ctx.sampler(filter=(moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR), anisotropy=1.0)
        label(self.parallax_sampler, "parallax height sampler")
        self.slope_maps = SlopeMaps(ctx)
        self.texture_filter = "trilinear"  # as uploaded; set_texture_filter changes it

    def set_texture_filter(self, chosen: str) -> None:
        """The material maps' minification, `trilinear` or `bilinear` (gpu_materials.TEXTURE_FILTERS),
        the height maps excepted."""
        if chosen == self.texture_filter:
            return
        heights = {id(material.height) for material in self._materials_by_content.values()}
        self.textures.set_mip_blend(chosen == "trilinear", keep=heights)
        self.samplers.set_mip_blend(chosen == "trilinear")
        self.texture_filter = chosen

    # --- uploads ---------------------------------------------------------------------------

    def _upload(self, ctx, obj: SceneObject) -> GpuObject:
        mesh = object_mesh(obj, self._models)
        if obj.model is not None and obj.mesh is None:
            obj.mesh = mesh  # kept, as a scene built from a model keeps it: one load per file (pbr.scene_needs)
        if self.mesh_subdivision and obj.material.height is not None and obj.material.displacement != 0.0:
            from tessera.scene.mesh_ops import subdivide

            mesh = subdivide(mesh, self.mesh_subdivision)
        shared = mesh.shared
        geometry = self._geometry(ctx, obj.name, shared.mesh if shared is not None else mesh)
        model = obj.transform.matrix()
        materials = self._materials(obj, mesh)
        parts = []
        twins = {}  # the meshes' PositionTwins, once each, for their displaced parts' UV domains
        for number, sub in enumerate(mesh.submeshes):
            material = materials[sub.material] if sub.material < len(materials) else materials[0]
            density = texels_per_unit(mesh, model, material.surface.tiling, material.height.size[0], sub.first, sub.count) \
                if material.displaced else 1.0
            if shared is None:
                domain = _uv_domain(mesh, sub.first, sub.count, twins) if material.displaced else GpuPart.uv_domain
                parts.append(GpuPart(sub.first, sub.count, material, model, density, uv_domain=domain))
                continue
            drawn = shared.mesh.submeshes[shared.submesh_of[number]]
            placement = glm.mat4(*np.asarray(shared.matrices[number], np.float64).T.ravel())  # glm takes columns
            domain = _uv_domain(shared.mesh, drawn.first, drawn.count, twins) if material.displaced else GpuPart.uv_domain
            parts.append(GpuPart(drawn.first, drawn.count, material, model * placement, density, uv_domain=domain))
        margin = max((abs(p.material.surface.displacement) for p in parts if p.material.has_map["height"]), default=0.0)
        self._note_unshaded(obj, mesh, [m.surface for m in materials])
        return GpuObject(name=obj.name, mesh=mesh, geometry=geometry, model=model,
                         normal_matrix=glm.transpose(glm.inverse(glm.mat3(model))), parts=parts,
                         casts_shadows=obj.casts_shadows, bounds=world_bounds(mesh, model, margin))

    def _geometry(self, ctx, name: str, mesh: Mesh) -> GpuGeometry:
        """The mesh's buffers, uploaded the first time an object draws it (four columns of one
        FBX, sixty-four placements of one model: one upload)."""
        geometry = self._geometries.get(id(mesh))
        if geometry is not None:
            return geometry
        vbo = ctx.buffer(mesh.interleaved().tobytes())
        indices, coarse = coarse_index_buffer(mesh)
        ibo = ctx.buffer(indices.tobytes())
        extra = mesh.extra_attributes()
        extra_vbo = ctx.buffer(extra.tobytes()) if extra is not None else None
        label(vbo, f"{name} vertices")
        label(ibo, f"{name} indices")
        geometry = self._geometries[id(mesh)] = GpuGeometry(mesh, vbo, ibo, extra_vbo, coarse=coarse)
        return geometry

    def _materials(self, obj: SceneObject, mesh: Mesh) -> list[GpuMaterial]:
        """The object's materials as drawn: a primitive's from the scene file alone; a model's
        own, each with the keys the scene file set laid over it. Objects whose materials come
        out equal (the same model placed again) share the GpuMaterial, so they share draws."""
        if obj.model is None:
            surfaces = [resolve_material(None, obj.material.overrides(every_key=True))]
            surfaces[0].name = obj.name
        else:
            overrides = obj.material.overrides()
            surfaces = [resolve_material(m, overrides) for m in (mesh.materials or [SurfaceMaterial()])]
        source = str(obj.model) if obj.model is not None else (str(self.scene.path) if self.scene.path else obj.name)
        linear = self.scene.color_pipeline == "linear"
        left_out = self.notes if self.scene.ignore_missing_textures and obj.model is not None else None
        materials = []
        for surface in surfaces:
            key = (repr(replace(surface, name="")), _embedded_content(surface, mesh))
            material = self._materials_by_content.get(key)
            if material is None:
                material = upload_material(surface, mesh.images, self.textures, self.samplers, self.defaults, linear,
                                           source, left_out)
                self._materials_by_content[key] = material
            materials.append(material)
        return materials

    def _note_unshaded(self, obj: SceneObject, mesh: Mesh, surfaces: list[SurfaceMaterial]) -> None:
        """List what the object's file asks for and tessera does not draw, once per scene."""
        where = obj.model.name if obj.model is not None else obj.name
        lines = [f"{where}: {what} (not drawn)" for what in mesh.unsupported]
        by_feature: dict[str, list[str]] = {}
        for surface in surfaces:
            for what in surface.unsupported:
                by_feature.setdefault(what, []).append(surface.name)
        for what, names in by_feature.items():
            lines.append(f"{where}: {what} (not drawn; {_materials_named(names)})")
        classic = _unshaded_terms(surfaces)
        if classic:
            terms, names = classic
            lines.append(f"{where}: {', '.join(terms)} of Lambert/Phong {_materials_named(names)}: not shaded "
                         f"(pbr shades metallic-roughness materials only)")
        for line in lines:
            if line not in self.notes:
                self.notes.append(line)

    def _note_stored_pipeline(self) -> None:
        """A scene file that places glTF-like materials with colour textures in the thesis'
        pipeline lights those textures as stored (README.md, "Colours"): say so once."""
        if self.scene.color_pipeline != "stored":
            return
        if any(b.material.surface.shading != CLASSIC and (b.material.has_map["albedo"] or b.material.has_map["emissive"])
               for b in self.batches):
            where = self.scene.path.name if self.scene.path is not None else "scene"
            self.notes.append(f'{where}: color_pipeline is "stored": the sRGB colour textures of its metallic-roughness '
                              f'materials are lit as stored (color_pipeline = "linear" decodes them)')

    # --- instances -------------------------------------------------------------------------

    def _build_instances(self, ctx) -> None:
        """Group parts into batches and lay out every part's instance row: model and normal
        matrices, and world bounds for culling, batch by batch."""
        groups: dict[tuple, DrawBatch] = {}
        for obj in self.objects:
            for part in obj.parts:
                key = (id(obj.geometry), part.first, part.count, id(part.material), part.mirrored)
                batch = groups.get(key)
                if batch is None:
                    batch = groups[key] = DrawBatch(obj.geometry, part.first, part.count, part.material, [],
                                                    part.mirrored)
                batch.members.append((obj, part))
        self.batches = list(groups.values())
        self.own_map_uvs = any(batch.material.own_map_uvs for batch in self.batches)  # Frame.own_map_uvs
        rows, lows, highs, casts = [], [], [], []
        for batch in self.batches:
            batch.start = len(rows)
            for obj, part in batch.members:
                part.instance = len(rows)
                rows.append(np.concatenate([np.frombuffer(part.model.to_bytes(), np.float32),
                                            np.frombuffer(part.normal_matrix.to_bytes(), np.float32)]))
                low, high = self._part_world_bounds(obj, part)
                lows.append(low)
                highs.append(high)
                casts.append(obj.casts_shadows)
            batch.stop = len(rows)
        count = max(len(rows), 1)
        self.instance_rows = np.array(rows, np.float32).reshape(-1, INSTANCE_FLOATS)
        self.instance_centres = (np.array(lows).reshape(-1, 3) + np.array(highs).reshape(-1, 3)) * 0.5
        self.instance_extents = (np.array(highs).reshape(-1, 3) - np.array(lows).reshape(-1, 3)) * 0.5
        self.instance_casts = np.array(casts, bool)
        # a command per batch or displaced member, times the pieces the lit pass may split each into
        commands = sum(len(b.members) if b.displaced else 1 for b in self.batches) * MAX_PIECES + 64
        self.instances = _Ring(ctx, count * INSTANCE_FLOATS * 4, "instance matrices")
        self.commands = _Ring(ctx, commands * COMMAND_BYTES, "draw commands")

    def _part_world_bounds(self, obj: GpuObject, part: GpuPart) -> tuple[np.ndarray, np.ndarray]:
        """The part's own triangles' box in world space (grown by its displacement), so the
        pieces of a large model are culled one by one."""
        mesh = obj.geometry.mesh
        key = (id(mesh), part.first, part.count)
        corners = self._part_bounds.get(key)
        if corners is None:
            used = mesh.positions[mesh.indices[part.first:part.first + part.count]] if part.count else np.zeros((1, 3))
            low, high = used.min(axis=0), used.max(axis=0)
            corners = np.array([[x, y, z, 1.0] for x in (low[0], high[0]) for y in (low[1], high[1])
                                for z in (low[2], high[2])], np.float64)
            self._part_bounds[key] = corners
        model = np.array(part.model.to_list(), np.float64).T  # glm is column-major
        world = corners @ model.T
        margin = abs(part.material.surface.displacement) if part.material.has_map["height"] else 0.0
        return world[:, :3].min(axis=0) - margin, world[:, :3].max(axis=0) + margin

    def material_variants(self, shadings: frozenset = frozenset()) -> tuple[MaterialVariant, ...]:
        """The material variants the scene's parts need with these shading models on."""
        return tuple(sorted({batch.variant(shadings) for batch in self.batches}, key=repr))

    def visible(self, view_proj: glm.mat4 | None, casters_only: bool) -> np.ndarray:
        """Per instance row: inside the frustum of `view_proj` (every row without one), and a
        shadow caster where only casters are drawn."""
        visible = np.ones(len(self.instance_rows), bool) if view_proj is None else \
            in_frustum(view_proj, self.instance_centres, self.instance_extents)
        return visible & self.instance_casts if casters_only else visible

    def cluster_boxes(self) -> tuple:
        """Every batch member's clusters placed in the world, batch after batch, member after
        member (DrawBatch.box_start): lows, highs (N, 3), the displacement each may move by
        (N,), mean normals (N, 3) and their spreads (N,). Made the first time the lit pass
        culls lights by them."""
        if self._cluster_boxes is None:
            columns: list[list] = [[], [], [], [], []]
            start = 0
            for batch in self.batches:
                table = batch.geometry.cluster_table(batch.first, batch.count)
                batch.box_start = start
                corners = table.corners()  # (K, 8, 4)
                for _, part in batch.members:
                    for column, value in zip(columns, _placed_clusters(table, corners, part)):
                        column.append(value)
                    start += len(table)
            shapes = ((0, 3), (0, 3), (0,), (0, 3), (0,))
            self._cluster_boxes = tuple(np.concatenate(c) if c else np.zeros(shape) for c, shape in zip(columns, shapes))
        return self._cluster_boxes

    def reach_codes(self, reach, displacement_scale: float = 1.0, marched_from=None) -> np.ndarray:
        """Per cluster box (cluster_boxes), the passes.light_reach.LightReach code of the lights
        that may reach it, each box grown by how far its displacement may move the surface;
        `marched_from` (the eye, where the pass marches the height field): by how far the march
        may carry a displaced box's shaded points (light_reach.marched_depth). The codes of the
        boxes no march moves are kept per set of lights and scale (a technique toggled back
        finds its own)."""
        from tessera.passes.light_reach import marched_depth

        lows, highs, margins, normals, spreads = self.cluster_boxes()
        depth = margins * max(abs(displacement_scale), 1.0)
        key = (reach.key, displacement_scale)
        if key not in self._reach_codes:
            if len(self._reach_codes) >= 16:  # lights that keep moving: keep the latest only
                self._reach_codes.clear()
            self._reach_codes[key] = reach.codes(lows - depth[:, None], highs + depth[:, None])
        codes = self._reach_codes[key]
        displaced = np.flatnonzero(depth > 0.0)
        if marched_from is None or len(displaced) == 0:
            return codes
        low, high = lows[displaced] - depth[displaced, None], highs[displaced] + depth[displaced, None]
        travel = marched_depth(low, high, normals[displaced], spreads[displaced], marched_from, depth[displaced])
        codes = codes.copy()
        bounded = np.isfinite(travel)
        grown = displaced[bounded]
        codes[grown] = reach.codes(low[bounded] - travel[bounded, None], high[bounded] + travel[bounded, None])
        codes[displaced[~bounded]] = reach.every
        return codes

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

    def _release_geometries(self) -> None:
        for geometry in self._geometries.values():
            geometry.release()
        self._geometries.clear()

    def release(self) -> None:
        self._release_geometries()
        self.instances.release()
        self.commands.release()
        self.parallax_sampler.release()
        self.slope_maps.release()
        self.release_textures()


def _placed_clusters(table: Clusters, corners: np.ndarray, part: GpuPart) -> tuple:
    """A part's clusters in the world: box lows and highs, the displacement they may move by,
    mean normals and spreads (pi, nothing bounded, under a matrix that bends angles)."""
    model = np.array(part.model.to_list(), np.float64).T  # glm is column-major
    world = corners @ model.T  # (K, 8, 4)
    margin = abs(part.material.surface.displacement) if part.material.has_map["height"] else 0.0
    linear = model[:3, :3]
    scales = np.linalg.norm(linear, axis=0)
    similar = bool(np.all(np.abs(scales - scales.mean()) <= 1e-3 * scales.mean()))
    normals = np.zeros((len(table), 3)) if table.normals is None else table.normals @ np.linalg.inv(linear)
    normals = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    spreads = np.full(len(table), np.pi) if table.spreads is None or not similar else table.spreads
    return world[:, :, :3].min(axis=1), world[:, :, :3].max(axis=1), np.full(len(table), margin), normals, spreads


def _embedded_content(surface: SurfaceMaterial, mesh: Mesh) -> tuple:
    """What a material's embedded maps hold: images are named per model file (two files'
    `image0` are two images, one file's and another's equal bytes one), so materials are
    equal only with equal bytes behind their names."""
    import hashlib

    return tuple((key, hashlib.sha1(mesh.images[ref.embedded].data).hexdigest() if ref.embedded in mesh.images else None)
                 for key, ref in surface.maps().items() if ref.embedded is not None)


def _materials_named(names: list[str]) -> str:
    shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
    return f"material{'s' if len(names) > 1 else ''} {shown}"


def _unshaded_terms(surfaces: list[SurfaceMaterial]):
    """(terms, material names): maps only a shading model draws, on materials of the classic
    model (an OBJ's map_Ke, an FBX's occlusion map), which no technique shades; None if none."""
    terms, names = [], []
    for surface in surfaces:
        if surface.shading != CLASSIC:
            continue
        found = [t for t in SHADING_MODEL_TERMS if getattr(surface, t) is not None or
                 (t == "emissive" and max(surface.emissive_color) > 0.0)]
        if found:
            names.append(surface.name)
            terms.extend(t for t in found if t not in terms)
    return (terms, names) if terms else None


def in_frustum(view_proj: glm.mat4, centres: np.ndarray, extents: np.ndarray) -> np.ndarray:
    """Which boxes (centre, half extent) are not wholly outside one of the six clip planes of
    `view_proj`: conservative, as culling must be."""
    from tessera.passes.displacement import frustum_planes

    if len(centres) == 0:
        return np.zeros(0, bool)
    planes = np.array([tuple(p) for p in frustum_planes(view_proj)], np.float64)
    distance = centres @ planes[:, :3].T + planes[:, 3]  # (N, 6)
    reach = extents @ np.abs(planes[:, :3]).T
    return np.all(distance + reach >= 0.0, axis=1)


class _Ring:
    """A stream buffer written once per pass at a moving offset, orphaned when it is full, so
    a pass never waits for the GPU to finish reading what an earlier pass wrote."""

    def __init__(self, ctx, bytes_per_pass: int, name: str):
        self.size = max(bytes_per_pass, 256) * RING_PASSES
        self.buffer = ctx.buffer(reserve=self.size, dynamic=True)
        self.offset = 0
        label(self.buffer, name)

    def write(self, data: bytes, align: int) -> int:
        """Write `data`; returns its offset in units of `align` bytes."""
        if len(data) > self.size:
            self.buffer.orphan(len(data) * 2)
            self.size = len(data) * 2
            self.offset = 0
        start = -(-self.offset // align) * align
        if start + len(data) > self.size:
            self.buffer.orphan(self.size)
            start = 0
        self.buffer.write(data, offset=start)
        self.offset = start + len(data)
        return start // align

    def release(self) -> None:
        self.buffer.release()


@dataclass
class DrawPass:
    """How one pass draws the scene: its programs, its uniforms, which objects, how chunked."""

    name: str
    plain: object  # ShaderProgram for meshes drawn as triangles
    tessellated: object | None  # ShaderProgram for displaced objects (None: displacement off)
    uniforms: dict
    patches: bool = True  # displaced objects drawn as patches (tessellated), or as triangles (parallax)
    marched: bool = False  # their fragments ray-march the height field: the parallax maps bound (parallax, contour)
    displaced_two_sided: bool = False  # displaced parts drawn unculled (DisplacedPath.two_sided: `silhouette`'s hulls)
    patches_per_draw: int | None = None
    shadow_casters_only: bool = False
    # Displaced parts culled by their bounds like the rest; not under the thesis' LOD rule
    # (`seed`), which tessellated every patch, wherever it was.
    cull_displaced: bool = True
    bind_materials: bool = True
    displacement_scale: float = 1.0
    # Per object part, after its own uniforms: what techniques bind for it
    # (Technique.bind_object(obj, part): their material maps and values); each returns uniforms.
    object_binders: tuple = ()
    # (plain, tessellated) programs for a part's MaterialVariant (None: `plain` and `tessellated`
    # for every part), and the shading models on (MaterialVariant.shading).
    programs_for: object = None
    shadings: frozenset = frozenset()
    # What the pass does with blended materials: "blend" them (the lit image: after the rest,
    # back to front from `eye`, without depth writes), "skip" them (AO's depth pre-pass: they
    # occlude nothing), or draw them "solid" like the rest (a depth pass: cut out at their alpha
    # cutoff by its masked programs).
    blended: str = "solid"
    eye: glm.vec3 | None = None
    # `--dispatch subroutines`: per shading model, the fragment stage's subroutine choices,
    # (uniform, function) pairs loaded before each draw (gl/subroutines.py); empty: none.
    subroutines: dict = field(default_factory=dict)
    # The lit image's local lights as it may leave them out of a draw (passes/light_reach.py
    # LightReach; None: every draw holds every light), and the program of a material variant,
    # displaced or not, with a code's defines: (variant, displaced, defines) -> ShaderProgram.
    light_reach: object = None
    reach_program: object = None
    # Undisplaced parts drawn whole from their coarse triangles (GpuGeometry.coarse_range).
    coarse: bool = True
    _programs: dict = field(default_factory=dict, repr=False)

    @property
    def parallax_maps(self) -> bool:
        """Whether its displaced draws read the parallax height and slope maps and the shell's
        uniforms: fragments that march, or parallax shells drawn as triangles."""
        return self.tessellated is not None and (self.marched or not self.patches)

    def programs(self, variant: MaterialVariant) -> tuple:
        if self.programs_for is None:
            return self.plain, self.tessellated
        if variant not in self._programs:
            self._programs[variant] = self.programs_for(variant)
        return self._programs[variant]

    def program(self, variant: MaterialVariant, displaced: bool, code: int | None = None):
        """The program of a variant's draw whose geometry the lights of `code` may reach (a
        LightReach code; None or every light: the variant's own program)."""
        plain, tessellated = self.programs(variant)
        if code is None or self.light_reach is None or code == self.light_reach.every:
            return tessellated if displaced else plain
        key = (variant, displaced, code)
        if key not in self._programs:
            self._programs[key] = self.reach_program(variant, displaced, self.light_reach.defines(code))
        return self._programs[key]


@dataclass
class _Draw:
    """One call of a pass: a batch (its visible instances, or a group of them that the same
    lights reach) or one displaced member, all its triangles or some runs of its clusters."""

    batch: DrawBatch
    shader: object
    instances: int
    base: int  # the first instance row, in the pass' rows
    member: tuple | None = None  # (obj, part) for a displaced part, drawn on its own
    distance: float = 0.0
    # (first, count) index ranges of the batch's range (runs of its clusters); None: all of it
    runs: tuple | None = None
    group: int | None = None  # id() of the program it sorts with: its own where None


def draw_scene(gpu_scene: GpuScene, draw: DrawPass) -> None:
    """Draw the scene's visible parts with the pass' programs: batches instanced, sorted by
    program and material, blended ones last. State (depth, culling, targets) is the pass',
    except that a double-sided material's part is drawn unculled and blending is set here."""
    visible = gpu_scene.visible(draw.uniforms.get("u_view_proj"), draw.shadow_casters_only)
    unculled = gpu_scene.visible(None, draw.shadow_casters_only) if not draw.cull_displaced else visible
    draws, rows = _plan(gpu_scene, draw, visible, unculled)
    if not draws:
        return
    base = gpu_scene.instances.write(np.ascontiguousarray(rows, np.float32).tobytes(), INSTANCE_FLOATS * 4)
    blending = draw.blended == "blend"
    opaque = [d for d in draws if not (blending and d.batch.material.surface.alpha_mode == "blend")]
    blended = [d for d in draws if blending and d.batch.material.surface.alpha_mode == "blend"]
    opaque.sort(key=_first_seen_order(opaque))
    blended.sort(key=lambda d: -d.distance)
    if draw.parallax_maps:
        gpu_scene.parallax_sampler.use(PARALLAX_HEIGHT_UNIT)
    state = _PassState(gpu_scene, draw, base)
    for item in opaque:
        state.draw(item)
    if blended:
        with _Blending(gpu_scene.ctx):
            for item in blended:
                state.draw(item)
    state.finish()


def compile_pieces(gpu_scene: GpuScene, draw: DrawPass) -> int:
    """Compile the programs the pass' pieces draw with when every object is in view, and make
    their vertex arrays (the renderer's prepare step: the lit image's culled variants, so the
    first frame compiles none); returns how many programs that is. Pieces that lights or, where the pass marches,
    the eye reach differently later compile when first drawn (~30 ms each on llvmpipe)."""
    every = np.ones(len(gpu_scene.instance_rows), bool)
    draws, _ = _planned(gpu_scene, draw, every, every)
    for item in draws:  # and their vertex arrays, so later frames make no GL objects either
        item.batch.geometry.vertex_array(item.shader, gpu_scene.instances.buffer)
    return len({id(item.shader) for item in draws})


def _first_seen_order(draws: list[_Draw]):
    """A sort key grouping draws by program, then by material, each group in the order the
    scene first names it. Not by id(): objects' addresses change from run to run, and where two
    surfaces meet at equal depth (the floor and a wall at their seam) the draw order decides
    which one a pixel shows, so an address-ordered frame differed between identical runs. The
    pieces of a part that different lights reach (culled programs) sort with the program the
    part has without culling (`group`), so parts keep the order they had."""
    programs: dict[int, int] = {}
    materials: dict[int, int] = {}

    def program_of(item) -> int:
        group = getattr(item, "group", None)
        return group if group is not None else id(item.shader.program)

    for item in draws:
        programs.setdefault(program_of(item), len(programs))
        materials.setdefault(id(item.batch.material), len(materials))
    return lambda item: (programs[program_of(item)], materials[id(item.batch.material)])


def _plan(gpu_scene: GpuScene, draw: DrawPass, visible: np.ndarray, unculled: np.ndarray):
    """The pass' draws and the instance rows they read, for this frame (_planned)."""
    return _planned(gpu_scene, draw, visible, unculled)


def _planned(gpu_scene: GpuScene, draw: DrawPass, visible: np.ndarray, unculled: np.ndarray):
    """The pass' draws and the instance rows they read (visible instances, batch by batch;
    displaced ones from `unculled`). With the lit pass' light reach, each is split into the
    pieces that the same lights reach (_reach_pieces), each drawn by its program."""
    draws, chosen = [], []
    eye = np.asarray(draw.eye if draw.eye is not None else (0.0, 0.0, 0.0), np.float64)
    blending = draw.blended == "blend"
    codes = None
    if draw.light_reach is not None:
        marched_from = eye if draw.parallax_maps else None
        codes = gpu_scene.reach_codes(draw.light_reach, draw.displacement_scale, marched_from)
    for batch in gpu_scene.batches:
        if draw.blended == "skip" and batch.material.surface.alpha_mode == "blend":
            continue
        displaced = draw.tessellated is not None and batch.displaced
        rows = np.nonzero((unculled if displaced else visible)[batch.start:batch.stop])[0] + batch.start
        if len(rows) == 0:
            continue
        variant = batch.variant(draw.shadings)
        group = id(draw.program(variant, displaced).program)
        blended = blending and batch.material.surface.alpha_mode == "blend"
        batch_codes = _batch_codes(batch, codes, rows) if codes is not None else None
        if displaced or blended:
            # Displaced parts take uniforms of their own (density, shell); blended ones are
            # sorted one by one. Each in the scene's order, its pieces one after the other.
            table = batch.geometry.cluster_table(batch.first, batch.count) if codes is not None else None
            for number, row in enumerate(rows):
                member = batch.members[row - batch.start]
                distance = float(np.linalg.norm(gpu_scene.instance_centres[row] - eye))
                reached = [(None, None)] if codes is None else \
                    _pieces_of(gpu_scene, table, batch_codes[number], whole=blended)
                for code, runs in reached:
                    draws.append(_Draw(batch, draw.program(variant, displaced, code), 1, len(chosen), member,
                                       distance, runs, group))
                chosen.append(row)
            continue
        pieces = [(rows, [(None, None)])] if codes is None else _reach_pieces(gpu_scene, batch, batch_codes, rows)
        for member_rows, reached in pieces:
            for code, runs in reached:
                draws.append(_Draw(batch, draw.program(variant, displaced, code), len(member_rows), len(chosen),
                                   runs=runs, group=group))
            chosen.extend(member_rows)
    return draws, gpu_scene.instance_rows[np.asarray(chosen, np.int64)]


def _batch_codes(batch: DrawBatch, codes: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """(len(rows), clusters) the reach codes of these instance rows' clusters."""
    clusters = len(batch.geometry.cluster_table(batch.first, batch.count))
    block = codes[batch.box_start:batch.box_start + len(batch.members) * clusters].reshape(len(batch.members), clusters)
    return block[rows - batch.start]


def _reach_pieces(gpu_scene: GpuScene, batch: DrawBatch, codes: np.ndarray, rows: np.ndarray) -> list:
    """An instanced batch's rows grouped by the codes of their clusters (instances the same
    lights reach are drawn together), each group with its pieces: [(rows, [(code, runs)])]."""
    unique, first_seen, inverse = np.unique(codes, axis=0, return_index=True, return_inverse=True)
    table = batch.geometry.cluster_table(batch.first, batch.count)
    inverse = inverse.reshape(-1)
    return [(rows[inverse == u], _pieces_of(gpu_scene, table, unique[u])) for u in np.argsort(first_seen)]


def _pieces_of(gpu_scene: GpuScene, table: Clusters, codes: np.ndarray, whole: bool = False) -> list:
    """_runs_by_code, remembered: a part's codes change only when a light or (marched) the
    eye moves far enough, and the merge is worth not redoing every frame."""
    key = (id(table), whole, MAX_PIECES, codes.tobytes())
    memo = gpu_scene.piece_memo
    if key not in memo:
        if len(memo) > 4096:
            memo.clear()
        memo[key] = _runs_by_code(table, codes, whole)
    return memo[key]


def _runs_by_code(table: Clusters, codes: np.ndarray, whole: bool = False) -> list:
    """[(code, runs)] for one row of cluster codes: each run of consecutive clusters of one
    code as its own piece, in the file's order (so triangles of one part meeting at equal
    depth are drawn in the order they were), runs a 1-tuple of its (first, count); one piece
    with runs None where one code covers the whole range. At most MAX_PIECES pieces
    (_fewer_pieces). `whole`: one piece, every cluster's lights (a blended part is drawn whole)."""
    if whole:
        return [(int(np.bitwise_or.reduce(codes)), None)]
    if np.all(codes == codes[0]):
        return [(int(codes[0]), None)]
    change = np.flatnonzero(np.diff(codes)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(codes)]])
    pieces = _fewer_pieces([[int(codes[a]), int(a), int(b)] for a, b in zip(starts, ends)], MAX_PIECES)
    if len(pieces) == 1:
        return [(pieces[0][0], None)]
    return [(code, ((int(table.firsts[a]), int(table.firsts[b - 1] + table.counts[b - 1] - table.firsts[a])),))
            for code, a, b in pieces]


def _fewer_pieces(pieces: list, most: int) -> list:
    """Runs [code, first cluster, end] merged, neighbours into one with both codes' lights,
    until at most `most` are left: each draw costs llvmpipe ~0.1 ms of the main thread (a
    program switch, its tessellation set-up; benchmarks/README.md), each light in a piece its
    pixels' share. The pair merged is the one adding the fewest cluster-lights (clusters x
    lights added to them). A piece holding lights that do not reach all of its clusters is
    still exact: those lights add nothing there."""
    codes = np.array([p[0] for p in pieces], np.int64)
    bounds = np.array([p[1] for p in pieces] + [pieces[-1][2]], np.int64)
    while len(codes) > most:
        lengths = np.diff(bounds)
        both = codes[:-1] | codes[1:]
        count = _light_count(both)
        added = lengths[:-1] * (count - _light_count(codes[:-1])) + lengths[1:] * (count - _light_count(codes[1:]))
        i = int(np.argmin(added))
        codes = np.concatenate([codes[:i], [both[i]], codes[i + 2:]])
        bounds = np.delete(bounds, i + 1)
        keep = np.concatenate([[True], codes[1:] != codes[:-1]])  # neighbours sharing a code are one run
        bounds = np.append(bounds[:-1][keep], bounds[-1])
        codes = codes[keep]
    return [[int(c), int(a), int(b)] for c, a, b in zip(codes, bounds[:-1], bounds[1:])]


def _light_count(codes: np.ndarray) -> np.ndarray:
    """Set bits per code (the lights a program holds)."""
    count = np.zeros(codes.shape, np.int64)
    codes = codes.copy()
    while np.any(codes):
        count += codes & 1
        codes >>= 1
    return count


class _PassState:
    """Uniforms, textures and culling set only when they change between consecutive draws."""

    def __init__(self, gpu_scene: GpuScene, draw: DrawPass, base: int):
        self.gpu_scene, self.pass_, self.base = gpu_scene, draw, base
        self.prepared: set[int] = set()
        # program -> what its part uniforms were set for: a material (plain draws share them),
        # a displaced part (its own displacement, density, shell)
        self.uniforms_of: dict[int, object] = {}
        self.bound = None  # the material or displaced part whose textures are bound
        self.culling = _DoubleSided(gpu_scene, draw.displaced_two_sided)

    def draw(self, item: _Draw) -> None:
        draw, batch = self.pass_, item.batch
        program = item.shader.program
        if id(program) not in self.prepared:
            set_uniforms(program, draw.uniforms)
            self.prepared.add(id(program))
        material = batch.material
        displaced = item.member is not None and draw.tessellated is not None and batch.displaced
        obj, part = item.member or batch.members[0]
        owner = part if displaced else material
        uniforms_stale = self.uniforms_of.get(id(program)) is not owner
        textures_stale = self.bound is not owner
        displacement = material.surface.displacement * draw.displacement_scale if displaced else 0.0
        if uniforms_stale:
            set_uniforms(program, part_uniforms(part, displacement))
        if textures_stale:
            material.bind(draw.bind_materials or displaced)
            if material.surface.alpha_mode != "opaque" and not draw.bind_materials:
                material.bind_map("albedo", ALBEDO_UNIT)  # a depth pass cuts masked parts out
            self.bound = owner
        if draw.bind_materials and (uniforms_stale or textures_stale):
            for bind in draw.object_binders:  # their maps (texture units) and uniforms (this program)
                set_uniforms(program, bind(obj, part))
        if displaced and draw.parallax_maps and (uniforms_stale or textures_stale):
            slope_map, heights = self.gpu_scene.slope_maps.get(material.height)
            material.height.use(PARALLAX_HEIGHT_UNIT)
            slope_map.use(PARALLAX_SLOPE_UNIT)
            set_uniforms(program, parallax_shell_uniforms(heights, displacement))
        self.uniforms_of[id(program)] = owner
        vao = batch.geometry.vertex_array(item.shader, self.gpu_scene.instances.buffer)
        self.culling.set_for(material, batch.mirrored, displaced and draw.displaced_two_sided)
        first_row = self.base + item.base
        chosen = None
        if draw.subroutines:
            shading = batch.variant(draw.shadings).shading if draw.programs_for is not None else CLASSIC
            chosen = subroutines.indices(program, draw.subroutines[shading])
        # A whole part not drawn displaced takes its coarse triangles; pieces of it (runs of its
        # clusters that different lights reach) keep the mesh's own.
        whole = (batch.first, batch.count) if displaced or not draw.coarse else \
            batch.geometry.coarse_range(batch.first, batch.count)
        runs = item.runs or (whole,)
        if displaced and draw.patches:
            commands = [c for first, count in runs for c in _patch_commands(first, count, draw.patches_per_draw, first_row)]
            _draw_commands(self.gpu_scene, vao, moderngl.PATCHES, commands, chosen)
        else:
            commands = [(count, item.instances, first, 0, first_row) for first, count in runs]
            _draw_commands(self.gpu_scene, vao, moderngl.TRIANGLES, commands, chosen, together=True)

    def finish(self) -> None:
        self.culling.restore()
        if self.gpu_scene.samplers.used:
            # A sampler object left on a unit overrides whatever the next pass binds there (a
            # glTF's mipmapped one on AO's mip-less targets reads black).
            self.gpu_scene.ctx.clear_samplers()


def _patch_commands(first: int, count: int, patches_per_draw: int | None, row: int) -> list[tuple]:
    """Triangle patches (indices first .. first + count), split into chunks of whole patches
    where the renderer needs it (llvmpipe: passes/displacement.py); one command each."""
    if patches_per_draw is None:
        return [(count, 1, first, 0, row)]
    step = patches_per_draw * 3
    return [(min(step, count - start), 1, first + start, 0, row) for start in range(0, count, step)]


def _draw_commands(gpu_scene: GpuScene, vao, mode, commands: list[tuple], chosen=None, together: bool = False) -> None:
    """Indirect draws, one command at a time: llvmpipe's tessellation limit is per draw (and a
    multi-draw of patches is not known to be split). `together`: triangles, all the commands
    in one multi-draw call. With subroutine choices (`chosen`), each draw loads them first
    (gl/subroutines.py)."""
    data = np.array(commands, np.uint32).tobytes()
    first = gpu_scene.commands.write(data, COMMAND_BYTES)
    if together and chosen is None:
        vao.render_indirect(gpu_scene.commands.buffer, mode, count=len(commands), first=first)
        return
    for number in range(len(commands)):
        if chosen is None:
            vao.render_indirect(gpu_scene.commands.buffer, mode, count=1, first=first + number)
        else:
            subroutines.draw_indirect(vao, gpu_scene.commands.buffer, mode, first + number, chosen)


class _Blending:
    """Alpha blending ("over") without depth writes, for the blended parts of the lit image."""

    def __init__(self, ctx):
        self.ctx = ctx

    def __enter__(self):
        from OpenGL import GL

        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        GL.glDepthMask(GL.GL_FALSE)
        return self

    def __exit__(self, *exc):
        from OpenGL import GL

        GL.glDepthMask(GL.GL_TRUE)
        self.ctx.disable(moderngl.BLEND)
        return False


class _DoubleSided:
    """Back-face culling off for double-sided materials' parts, and clockwise front faces for
    mirrored instances; back to the pass' state after."""

    def __init__(self, gpu_scene: GpuScene, two_sided_displaced: bool = False):
        self.ctx = None
        self.pass_culls = False
        self.culling = False
        self.mirrored = False
        if two_sided_displaced or any(b.material.surface.double_sided or b.mirrored for b in gpu_scene.batches):
            from OpenGL import GL

            self.ctx = gpu_scene.ctx
            self.pass_culls = self.culling = bool(GL.glIsEnabled(GL.GL_CULL_FACE))

    def set_for(self, material: GpuMaterial, mirrored: bool = False, two_sided: bool = False) -> None:
        if self.ctx is None:
            return
        wanted = self.pass_culls and not (material.surface.double_sided or two_sided)
        if wanted != self.culling:
            (self.ctx.enable if wanted else self.ctx.disable)(moderngl.CULL_FACE)
            self.culling = wanted
        if mirrored != self.mirrored:
            self.ctx.front_face = "cw" if mirrored else "ccw"
            self.mirrored = mirrored

    def restore(self) -> None:
        if self.ctx is not None and self.culling != self.pass_culls:
            self.ctx.enable(moderngl.CULL_FACE)
            self.culling = self.pass_culls
        if self.ctx is not None and self.mirrored:
            self.ctx.front_face = "ccw"
            self.mirrored = False


def parallax_shell_uniforms(heights, displacement: float) -> dict:
    """Where the parallax shell lies (`heights`: the map's passes.parallax.HeightRange): in world
    units along the normal (the vertex shaders), and as a height in the slab measured from its
    bottom (the march: with a negative displacement height 1 is the lowest point, so the march
    reads 1 - height); and the field's highest point in the slab, where relief shadows' rays end."""
    positive = displacement >= 0.0
    return {"u_parallax_shell_offset": displacement * heights.mean,
            "u_parallax_shell": heights.mean if positive else 1.0 - heights.mean,
            "u_parallax_top": heights.high if positive else 1.0 - heights.low}


def part_uniforms(part: GpuPart, displacement: float) -> dict:
    """A part's uniforms: its material's, and its displacement (0 for plain draws). The model
    and normal matrices are per-instance attributes."""
    uniforms = dict(part.material.uniforms)
    uniforms.update({
        "u_displacement": displacement,
        "u_cull_margin": abs(displacement),
        "u_max_displacement": abs(displacement),
        "u_height_texels_per_unit": part.height_texels_per_unit,
        "u_parallax_height": PARALLAX_HEIGHT_UNIT,
        "u_parallax_slope": PARALLAX_SLOPE_UNIT,
    })
    if displacement != 0.0:
        uniforms.update(part.uv_domain_uniforms)
    return uniforms
