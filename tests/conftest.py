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


@pytest.fixture(autouse=True)
def isolated_cache(tmp_path_factory, monkeypatch):
    """Baked assets go to one cache per test session, never the user's ~/.cache."""
    monkeypatch.setenv("TESSERA_CACHE", str(tmp_path_factory.getbasetemp() / "tessera-cache"))
