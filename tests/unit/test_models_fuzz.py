"""The mesh fuzz target without atheris: seeds and seeded mutations of them, so the target
itself (format choice, invariants) is exercised by every test run. The real fuzzing run is
`python -m tessera.fuzz.mesh_target -max_total_time=120 CORPUS` (see the module docstring)."""

from __future__ import annotations

import random

import pytest

from tessera.fuzz import mesh_target


@pytest.fixture(scope="module")
def seeds(tmp_path_factory, testdata):
    folder = tmp_path_factory.mktemp("mesh-seeds")
    assert mesh_target.write_seeds(folder, testdata) == 10
    return [path.read_bytes() for path in sorted(folder.iterdir())]


def test_every_seed_loads(seeds, monkeypatch):
    loaded = []
    monkeypatch.setattr(mesh_target, "_check_invariants", lambda mesh: loaded.append(mesh.vertex_count))
    for data in seeds:
        mesh_target.fuzz_one(data)
    assert len(loaded) == len(seeds) and all(count > 0 for count in loaded)


def test_mutated_seeds_only_fail_cleanly(seeds):
    rng = random.Random(2026)
    for trial in range(150):
        data = bytearray(rng.choice(seeds))
        for _ in range(rng.randrange(1, 6)):
            kind = rng.randrange(3)
            position = rng.randrange(1, len(data))
            if kind == 0:
                data[position] = rng.randrange(256)
            elif kind == 1:
                del data[position:position + rng.randrange(1, 64)]
            else:
                data[position:position] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 8)))
        data[0] = rng.randrange(4)  # also feed files to the wrong loader
        mesh_target.fuzz_one(bytes(data))
