"""Failure modes a user meets, without GL: each ends in one clear line and exit 2, and never
costs the user a file.

- output paths that cannot be written (missing folder, a file where a folder should be, a
  folder where the file should be, a read-only folder) for render, bench --out/--csv,
  bench --soak --out, report -o and bake --out, refused before any work or GL;
- a disk that fills up while results are written: the earlier file stays intact and no
  temporary file is left behind, for the writers (PNG, text, bench JSON/CSV), report and bake;
- a renderer below OpenGL 4.3 or without tessellation, and one without the texture
  compression extensions a DDS file needs (capabilities simulated; the real-driver versions
  of these are in tests/gl/test_failure_modes_gl.py);
- no display for the window commands.
"""

from __future__ import annotations

import dataclasses
import errno
import hashlib
import json
import os
from pathlib import Path
from types import SimpleNamespace

import pytest

from test_bench_schema import sample_document
from test_dds import make_dds

from tessera.cli import main
from tessera.errors import TesseraError

BOX_SCENE = 'format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n'


@pytest.fixture
def no_gl(monkeypatch):
    """These refusals must come before any GL context is made."""
    import tessera.gl.context as context

    def refuse(*_, **__):
        raise AssertionError("reached GL context creation")

    monkeypatch.setattr(context, "create_headless", refuse)


def snapshot(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in sorted(folder.rglob("*"))}


def one_line(err: str) -> str:
    lines = err.splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def results_file(folder: Path) -> Path:
    from tessera.bench.schema import dumps

    path = folder / "results.json"
    path.write_text(dumps(sample_document()))
    return path


# --------------------------------------------------------------------------------------------
# Output paths that cannot be written

def _command(kind: str, out: Path, folder: Path) -> list[str]:
    scene = folder / "box.toml"
    scene.write_text(BOX_SCENE)
    return {
        "render": ["render", "--scene", str(scene), "--size", "32x18", "--out", str(out)],
        "bench-out": ["bench", "--scene", str(scene), "--size", "32x18", "--frames", "1", "--out", str(out)],
        "bench-csv": ["bench", "--scene", str(scene), "--size", "32x18", "--frames", "1", "--csv", str(out)],
        "soak-out": ["bench", "--scene", str(scene), "--size", "32x18", "--soak", "1", "--out", str(out)],
        "report": ["report", str(results_file(folder)), "-o", str(out)],
        "bake": ["bake", "--out", str(out)],
    }[kind]


SUFFIX = {"render": ".png", "bench-out": ".json", "bench-csv": ".csv", "soak-out": ".json", "report": ".html",
          "bake": ""}
COMMANDS = sorted(SUFFIX)


def _unwritable(problem: str, folder: Path, suffix: str) -> Path:
    if problem == "missing-folder":
        return folder / "no" / "such" / f"out{suffix}"
    if problem == "parent-is-a-file":
        (folder / "plain").write_text("a file, not a folder")
        return folder / "plain" / f"out{suffix}"
    if problem == "is-a-folder":
        (folder / f"out{suffix}").mkdir()
        (folder / f"out{suffix}" / "keep.txt").write_text("user file")
        return folder / f"out{suffix}"
    raise AssertionError(problem)


# bake creates a missing --out folder (and its parents), so that one is not a failure for it
UNWRITABLE = [(kind, problem) for kind in COMMANDS for problem in ("missing-folder", "parent-is-a-file", "is-a-folder")
              if (kind, problem) != ("bake", "missing-folder")]


@pytest.mark.parametrize("kind, problem", UNWRITABLE)
def test_unwritable_output_is_refused_before_any_work(kind, problem, tmp_path, capsys, no_gl):
    out = _unwritable(problem, tmp_path, SUFFIX[kind])
    argv = _command(kind, out, tmp_path)
    before = snapshot(tmp_path)
    assert main(argv) == 2
    line = one_line(capsys.readouterr().err)
    assert str(out) in line or out.name in line, line
    assert snapshot(tmp_path) == before, "nothing written, nothing removed"


@pytest.fixture
def readonly_folder(tmp_path):
    """A folder this user cannot write to: chmod 0555 normally; for root, who writes through
    any mode bits, /proc/self (its entries cannot be created by anyone)."""
    if os.geteuid() == 0:
        yield Path("/proc/self")
        return
    folder = tmp_path / "readonly"
    folder.mkdir()
    folder.chmod(0o555)
    yield folder
    folder.chmod(0o755)


