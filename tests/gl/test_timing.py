"""Frame timers on a real context: both methods time sections, count the primitives that
tessellation generates, read results without losing frames, and leave no GL errors."""

import numpy as np
import pytest

from tessera.gl.targets import OffscreenTarget
from tessera.gl.timing import CpuFinishTimer, GpuTimerRing, choose_timer

VERT = """#version 430
in vec2 position;
void main() { gl_Position = vec4(position, 0.0, 1.0); }
"""
TESC = """#version 430
layout(vertices = 4) out;
uniform float level;
void main() {
    gl_out[gl_InvocationID].gl_Position = gl_in[gl_InvocationID].gl_Position;
    gl_TessLevelOuter[0] = level; gl_TessLevelOuter[1] = level;
    gl_TessLevelOuter[2] = level; gl_TessLevelOuter[3] = level;
    gl_TessLevelInner[0] = level; gl_TessLevelInner[1] = level;
}
"""
TESE = """#version 430
layout(quads, equal_spacing, ccw) in;
void main() {
    vec4 a = mix(gl_in[0].gl_Position, gl_in[1].gl_Position, gl_TessCoord.x);
    vec4 b = mix(gl_in[3].gl_Position, gl_in[2].gl_Position, gl_TessCoord.x);
    gl_Position = mix(a, b, gl_TessCoord.y);
}
"""
FRAG = """#version 430
out vec4 color;
void main() { color = vec4(1.0, 0.5, 0.25, 1.0); }
"""
PATCHES = 3


@pytest.fixture
def scene(gl):
    ctx = gl.ctx
    program = ctx.program(vertex_shader=VERT, tess_control_shader=TESC, tess_evaluation_shader=TESE,
                          fragment_shader=FRAG)
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype="f4")
    vbo = ctx.buffer(np.tile(corners, (PATCHES, 1)).tobytes())
    vao = ctx.vertex_array(program, [(vbo, "2f", "position")])
    target = OffscreenTarget(ctx, (64, 36), samples=0)

    def draw(level: float):
        target.use()
        program["level"] = level
        ctx.patch_vertices = 4
        vao.render(mode=ctx.PATCHES)

    yield draw
    for obj in (vao, vbo, program):
        obj.release()
    # moderngl remembers the bound framebuffer; releasing it while bound breaks the next one made.
    ctx.detect_framebuffer(0).use()
    target.release()


def frame(timer, draw, levels=(4.0, 2.0)):
    timer.begin_frame()
    with timer.section("shadow"):
        draw(levels[0])
    with timer.section("main"):
        draw(levels[1])
    timer.end_frame()


@pytest.mark.parametrize("cls", [CpuFinishTimer, GpuTimerRing])
def test_sections_time_and_count_tessellated_primitives(cls, gl, no_gl_errors, scene):
    timer = cls(gl)
    try:
        for _ in range(12):
            frame(timer, scene)
        records = timer.collect() + timer.drain()
    finally:
        timer.release()
    assert [r.index for r in records] == list(range(12))  # every frame, in order, none twice
    for record in records:
        # A quad patch at uniform level n becomes an n x n grid: 2 n^2 triangles.
        assert record.primitives == {"shadow": PATCHES * 2 * 16, "main": PATCHES * 2 * 4}
        assert set(record.passes_ms) == {"shadow", "main"}
        assert all(ms > 0.0 for ms in record.passes_ms.values())
        assert record.wait_ms >= 0.0
    assert timer.method in ("cpu-finish", "gpu-timer")


def test_ring_reads_without_stalling_and_reuses_queries(gl, no_gl_errors, scene):
    timer = GpuTimerRing(gl, frames_in_flight=2, depth=6)
    try:
        seen = []
        for _ in range(40):
            frame(timer, scene)
            seen.extend(timer.collect())
            assert len(timer.pending) <= timer.frames_in_flight + 1
        seen.extend(timer.drain())
        assert timer.stalls == 0
        assert [r.index for r in seen] == list(range(40))
        assert len(timer.pool.all) <= 16 * 2  # a bounded pool, not queries per frame
    finally:
        timer.release()


def test_cpu_finish_bills_heavier_work_to_its_section(gl, no_gl_errors, scene):
    timer = CpuFinishTimer(gl, count_primitives=False)
    try:
        for _ in range(5):
            frame(timer, scene, levels=(64.0, 1.0))
        records = timer.drain()
    finally:
        timer.release()
    shadow = sorted(r.passes_ms["shadow"] for r in records)[2]
    main = sorted(r.passes_ms["main"] for r in records)[2]
    assert shadow > main  # 3 x 8192 triangles against 3 x 2
    assert all(r.primitives == {} for r in records)


def test_llvmpipe_gets_the_cpu_finish_timer(gl):
    timer = choose_timer(gl)
    try:
        assert gl.caps.software
        assert isinstance(timer, CpuFinishTimer) and timer.method == "cpu-finish"
    finally:
        timer.release()
    forced = choose_timer(gl, "gpu-timer")
    assert isinstance(forced, GpuTimerRing)
    forced.release()


def test_nested_sections_are_a_bug(gl, scene):
    timer = CpuFinishTimer(gl)
    try:
        timer.begin_frame()
        with pytest.raises(AssertionError):
            with timer.section("main"):
                with timer.section("shadow"):
                    pass
    finally:
        timer.release()
