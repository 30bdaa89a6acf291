"""Users' techniques: written outside tessera, registered after the built-ins.

Three ways in, all loaded before the command line is parsed (so their flags exist):

- `--technique-path DIR` (any number of times) and `TESSERA_TECHNIQUE_PATH` (folders separated
  by os.pathsep): DIR is a technique folder when it holds `DIR/<DIR's name>.py` (the module, its
  GLSL beside it), else every sub-folder of DIR that is one is loaded, in name order;
- installed packages: the `tessera.techniques` entry-point group, each entry a Technique
  subclass (or a module with `TECHNIQUE`), e.g. in pyproject.toml:
  `[project.entry-points."tessera.techniques"] fog = "tessera_fog:Fog"`.

A module names its technique `TECHNIQUE = MyTechnique`. Its shader folder defaults to the
module's own folder. Anything wrong -- the module does not import, the declaration is bad, a
listed GLSL file is missing, a hook function is not defined -- is one TesseraError naming the
file and line. `reload_changed` re-imports a module whose file changed (the viewer's hot reload);
the caller keeps the last good version when the new one fails.
"""

from __future__ import annotations

import importlib.util
import inspect
import itertools
import os
import re
import sys
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from tessera.errors import TesseraError
from tessera.gl.programs import function_definitions
from tessera.passes import registry
from tessera.passes.technique import HOOK_STAGES, Technique

ENV = "TESSERA_TECHNIQUE_PATH"
ENTRY_POINT_GROUP = "tessera.techniques"
_module_numbers = itertools.count(1)


@dataclass
class Source:
    """Where a user's technique came from: `where` is what messages name (its module file, or
    the entry point), `module_file` what a reload watches (None: an installed package)."""

    where: str
    module_file: Path | None
    mtime: float = 0.0


def technique_folders(folder: Path) -> list[Path]:
    """The technique folders DIR stands for: itself, or its sub-folders that are one."""
    folder = Path(folder)
    if not folder.is_dir():
        raise TesseraError(str(folder), "--technique-path: no such folder")
    if (folder / f"{folder.name}.py").is_file():
        return [folder]
    found = sorted(child for child in folder.iterdir() if child.is_dir() and (child / f"{child.name}.py").is_file())
    if not found:
        raise TesseraError(str(folder), f"no technique here: expected {folder.name}.py in it, or sub-folders NAME with NAME.py")
    return found


def load_module_file(path: Path) -> type[Technique]:
    """Import a technique module from its file and check what it declares."""
    path = Path(path).resolve()
    name = f"tessera_user_technique_{path.stem}_{next(_module_numbers)}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # dataclasses and friends look their module up while it executes
    try:
        spec.loader.exec_module(module)
    except BaseException as exc:  # noqa: BLE001 - any failure of the user's code is its error, said in one line
        sys.modules.pop(name, None)
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise TesseraError(*_where_it_failed(exc, path)) from None
    technique = getattr(module, "TECHNIQUE", None)
    if technique is None:
        raise TesseraError(str(path), "defines no TECHNIQUE (set TECHNIQUE = the Technique subclass tessera should load)")
    return adopt(technique, path.parent, str(path))


@contextmanager
def blame(technique):
    """Run a user's technique code: an exception it raises (a bug in their module, not ours)
    becomes one TesseraError naming their file and line. Built-ins' exceptions pass as they are."""
    try:
        yield
    except (TesseraError, KeyboardInterrupt):
        raise
    except Exception as exc:
        source = registry.source(technique.name)
        if source is None or source.module_file is None:
            raise
        raise TesseraError(*_where_it_failed(exc, source.module_file)) from None


