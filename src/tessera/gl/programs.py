"""The shader pipeline: stage files, `#include`, injected `#define`s, a cache, hot reload.

Each technique keeps one GLSL file per stage under `shaders/<technique>/` (.vert .tesc .tese
.geom .frag); shared code lives in `shaders/common/` and is pulled in with `#include "file"`.
We expand includes ourselves and keep a line map from the expanded text back to the real file
and line, because drivers disagree on what `#line`'s source-string number means (Mesa ignores
it). A driver message such as `0:57(3): error: ...` is rewritten as
`shaders/common/lighting.glsl:42: error: ...`.

Generated includes: `#include <name>` pulls in lines the program's builder generated (the lit
pass' `<techniques>`: each technique's files and the calls of its hooks, passes/lighting.py).
A generated line carries its origin, a real file and line (or "where function F is defined", found
in the files expanded so far), so an error in generated code names a file the user wrote.

Hot reload: `ProgramLibrary.reload_changed()` rebuilds every program one of whose files (stage
or included) changed on disk. If the new source fails, the error is kept on the program and
logged, and the last good GL program stays in use.
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field
from pathlib import Path

from tessera.errors import TesseraError

log = logging.getLogger("tessera.shaders")

SHADER_ROOT = Path(__file__).resolve().parent.parent / "shaders"

# File extension -> moderngl keyword argument, in pipeline order.
STAGES = {
    ".vert": "vertex_shader",
    ".tesc": "tess_control_shader",
    ".tese": "tess_evaluation_shader",
    ".geom": "geometry_shader",
    ".frag": "fragment_shader",
}

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$')
_GENERATED_INCLUDE = re.compile(r'^\s*#\s*include\s+<([^>]+)>\s*(//.*)?$')
# A function's definition (or prototype): a type, its name, "(" -- not a call after `return`.
_FUNCTION = re.compile(r"^\s*(?!(?:return|else|if|for|while|switch)\b)(?:[A-Za-z_]\w*\s+)+([A-Za-z_]\w*)\s*\(")
_VERSION = re.compile(r"^\s*#\s*version\b")
# Driver message locations: Mesa `0:12(5):`, glslang/AMD/Intel `ERROR: 0:12:`, NVIDIA `0(12) :`.
_LOCATION = re.compile(r"^(?P<pre>\s*(?:ERROR:|WARNING:)?\s*)(?P<src>\d+)(?::(?P<l1>\d+)(?:\(\d+\))?|\((?P<l2>\d+)\))\s*:\s*(?P<msg>.*)$")


@dataclass(frozen=True)
class GeneratedLine:
    """One line of a generated include: its text, and where an error in it should point: a
    (file, line), or ("function", NAME, FILE) for the line defining NAME in the files expanded
    so far (FILE, line 1, when none defines it)."""

    text: str
    origin: tuple


@dataclass
class ExpandedSource:
    """A stage's full source and, per output line, the (file, line) it came from."""

    text: str
    line_map: list[tuple[Path, int]]
    dependencies: set[Path]

    def locate(self, line: int) -> tuple[Path, int] | None:
        if 1 <= line <= len(self.line_map):
            return self.line_map[line - 1]
        return None


def display_path(path: Path) -> str:
    """`shaders/common/lighting.glsl` for package shaders, the path as given for the user's."""
    try:
        return str(path.relative_to(SHADER_ROOT.parent))
    except ValueError:
        return str(path)


def format_defines(defines: dict[str, object]) -> list[str]:
    lines = []
    for name, value in sorted(defines.items()):
        if value is False or value is None:
            continue
        lines.append(f"#define {name}" if value is True else f"#define {name} {value}")
    return lines


def function_definitions(text: str) -> dict[str, int]:
    """Function name -> the line (1-based) defining it, in GLSL source text."""
    found: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        match = _FUNCTION.match(line)
        if match and not line.rstrip().endswith(";"):
            found.setdefault(match.group(1), number)
    return found


def resolve_include(name: str, including_file: Path, search_path: list[Path]) -> Path:
    for directory in [including_file.parent, *search_path]:
        candidate = (directory / name).resolve()
        if candidate.is_file():
            return candidate
    raise TesseraError(display_path(including_file), f'#include "{name}": not found in {including_file.parent} '
                       f"or the search path ({', '.join(str(p) for p in search_path)})")


