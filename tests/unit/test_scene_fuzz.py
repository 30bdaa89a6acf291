"""The scene fuzz target's contract, checked briefly in the test suite (the real run is atheris)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from tessera.fuzz.scene_target import fuzz_one

VALID = b'''format = "tessera.scene/1"
[camera]
mode = "fixed"
position = [1, 2, 3]
[sun]
direction = [0, -1, 0]
[[spot_light]]
inner_deg = 5
[[object]]
name = "caf\\u00e9 \\U0001F600"
primitive = "column"
args = { radius = 0.3, flutes = 8 }
[object.transform]
scale = 2
[object.material]
tiling = [2, 3]
albedo = "../x/./a.dds"
'''


def test_the_valid_seed_parses_and_round_trips():
    fuzz_one(b"\x00" + VALID)  # asserts the round trip inside
    fuzz_one(b"\x01" + VALID)  # with file checks: a clean TesseraError (a.dds does not exist)


@settings(max_examples=300, deadline=None)
@given(st.integers(0, len(VALID) - 1), st.binary(min_size=0, max_size=8))
def test_spliced_seeds_only_ever_fail_cleanly(position, insert):
    fuzz_one(b"\x00" + VALID[:position] + insert + VALID[position + len(insert):])


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_only_ever_fail_cleanly(data):
    fuzz_one(data)