def _where_it_failed(exc: BaseException, path: Path) -> tuple[str, str]:
    """(file:line, reason) of an exception raised while importing `path`: a syntax error's own
    location, else the deepest frame in the user's file."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return f"{exc.filename}:{exc.lineno}", f"SyntaxError: {exc.msg}"
    path = Path(path).resolve()
    frames = [frame for frame in traceback.extract_tb(exc.__traceback__) if Path(frame.filename).resolve() == path]
    where = f"{path}:{frames[-1].lineno}" if frames else str(path)
    return where, f"{type(exc).__name__}: {exc}"


def adopt(technique, folder: Path | None, where: str) -> type[Technique]:
    """Check a user's technique class (TesseraError naming `where`:line) and give it its shader
    folder (the module's own, unless it names one)."""
    problem = registry.declaration_problem(technique)
    if problem:
        raise TesseraError(_declared_at(technique, where), problem)
    if technique.shader_dir is None and folder is not None:
        technique.shader_dir = folder
    if technique.shader_dir is not None:
        technique.shader_dir = Path(technique.shader_dir).resolve()
    check_shaders(technique, where)
    return technique


def check_shaders(technique, where: str) -> None:
    """Every stage named is one, every GLSL file listed exists, every hook is defined in them."""
    folder = technique.shader_dir
    unknown = [stage for stage in technique.hooks if stage not in HOOK_STAGES]
    if unknown:
        raise TesseraError(_declared_at(technique, where, "hooks"),
                           f"unknown hook stage {unknown[0]!r}; the stages are {', '.join(HOOK_STAGES)}")
    if folder is None:
        return  # the package's shader folder: checked when the lit pass is composed
    defined: dict[str, Path] = {}
    for name in [*technique.lit_files, *(v.lit_file for v in technique.views if v.lit_file)]:
        path = folder / name
        if not path.is_file():
            raise TesseraError(_declared_at(technique, where, "lit_files"), f"{path}: no such GLSL file")
        for function in function_definitions(path.read_text(encoding="utf-8", errors="replace")):
            defined.setdefault(function, path)
    wanted = [(stage, name) for stage in technique.hooks for name in technique.hook_names(stage)]
    wanted += [("view " + v.name, v.lit_hook) for v in technique.views if v.lit_hook]
    for stage, name in wanted:
        if name not in defined:
            files = ", ".join(str(folder / f) for f in technique.lit_files) or "no lit_files"
            raise TesseraError(_declared_at(technique, where, "hooks"),
                               f"the {stage!r} hook names {name}(), which {files} does not define")


def _declared_at(technique, where: str, attribute: str | None = None) -> str:
    """`where`:line of the class statement (or of `attribute` in it), when the source is there."""
    try:
        lines, first = inspect.getsourcelines(technique)
    except (OSError, TypeError):
        return where
    if attribute:
        for offset, line in enumerate(lines):
            if re.match(rf"\s*{attribute}\s*=", line):
                return f"{where}:{first + offset}"
    return f"{where}:{first}"


def load_folder(folder: Path) -> list[tuple[type[Technique], Source]]:
    loaded = []
    for technique_folder in technique_folders(folder):
        module_file = (technique_folder / f"{technique_folder.name}.py").resolve()
        loaded.append((load_module_file(module_file), Source(str(module_file), module_file, _mtime(module_file))))
    return loaded


def load_entry_points() -> list[tuple[type[Technique], Source]]:
    from importlib.metadata import entry_points

    loaded = []
    for entry in entry_points(group=ENTRY_POINT_GROUP):
        where = f"entry point {entry.name} = {entry.value}"
        try:
            target = entry.load()
        except Exception as exc:  # noqa: BLE001 - the package's failure, in one line
            raise TesseraError(where, f"{type(exc).__name__}: {exc}") from None
        technique = getattr(target, "TECHNIQUE", target)
        module_file = inspect.getsourcefile(technique) if inspect.isclass(technique) else None
        folder = Path(module_file).parent if module_file else None
        loaded.append((adopt(technique, folder, module_file or where), Source(where, None)))
    return loaded


def search_path(paths: list[str] | tuple[str, ...] = ()) -> list[Path]:
    """The folders to load: TESSERA_TECHNIQUE_PATH's, then the --technique-path ones."""
    from_env = [p for p in os.environ.get(ENV, "").split(os.pathsep) if p]
    return [Path(p) for p in (*from_env, *paths)]


def load(paths: list[str] | tuple[str, ...] = (), entry_points: bool = True) -> list[str]:
    """Register every user technique found; returns their names in the order registered."""
    names = []
    found = load_entry_points() if entry_points else []
    for folder in search_path(paths):
        found += load_folder(folder)
    for technique, source in found:
        if source.module_file is not None and registry.source(technique.name) is not None \
                and registry.source(technique.name).module_file == source.module_file:
            continue  # the same folder twice (the variable and the flag)
        registry.register(technique, source)
        names.append(technique.name)
    return names


def changed() -> list[str]:
    """User techniques whose module file changed since it was loaded."""
    return [name for name in registry.user_names()
            if (source := registry.source(name)).module_file is not None and _mtime(source.module_file) != source.mtime]


def reload(name: str) -> type[Technique]:
    """Import technique `name`'s module again and put the new class in its place (TesseraError,
    the registry untouched, when the new version fails)."""
    source = registry.source(name)
    mtime = _mtime(source.module_file)
    source.mtime = mtime  # the same broken edit is not retried every poll
    technique = load_module_file(source.module_file)
    if technique.name != name:
        raise TesseraError(str(source.module_file), f"the technique was renamed from {name!r} to {technique.name!r}: "
                           "restart tessera to load it under its new name")
    registry.replace(technique, Source(source.where, source.module_file, mtime))
    return technique


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime_ns
    except OSError:
        return -1.0