@pytest.mark.parametrize("kind", COMMANDS)
def test_read_only_folder_is_refused_in_one_line(kind, tmp_path, readonly_folder, capsys, no_gl):
    assert not os.access(readonly_folder, os.W_OK)
    out = readonly_folder / f"tessera-out{SUFFIX[kind]}"
    argv = _command(kind, out, tmp_path)
    before = snapshot(tmp_path)
    assert main(argv) == 2
    line = one_line(capsys.readouterr().err)
    assert str(out) in line and "cannot" in line, line
    assert not out.exists() and snapshot(tmp_path) == before


# --------------------------------------------------------------------------------------------
# Disk full while writing results


@pytest.fixture
def disk_full(monkeypatch):
    """The data is written (part of it reaches the temporary file), then the device is full."""
    import tessera.io

    state = SimpleNamespace(calls=0, fail_at=1)
    real_fdopen = os.fdopen

    class FullDisk:
        def __init__(self, handle):
            self.handle = handle

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.handle.close()
            return False

        def write(self, data):
            state.calls += 1
            if state.calls >= state.fail_at:
                self.handle.write(data[: len(data) // 2])
                self.handle.flush()
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return self.handle.write(data)

        def __getattr__(self, name):
            return getattr(self.handle, name)

    monkeypatch.setattr(tessera.io.os, "fdopen", lambda fd, *a, **k: FullDisk(real_fdopen(fd, *a, **k)))
    return state


def _assert_no_temporaries(folder: Path) -> None:
    leftovers = [p.name for p in folder.rglob("*") if p.name.endswith((".tmp", ".baking"))]
    assert not leftovers, leftovers


@pytest.mark.parametrize("writer", ["atomic_write", "write_png", "write_text"])
def test_disk_full_keeps_the_old_file_and_leaves_no_temporary(writer, tmp_path, disk_full):
    import numpy as np

    import tessera.io

    target = tmp_path / "result.out"
    target.write_bytes(b"the complete earlier result")
    data = {"atomic_write": b"x" * 100_000, "write_png": np.zeros((64, 64, 3), np.uint8),
            "write_text": "y" * 100_000}[writer]
    with pytest.raises(TesseraError) as caught:
        getattr(tessera.io, writer)(target, data)
    assert str(caught.value).startswith(str(target)) and "No space left on device" in str(caught.value)
    assert "\n" not in str(caught.value)
    assert target.read_bytes() == b"the complete earlier result"
    _assert_no_temporaries(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.out"]


def test_disk_full_on_a_new_file_leaves_nothing(tmp_path, disk_full):
    from tessera.io import write_text

    with pytest.raises(TesseraError):
        write_text(tmp_path / "new.json", "{}" * 1000)
    assert list(tmp_path.iterdir()) == []


def test_bench_results_on_a_full_disk_keep_the_earlier_files(tmp_path, disk_full):
    """The writer `tessera bench` uses: JSON then CSV, each all or nothing."""
    from tessera.commands.bench import _write_outputs

    out, csv = tmp_path / "r.json", tmp_path / "r.csv"
    out.write_text("earlier json")
    csv.write_text("earlier csv")
    disk_full.fail_at = 2  # the JSON goes through, the CSV hits the full disk
    with pytest.raises(TesseraError, match=r"r\.csv: cannot write: No space left on device"):
        _write_outputs(SimpleNamespace(out=str(out), csv=str(csv)), sample_document())
    assert json.loads(out.read_text())["schema"] == sample_document()["schema"]  # complete, new
    assert csv.read_text() == "earlier csv"
    _assert_no_temporaries(tmp_path)


def test_report_on_a_full_disk_is_one_line_and_keeps_the_old_report(tmp_path, capsys, disk_full):
    results = results_file(tmp_path)
    out = tmp_path / "report.html"
    out.write_text("the earlier report")
    before = snapshot(tmp_path)
    assert main(["report", str(results), "-o", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert str(out) in line and "No space left on device" in line
    assert snapshot(tmp_path) == before
    _assert_no_temporaries(tmp_path)


def test_bake_on_a_full_disk_keeps_the_earlier_bake_complete(tmp_path, capsys, monkeypatch):
    """A bake dies part-way (disk full on its fourth file): the earlier bake is untouched and
    still counts as complete; no staging folder is left."""
    from tessera.assets.bake.default_scene import bake_stamp, is_complete

    import tessera.io

    target = tmp_path / "bake"
    assert main(["bake", "--out", str(target)]) == 0
    capsys.readouterr()
    before = snapshot(tmp_path)
    real_replace, calls = os.replace, []

    def full_after_three(source, destination, *args, **kwargs):
        calls.append(destination)
        if len(calls) == 4:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_replace(source, destination, *args, **kwargs)

    monkeypatch.setattr(tessera.io.os, "replace", full_after_three)
    assert main(["bake", "--force", "--out", str(target)]) == 2
    monkeypatch.undo()
    line = one_line(capsys.readouterr().err)
    assert "No space left on device" in line
    assert snapshot(tmp_path) == before and is_complete(target, bake_stamp())
    _assert_no_temporaries(tmp_path)


# --------------------------------------------------------------------------------------------
# Renderer capabilities (simulated; see tests/gl for the real driver with the version override)


def _caps(**changes):
    from tessera.gl.context import Capabilities, REPORTED_EXTENSIONS

    base = Capabilities(vendor="Mesa", renderer="llvmpipe (test)", gl_version="4.5 (Core Profile) Mesa",
                        version_code=450, glsl_version="4.50", context_kind="headless-egl", driver="llvmpipe", software=True,
                        max_tess_gen_level=64, max_patch_vertices=32, max_texture_size=16384, max_samples=8,
                        extensions={key: True for key in REPORTED_EXTENSIONS})
    return dataclasses.replace(base, **changes)


@pytest.mark.parametrize("version, code, tessellation, missing", [
    ("3.3 (Core Profile) Mesa", 330, False, "OpenGL 4.3 core and tessellation shaders"),
    ("3.3 (Core Profile) Mesa", 330, True, "OpenGL 4.3 core"),
    ("4.1 (Core Profile) Mesa", 410, True, "OpenGL 4.3 core"),
])
def test_old_gl_or_no_tessellation_is_one_line_naming_what_is_missing(version, code, tessellation, missing):
    from tessera.gl.context import require_capabilities

    extensions = dict(_caps().extensions, tessellation=tessellation)
    with pytest.raises(TesseraError) as caught:
        require_capabilities(_caps(gl_version=version, version_code=code, extensions=extensions))
    message = caught.value.one_line()
    assert message.startswith("llvmpipe (test): tessera needs " + missing + ";")
    assert f"offers OpenGL {version}" in message


def test_gl_43_with_tessellation_is_accepted():
    from tessera.gl.context import require_capabilities

    require_capabilities(_caps(version_code=430))


DXGI = {"BC1": 71, "BC3_SRGB": 78, "BC4": 80, "BC5": 83, "BC6H": 95, "BC7_SRGB": 99, "RGBA8": 28}


def _dds_texture(fmt: str):
    from tessera.assets.dds import parse_dds

    unit = 8 if fmt in ("BC1", "BC4") else 4 if fmt == "RGBA8" else 16
    data = make_dds(8, 8, dxgi=DXGI[fmt], unit=unit, compressed=fmt != "RGBA8")
    texture = parse_dds(data, f"{fmt.lower()}.dds")
    assert texture.pixel_format.name == fmt
    return texture


@pytest.mark.parametrize("fmt, extension", [("BC1", "s3tc"), ("BC3_SRGB", "s3tc"), ("BC4", "rgtc"), ("BC5", "rgtc"),
                                            ("BC6H", "bptc"), ("BC7_SRGB", "bptc")])
def test_missing_compressed_format_support_names_the_file_and_extension(fmt, extension):
    """Refused from the capabilities alone, before any GL call (the fake context has no GL)."""
    from tessera.gl.textures import upload_dds

    extensions = dict(_caps().extensions, **{extension: False})
    fake = SimpleNamespace(caps=_caps(extensions=extensions))
    with pytest.raises(TesseraError) as caught:
        upload_dds(fake, _dds_texture(fmt))
    message = caught.value.one_line()
    assert message.startswith(f"{fmt.lower()}.dds: {fmt} needs the {extension.upper()} texture compression extension")
    assert "llvmpipe (test) does not offer" in message


def test_uncompressed_formats_need_no_extension():
    from tessera.gl.textures import _check_supported

    texture = _dds_texture("RGBA8")
    fake = SimpleNamespace(caps=_caps(extensions={key: False for key in _caps().extensions}))
    _check_supported(fake, texture.name, texture.pixel_format, 8, 8)  # no error


# --------------------------------------------------------------------------------------------
# No display


@pytest.mark.parametrize("argv", [["view", "--frames", "1"], ["bench", "--window", "--frames", "1"]])
def test_window_commands_without_a_display_point_to_headless(argv, tmp_path, capsys, monkeypatch, no_gl):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    scene = tmp_path / "box.toml"
    scene.write_text(BOX_SCENE)
    assert main([*argv, "--scene", str(scene), "--size", "32x18"]) == 2
    line = one_line(capsys.readouterr().err)
    assert "no display" in line and "tessera render" in line
