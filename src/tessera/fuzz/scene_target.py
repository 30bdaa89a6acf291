"""Atheris target for the scene-file parser: any text may fail with TesseraError, nothing else.

Run: `python -m tessera.fuzz.scene_target -max_total_time=60 [SEED_FOLDER ...]` (libFuzzer's
flags pass through; `-atheris_runs=N` for a fixed count). A folder holding a baked scene.toml
is a good seed. Nothing is written to disk: `parse_scene_text` parses from memory and, with
file checks on, only asks whether names under a folder that does not exist are files.

A parse that succeeds must survive the round trip: written back with `scene_to_toml` and read
again it gives the same scene (paths compared after normalisation), so the writer and the
reader agree on every value the reader accepts.
"""

from __future__ import annotations

import os
from dataclasses import replace

from tessera.errors import TesseraError

FUZZ_SCENE = "/nonexistent-tessera-fuzz/scene.toml"


def fuzz_one(data: bytes) -> None:
    from tessera.scene.loader import parse_scene_text, scene_to_toml

    check_files = bool(data[:1]) and data[0] & 1 == 1  # a no-file scene parses deeper, so mostly off
    text = data[1:].decode("utf-8", errors="replace")
    try:
        scene = parse_scene_text(text, FUZZ_SCENE, check_files=check_files)
    except TesseraError:
        return
    assert not check_files or not scene.objects[0].model  # nothing exists under FUZZ_SCENE's folder
    again = parse_scene_text(scene_to_toml(scene, os.path.dirname(FUZZ_SCENE)), FUZZ_SCENE, check_files=False)
    assert _normalised(again) == _normalised(scene), (scene, again)


def _normalised(scene):
    """The scene with every path normalised (`a/../b` -> `b`), as the writer writes them."""
    def norm(path):
        return None if path is None else os.path.normpath(path)

    objects = [replace(o, model=norm(o.model), material=replace(o.material, albedo=norm(o.material.albedo),
                                                                height=norm(o.material.height),
                                                                normal=norm(o.material.normal)))
               for o in scene.objects]
    return replace(scene, objects=objects, font=norm(scene.font), font_metrics=norm(scene.font_metrics))


def main(argv: list[str] | None = None) -> None:
    from tessera.fuzz import fuzz

    fuzz(fuzz_one, ["tessera.scene.loader"], argv)


if __name__ == "__main__":
    main()
