"""Atheris target for the DDS parser: any input may fail with TesseraError, nothing else.

Run: `python -m tessera.fuzz.dds_target -max_total_time=120 [SEED_FOLDER ...]`, libFuzzer's
flags passing through (`-atheris_runs=N` for a fixed count). A seed folder such as
../shared/testdata/dds starts the mutations from real files; libFuzzer also writes the
inputs it finds interesting into the first folder given, so give it a scratch copy.
"""

from __future__ import annotations


from tessera.errors import TesseraError

# Small enough that a forged header cannot make one execution slow; big enough for headers.
FUZZ_MAX_DIMENSION = 1024


def fuzz_one(data: bytes) -> None:
    from tessera.assets.dds import parse_dds

    try:
        texture = parse_dds(data, "fuzz.dds", max_dimension=FUZZ_MAX_DIMENSION)
    except TesseraError:
        return
    _check_invariants(texture)


def _check_invariants(texture) -> None:
    """What a parse that succeeded promises the uploader."""
    assert 1 <= texture.width <= FUZZ_MAX_DIMENSION and 1 <= texture.height <= FUZZ_MAX_DIMENSION
    assert len(texture.levels) == texture.layers
    for layer in texture.levels:
        assert len(layer) == texture.mip_count
        for level, data in enumerate(layer):
            width, height = texture.level_size(level)
            assert len(data) == texture.pixel_format.level_bytes(width, height)


def main(argv: list[str] | None = None) -> None:
    from tessera.fuzz import fuzz

    fuzz(fuzz_one, ["tessera.assets.dds"], argv, preload=("numpy",))  # numpy first: only our parser is instrumented


if __name__ == "__main__":
    main()
