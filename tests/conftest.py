"""Shared pytest setup: golden approval flag and the testdata location."""

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
TESTDATA = REPO.parent / "shared" / "testdata"
# Helpers both tiers import (model_files: the glTF, OBJ/MTL and FBX files the tests write).
sys.path.insert(0, str(Path(__file__).resolve().parent / "support"))


def pytest_addoption(parser):
    parser.addoption("--approve-golden", action="store_true",
                     help="write the rendered images over the expected golden images")


@pytest.fixture(scope="session")
def testdata() -> Path:
    assert TESTDATA.is_dir(), f"real-world test files expected in {TESTDATA}"
    return TESTDATA


@pytest.fixture(autouse=True, scope="session")
def isolated_cache(tmp_path_factory):
    """Baked assets go to one cache per test session, never the user's ~/.cache. Session-wide,
    so module fixtures that bake (and subprocess environments copied in them) see it too: in
    ~/.cache, parallel test sessions of other checkouts replaced each other's bakes mid-run."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("TESSERA_CACHE", str(tmp_path_factory.getbasetemp() / "tessera-cache"))
        yield
