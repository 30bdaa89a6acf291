"""Loading users' techniques without GL (passes/user.py): which folders count, the same folder
named twice, a rename on reload refused, and the example's declaration checked on load."""

import os
import shutil
from pathlib import Path

import pytest

from tessera.errors import TesseraError
from tessera.passes import registry, user

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "techniques" / "fog"


@pytest.fixture
def collection(tmp_path):
    shutil.copytree(EXAMPLE, tmp_path / "techniques" / "fog")
    (tmp_path / "techniques" / "notes").mkdir()  # a folder without NAME/NAME.py is not a technique
    return tmp_path / "techniques"


def test_a_folder_is_a_technique_or_holds_them(collection):
    assert user.technique_folders(collection) == [collection / "fog"]
    assert user.technique_folders(collection / "fog") == [collection / "fog"]
    with pytest.raises(TesseraError, match="no technique here"):
        user.technique_folders(collection / "notes")


def test_the_variable_and_the_flag_naming_one_folder_load_it_once(collection, monkeypatch):
    monkeypatch.setenv(user.ENV, os.pathsep.join([str(collection), ""]))
    with registry.preserved():
        assert user.load([str(collection / "fog")], entry_points=False) == ["fog"]
        assert registry.user_names() == ("fog",)
        technique = registry.get("fog")
        assert technique.shader_dir == (collection / "fog").resolve()  # its GLSL beside it
        assert registry.source("fog").where == str((collection / "fog" / "fog.py").resolve())
    assert "fog" not in registry.names()


def test_a_technique_renamed_by_an_edit_is_refused_on_reload(collection):
    with registry.preserved():
        user.load([str(collection)], entry_points=False)
        module = collection / "fog" / "fog.py"
        text = module.read_text()
        module.write_text(text.replace('name = "fog"', 'name = "mist"'))
        stat = module.stat()
        os.utime(module, ns=(stat.st_mtime_ns + 2_000_000_000,) * 2)
        assert user.changed() == ["fog"]
        with pytest.raises(TesseraError, match="renamed from 'fog' to 'mist'"):
            user.reload("fog")
        assert user.changed() == []  # the same broken edit is not retried every poll
        assert registry.get("fog").name == "fog"


def test_a_module_without_technique_and_an_unknown_stage(tmp_path):
    folder = tmp_path / "bare"
    folder.mkdir()
    (folder / "bare.py").write_text("x = 1\n")
    with pytest.raises(TesseraError, match="defines no TECHNIQUE"):
        user.load_folder(folder)
    (folder / "bare.py").write_text(
        "from tessera.passes.technique import Technique\n\n\nclass Bare(Technique):\n    name = 'bare'\n"
        "    hooks = {'lighting': 'f'}\n\n\nTECHNIQUE = Bare\n")
    with pytest.raises(TesseraError) as error:
        user.load_folder(folder)
    assert error.value.one_line().startswith(f"{(folder / 'bare.py').resolve()}:6: unknown hook stage 'lighting'")
