"""Viewer tier 1: the key map, --script parsing and the actions keys carry out (no GL)."""

import dataclasses
import math

import pytest

from tessera.errors import TesseraError
from tessera.viewer import keys
from tessera.viewer.camera import CameraController
from tessera.viewer.script import ScriptPlayer, load_script, parse_script
from tessera.viewer.state import ViewerState, apply_action, lod_cycle, msaa_levels


@dataclasses.dataclass(frozen=True)
class FakeSettings:
    """The fields of RenderSettings the key handler edits (the real class is checked below)."""

    techniques: frozenset = frozenset({"displacement", "lighting", "shadows", "normalmap", "text"})  # not all
    view: str = "lit"
    lod: str = "screen"
    normals: str = "gs"
    msaa: int = 4


class OrbitStub:
    mode, radius = "orbit", 8.0

    def at(self, t):
        from pyglm import glm
        angle = 2 * math.pi * t / 20.0
        return glm.vec3(8 * math.sin(angle), 3, 8 * math.cos(angle)), glm.vec3(0, 1, 0)


def make_state(**settings):
    return ViewerState(FakeSettings(**settings), CameraController(OrbitStub()))


def press(state, key):
    apply_action(state, keys.find(key).action)


# --- key map ---------------------------------------------------------------------------------

def test_key_map_names_every_technique_and_view_of_the_registry():
    from tessera.passes import registry  # the real lists, so the key map cannot drift
    assert list(keys.technique_keys().values()) == list(registry.names())
    assert set(keys.view_keys().values()) == set(registry.view_names())
    assert list(keys.technique_keys())[:9] == [str(n) for n in range(1, 10)]  # the built-ins keep 1..9


def test_bgfx_keys_and_unique_bindings():
    assert keys.find("F1").action == "toggle-panel"
    assert keys.find("1").action == "toggle-technique:displacement"
    assert keys.find("t").action == "view:tesslevel"
    assert keys.find("F3").action == "view:wireframe"
    assert keys.find("F7").action == "toggle-vsync"
    assert len({b.key for b in keys.BINDINGS}) == len(keys.BINDINGS)


def test_help_text_lists_every_binding_once():
    text = keys.help_text()
    for binding in keys.BINDINGS:
        assert binding.help in text
    assert "drag" in text and "scroll" in text


def test_every_action_has_a_handler():
    for binding in keys.BINDINGS:
        apply_action(make_state(), binding.action, True)  # asserts inside on an unknown action
        if binding.hold:
            apply_action(make_state(), binding.action, False)


def test_glfw_names_exist():
    import glfw
    table = keys.glfw_table(glfw)
    assert len(table) == len(keys.BINDINGS)
    assert table[glfw.KEY_F3].key == "F3"


# --- script ----------------------------------------------------------------------------------

def test_script_parses_keys_actions_modes_and_comments():
    events = parse_script("# header\n\n3 F3\n5 toggle-pause  # by action\n7 w down\n9 W up\n", "s.txt")
    assert [(e.frame, e.binding.key, e.mode, e.line) for e in events] == [
        (3, "F3", "tap", 3), (5, "Space", "tap", 4), (7, "W", "down", 5), (9, "W", "up", 6)]


@pytest.mark.parametrize("text, message", [
    ("F3 10", "frame must be a whole number"),
    ("0 F3", "frame must be a whole number from 1"),
    ("10 F33", "unknown key or action 'F33'"),
    ("10", "expected `frame key"),
    ("10 F3 tap extra", "expected `frame key"),
    ("10 W sideways", "unknown mode 'sideways'"),
    ("10 F3 down", "F3 acts once per press"),
    ("10 F3\n5 F4", "keep the lines in frame order"),
    ("10 resize", "resize needs a size"),
    ("10 resize 0x10", "outside 1..16384"),
    ("10 resize big", "resize: the size must look like 640x360"),
])
def test_script_errors_name_file_and_line(text, message):
    with pytest.raises(TesseraError) as caught:
        parse_script(text, "drive.txt")
    line = text.count("\n") + 1
    assert caught.value.one_line().startswith(f"drive.txt:{line}: ")
    assert message in caught.value.one_line()


def test_script_resize_event():
    (event,) = parse_script("4 resize 200x100")
    assert (event.frame, event.mode, event.size, event.binding) == (4, "resize", (200, 100), None)


