"""`make fuzz` (python -m tessera.fuzz): seeds per target, the per-target counts it prints, and the
image target's checks on its own seeds (the other targets' seeds: test_models_fuzz, test_scene_fuzz)."""

from __future__ import annotations

import numpy as np

from tessera.fuzz import __main__ as runner
from tessera.fuzz import image_target

FINAL_STATS = """INFO: Seed: 1
#2	INITED cov: 10 ft: 10 corp: 1/1b exec/s: 0 rss: 60Mb
#4096	pulse  cov: 10 ft: 10 corp: 1/1b lim: 4 exec/s: 2048 rss: 60Mb
Done 123456 runs in 61 second(s)
stat::number_of_executed_units: 123456
stat::average_exec_per_sec:     2023
"""
CRASH = """ === Uncaught Python exception: ===
OverflowError: cannot convert float infinity to integer
==123== ERROR: libFuzzer: fuzz target exited
stat::number_of_executed_units: 77
"""


def test_counts_come_from_libfuzzers_final_statistics():
    outcome = runner.parse_outcome("dds", 0, FINAL_STATS, 61.4)
    assert (outcome.executions, outcome.finding) == (123456, None)
    assert outcome.line() == "fuzz dds: 123,456 executions in 61 s; no findings"


def test_a_crash_is_a_finding_with_libfuzzers_line():
    outcome = runner.parse_outcome("mesh", 1, CRASH, 3.0)
    assert outcome.executions == 77 and "ERROR: libFuzzer" in outcome.finding
    assert "FINDING" in outcome.line()


def test_every_target_has_seeds(tmp_path):
    counts = {}
    for name, (_, seed) in runner.TARGETS.items():
        folder = tmp_path / name
        folder.mkdir()
        counts[name] = seed(folder)
        assert counts[name] == len(list(folder.iterdir())) > 0, name
    scene = (tmp_path / "scene" / "baked-scene.toml").read_bytes()
    assert scene[:1] == b"\x00" and b"[[object]]" in scene  # the baked scene, file checks off


def test_image_seeds_load_and_pass_the_target_checks(tmp_path):
    image_target.write_seeds(tmp_path)
    for seed in sorted(tmp_path.iterdir()):
        image_target.fuzz_one(seed.read_bytes())  # raises on anything but a clean TesseraError
    image_target.fuzz_one(b"")
    image_target.fuzz_one(b"\x89PNG\r\n\x1a\n" + bytes(40))


def test_image_level_check_catches_a_wrong_chain():
    from types import SimpleNamespace

    bad = SimpleNamespace(width=4, height=4, levels=[np.zeros((4, 4, 4), np.uint8), np.zeros((1, 1, 4), np.uint8)])
    try:
        image_target._check_levels(bad)
    except AssertionError:
        return
    raise AssertionError("a chain that skips the 2x2 level was accepted")