def expand(path: Path, search_path: list[Path], defines: dict[str, object] | None = None,
           generated: dict[str, tuple[GeneratedLine, ...]] | None = None) -> ExpandedSource:
    """Expand a stage file: `#version` first, then our `#define`s, then the body with includes
    (`#include <name>`: the lines `generated[name]`, their includes expanded in turn).

    Each file is included at most once per stage (like `#pragma once`), which also makes include
    cycles harmless; a file including itself through a chain is reported as a cycle anyway
    because it is almost always a mistake.
    """
    path = Path(path).resolve()
    out_lines: list[str] = []
    line_map: list[tuple[Path, int]] = []
    included: set[Path] = set()
    dependencies: set[Path] = set()
    definitions: dict[str, tuple[Path, int]] = {}  # function name -> where it is defined

    def emit(text: str, origin: tuple[Path, int]) -> None:
        out_lines.append(text)
        line_map.append(origin)

    def walk_generated(name: str, file: Path, number: int, stack: tuple[Path, ...]) -> None:
        lines = (generated or {}).get(name)
        if lines is None:
            raise TesseraError(f"{display_path(file)}:{number}", f"#include <{name}>: nothing was generated under that name")
        for line in lines:
            origin = line.origin
            if origin and origin[0] == "function":
                origin = definitions.get(origin[1], (Path(origin[2]), 1))
            match = _INCLUDE.match(line.text)
            if match:
                walk(resolve_include(match.group(1), Path(origin[0]), search_path), stack, False)
            else:
                emit(line.text, origin)

    def walk(file: Path, stack: tuple[Path, ...], is_root: bool) -> None:
        if file in stack:
            chain = " -> ".join(display_path(p) for p in (*stack, file))
            raise TesseraError(display_path(file), f"#include cycle: {chain}")
        if file in included:
            return
        included.add(file)
        dependencies.add(file)
        try:
            lines = file.read_text(encoding="utf-8").splitlines()
        except (OSError, UnicodeDecodeError) as exc:
            raise TesseraError(display_path(file), f"cannot read shader: {exc}") from None
        for number, text in enumerate(lines, start=1):
            if is_root and _VERSION.match(text) and not out_lines:
                emit(text, (file, number))
                for define in format_defines(defines or {}):
                    emit(define, (file, number))
                continue
            match = _INCLUDE.match(text)
            if match:
                walk(resolve_include(match.group(1), file, search_path), (*stack, file), False)
                continue
            match = _GENERATED_INCLUDE.match(text)
            if match:
                walk_generated(match.group(1), file, number, (*stack, file))
                continue
            emit(text, (file, number))
        for name, number in function_definitions("\n".join(lines)).items():
            definitions.setdefault(name, (file, number))

    walk(path, (), True)
    if not out_lines or not _VERSION.match(out_lines[0]):
        raise TesseraError(display_path(path), "line 1: a stage file must start with #version")
    return ExpandedSource("\n".join(out_lines) + "\n", line_map, dependencies)


def map_driver_log(log_text: str, sources: dict[str, ExpandedSource]) -> list[str]:
    """Rewrite a driver's compile/link log so each message names the real file and line.

    `log_text` is moderngl's message: sections headed by the stage keyword and a rule of `=`.
    """
    messages: list[str] = []
    stage = None
    for raw in log_text.splitlines():
        line = raw.strip()
        if not line or set(line) == {"="} or line.startswith("GLSL Compiler failed") or line.startswith("GLSL Linker failed"):
            continue
        if line in sources or line == "Program":
            stage = line
            continue
        match = _LOCATION.match(line)
        source = sources.get(stage) if stage else None
        if match and source:
            number = int(match.group("l1") or match.group("l2"))
            origin = source.locate(number)
            if origin:
                messages.append(f"{display_path(origin[0])}:{origin[1]}: {match.group('msg')}")
                continue
        messages.append(f"{stage}: {line}" if stage and stage != "Program" else f"link: {line}")
    return messages


@dataclass
class ShaderProgram:
    """A program that survives hot reload: always use `.program` at draw time.

    `generation` increases on every successful rebuild so owners of vertex arrays (which are
    tied to one GL program) know when to recreate them. `error` holds the last failed rebuild's
    messages while the last good program keeps rendering.
    """

    name: str
    stage_files: dict[str, Path]
    defines: dict[str, object]
    generated: dict = field(default_factory=dict)  # name -> GeneratedLine tuple (`#include <name>`)
    program: object = None
    generation: int = 0
    error: str | None = None
    dependencies: dict[Path, float] = field(default_factory=dict)


