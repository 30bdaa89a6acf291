"""GLSL subroutine uniforms of the fragment stage, set for each draw (`--dispatch subroutines`).

moderngl dropped subroutines in 5.10 (`Program.subroutines` is always empty and
`VertexArray.subroutines` sets nothing), so this module asks GL itself through PyOpenGL. GL
forgets a program's subroutine choices whenever the program is made current (the specification
leaves them undefined after every glUseProgram, and moderngl makes the program current in every
render call), so the choices cannot be set once and left: `draw_indirect` makes the program
current, loads the choices, then draws -- moderngl's `render_indirect` with one call between.
"""

from __future__ import annotations

import ctypes

import numpy as np

GL_FRAGMENT_SHADER = 0x8B30
GL_ACTIVE_SUBROUTINE_UNIFORM_LOCATIONS = 0x8E47
GL_DRAW_INDIRECT_BUFFER = 0x8F3F
GL_UNSIGNED_INT = 0x1405
COMMAND_BYTES = 20  # DrawElementsIndirectCommand: five uint32

# (id(program), choices) -> (program, the uint32 array glUniformSubroutinesuiv takes); the
# program is kept so its id is not reused while the entry stands (a rebuilt program is a new one).
_indices: dict = {}


def _gl():
    from OpenGL import GL  # imported for the context's platform by tessera.gl.debug already

    return GL


def indices(program, choices: tuple[tuple[str, str], ...]) -> np.ndarray:
    """The array of subroutine indices by uniform location for `choices` ((uniform name,
    function name) pairs naming every active subroutine uniform of the fragment stage), made
    once per program and choice. A uniform the compiler dropped (its hook never reached) takes
    nothing; one left unnamed is an error (GL would pick an arbitrary function)."""
    key = (id(program), choices)
    found = _indices.get(key)
    if found is not None and found[0] is program:
        return found[1]
    gl = _gl()
    count = ctypes.c_int(0)
    gl.glGetProgramStageiv(program.glo, GL_FRAGMENT_SHADER, GL_ACTIVE_SUBROUTINE_UNIFORM_LOCATIONS, ctypes.byref(count))
    array = np.full(count.value, 0xFFFFFFFF, np.uint32)
    for uniform, function in choices:
        location = gl.glGetSubroutineUniformLocation(program.glo, GL_FRAGMENT_SHADER, uniform.encode())
        if location < 0:
            continue
        index = gl.glGetSubroutineIndex(program.glo, GL_FRAGMENT_SHADER, function.encode())
        assert index != 0xFFFFFFFF, f"no subroutine {function} for {uniform}"
        array[location] = index
    assert not (array == 0xFFFFFFFF).any(), f"subroutine uniforms without a choice: {choices}"
    _indices[key] = (program, array)
    return array


def draw_indirect(vao, buffer, mode: int, first: int, chosen: np.ndarray) -> None:
    """vao.render_indirect(buffer, mode, count=1, first=first) with the subroutine choices
    loaded between making the program current and drawing."""
    gl = _gl()
    gl.glUseProgram(vao.program.glo)
    if len(chosen):
        gl.glUniformSubroutinesuiv(GL_FRAGMENT_SHADER, len(chosen), chosen)
    gl.glBindVertexArray(vao.glo)
    gl.glBindBuffer(GL_DRAW_INDIRECT_BUFFER, buffer.glo)
    gl.glMultiDrawElementsIndirect(mode, GL_UNSIGNED_INT, ctypes.c_void_p(first * COMMAND_BYTES), 1, COMMAND_BYTES)