def test_script_refuses_frames_after_the_last(tmp_path):
    path = tmp_path / "s.txt"
    path.write_text("5 F3\n31 F4\n")
    with pytest.raises(TesseraError, match=r"s.txt:2: frame 31 is after the last frame drawn \(--frames 30\)"):
        load_script(path, last_frame=30)


def test_script_file_errors(tmp_path):
    with pytest.raises(TesseraError, match="script file not found"):
        load_script(tmp_path / "missing.txt")
    (tmp_path / "bin.txt").write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(TesseraError, match="cannot read script"):
        load_script(tmp_path / "bin.txt")


def test_player_hands_out_events_once_in_order():
    player = ScriptPlayer(parse_script("2 F3\n2 1\n4 F4\n"))
    assert player.due(1) == []
    assert [e.binding.key for e in player.due(2)] == ["F3", "1"]
    assert player.due(3) == []
    assert [e.binding.key for e in player.due(10)] == ["F4"]
    assert player.finished


# --- actions ---------------------------------------------------------------------------------

def test_view_keys_switch_and_toggle_back_to_lit():
    state = make_state()
    press(state, "F3")
    assert state.settings.view == "wireframe"
    press(state, "N")
    assert state.settings.view == "normals"
    press(state, "N")
    assert state.settings.view == "lit"


def test_technique_keys_toggle_one_technique():
    state = make_state()
    press(state, "3")
    assert "shadows" not in state.settings.techniques
    assert "lighting" in state.settings.techniques
    press(state, "3")
    assert "shadows" in state.settings.techniques


def test_lod_cycle_keeps_the_users_variant():
    assert lod_cycle("fixed:4") == ["auto", "parallax", "silhouette", "contour", "screen", "seed", "fixed:4"]
    assert lod_cycle("screen:12") == ["auto", "parallax", "silhouette", "contour", "screen:12", "seed", "fixed:8"]
    assert lod_cycle("parallax:2") == ["auto", "parallax:2", "silhouette", "contour", "screen", "seed", "fixed:8"]
    state = make_state(lod="fixed:4")
    seen = []
    for _ in range(7):
        press(state, "L")
        seen.append(state.settings.lod)
    assert seen == ["auto", "parallax", "silhouette", "contour", "screen", "seed", "fixed:4"]


def test_msaa_cycle_respects_max_samples():
    assert msaa_levels(4) == [0, 2, 4]
    state = make_state()
    state.max_samples = 4
    press(state, "F8")
    assert state.msaa == 0
    press(state, "F8")
    assert state.msaa == 2


def test_flags_and_toggles():
    state = make_state()
    for key in ("F12", "F5", "Esc"):
        press(state, key)
    assert state.screenshot_requested and state.reload_requested and state.quit_requested
    press(state, "F1")
    press(state, "F7")
    press(state, "G")
    assert not state.panel_visible and not state.vsync and state.settings.normals == "height"
    press(state, "Space")
    assert state.camera.orbit.paused


def test_movement_keys_are_held_until_released():
    state = make_state()
    apply_action(state, keys.find("W").action, True)
    apply_action(state, keys.find("D").action, True)
    assert state.held_moves == {"forward", "right"}
    apply_action(state, keys.find("W").action, False)
    assert state.held_moves == {"right"}


def test_docs_key_table_is_the_key_map():
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "viewer.md").read_text()
    table = doc.split("<!-- key table: start -->", 1)[1].split("<!-- key table: end -->", 1)[0].strip()
    assert table == keys.markdown_table(), "docs/viewer.md is stale: paste `python -m tessera.viewer.keys`"


def test_the_panel_offers_every_render_setting():
    """Issue 5: the panel has every setting. A field added to RenderSettings without a control
    fails here: each is a technique's declared Setting (one control each), or drawn by a
    technique's own `panel` or the panel itself (msaa is the viewer's own F8 / MSAA control,
    recorded into the settings)."""
    import dataclasses
    import inspect
    from pathlib import Path

    from tessera.passes import registry
    from tessera.renderer import RenderSettings
    from tessera.viewer import panel

    declared = {setting.name for _, setting in registry.settings()}
    source = Path(panel.__file__).read_text() + "".join(inspect.getsource(t.panel) for t in registry.techniques())
    missing = [f.name for f in dataclasses.fields(RenderSettings)
               if f.name not in ("msaa", "options") and f.name not in declared
               and f'"{f.name}"' not in source and f".{f.name}" not in source]
    assert not missing, f"no panel control for {missing}"