class ProgramLibrary:
    """Builds and caches programs by (stage files, defines); reloads them when files change."""

    def __init__(self, ctx, search_path: list[Path] | None = None, label_objects: bool = True):
        self.ctx = ctx
        self.search_path = [Path(p).resolve() for p in (search_path or [])] + [SHADER_ROOT, SHADER_ROOT / "common"]
        self.label_objects = label_objects
        self._cache: dict[tuple, ShaderProgram] = {}
        self._stage_files: dict[tuple, dict[str, Path]] = {}
        self._memo: dict = {}

    def memo(self, key, make):
        """What a builder derives from files (the lit pass' composition), made once per key; a
        forced reload makes it again."""
        if key not in self._memo:
            self._memo[key] = make()
        return self._memo[key]

    def stage_files(self, technique: str, role: str | None = None, stages: tuple[str, ...] | None = None) -> dict[str, Path]:
        """Find `shaders/<technique>/<role>.<stage>` files (role defaults to the technique).

        Passes ask for their files every frame; the answer is looked up on disk once (a
        forced reload looks again) and handed out as a fresh dict the caller may extend."""
        key = (technique, role, stages)
        if key not in self._stage_files:
            self._stage_files[key] = self._find_stage_files(technique, role, stages)
        return dict(self._stage_files[key])

    def _find_stage_files(self, technique: str, role: str | None, stages: tuple[str, ...] | None) -> dict[str, Path]:
        role = role or technique
        directory = self._technique_dir(technique)
        found = {}
        for ext in STAGES:
            if stages is not None and ext[1:] not in stages:
                continue
            candidate = directory / f"{role}{ext}"
            if candidate.is_file():
                found[ext] = candidate
        if not found:
            raise TesseraError(display_path(directory), f"no stage files named {role}.{{vert,tesc,tese,geom,frag}}")
        return found

    def find_file(self, relative: str) -> Path:
        """A shader file by its path below shaders/ (`specular/specular.glsl`), looked up along
        the search path as includes are (TESSERA_SHADER_DIR overrides first)."""
        for root in self.search_path:
            candidate = root / relative
            if candidate.is_file():
                return candidate.resolve()
        raise TesseraError(display_path(SHADER_ROOT / relative), "shader file not found "
                           f"(searched {', '.join(str(p) for p in self.search_path)})")

    def _technique_dir(self, technique: str) -> Path:
        for root in self.search_path:
            if (root / technique).is_dir():
                return root / technique
        return SHADER_ROOT / technique

    def get(self, name: str, stage_files: dict[str, Path], defines: dict[str, object] | None = None,
            generated: dict | None = None) -> ShaderProgram:
        defines = dict(defines or {})
        generated = dict(generated or {})
        key = (tuple(sorted((ext, str(p)) for ext, p in stage_files.items())), tuple(format_defines(defines)),
               tuple(sorted(generated.items())))
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        shader = ShaderProgram(name, dict(stage_files), defines, generated)
        shader.program, shader.dependencies = self._build(shader)  # a failure here is the user's to fix
        self._label(shader)
        self._cache[key] = shader
        return shader

    def technique(self, technique: str, role: str | None = None, defines: dict[str, object] | None = None,
                  stages: tuple[str, ...] | None = None) -> ShaderProgram:
        files = self.stage_files(technique, role, stages)
        return self.get(f"{technique}/{role or technique}", files, defines)

    def _build(self, shader: ShaderProgram):
        sources = {STAGES[ext]: expand(path, self.search_path, shader.defines, shader.generated)
                   for ext, path in shader.stage_files.items()}
        dependencies = {}
        for source in sources.values():
            for dep in source.dependencies:
                dependencies[dep] = _mtime(dep)
        try:
            program = self.ctx.program(**{stage: src.text for stage, src in sources.items()})
        except Exception as exc:  # moderngl.Error carries the driver's log
            messages = list(dict.fromkeys(map_driver_log(str(exc), sources)))  # drivers repeat themselves
            # Each message already starts with its `file:line:`; the first is the one to fix.
            shown = "; ".join(messages[:3]) + (f" (+{len(messages) - 3} more)" if len(messages) > 3 else "")
            raise TesseraError(None if messages else shader.name, shown or str(exc)) from None
        return program, dependencies

    def _label(self, shader: ShaderProgram) -> None:
        if self.label_objects:
            from tessera.gl.debug import label

            label(shader.program, shader.name)

    def programs(self) -> list[ShaderProgram]:
        return list(self._cache.values())

    def reload_changed(self, force: bool = False) -> list[ShaderProgram]:
        """Rebuild programs whose files changed (all of them with `force`). Returns those rebuilt
        or failed; a failure leaves the old program in place and its messages in `.error`."""
        if force:
            self._stage_files.clear()  # a new override file (TESSERA_SHADER_DIR) is found again
            self._memo.clear()
        touched = []
        for shader in self._cache.values():
            if not force and all(_mtime(p) == t for p, t in shader.dependencies.items()):
                continue
            touched.append(shader)
            try:
                program, dependencies = self._build(shader)
            except TesseraError as exc:
                shader.error = exc.one_line()
                # Watch the files as they are now, so the same broken edit is not retried every frame.
                shader.dependencies = {p: _mtime(p) for p in shader.dependencies}
                log.error("shader reload failed, keeping the last good program: %s", shader.error)
                continue
            old, shader.program, shader.dependencies = shader.program, program, dependencies
            shader.generation += 1
            shader.error = None
            self._label(shader)
            if old is not None:
                old.release()
            log.info("reloaded %s", shader.name)
        return touched

    def errors(self) -> list[str]:
        return [s.error for s in self._cache.values() if s.error]

    def release(self) -> None:
        for shader in self._cache.values():
            if shader.program is not None:
                shader.program.release()
        self._cache.clear()


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime_ns
    except OSError:
        return -1.0
