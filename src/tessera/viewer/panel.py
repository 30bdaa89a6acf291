"""The imgui-bundle panel: every setting, live statistics with their clocks, shader errors, and
the help card. Drawn with imgui_bundle's pure-Python GLFW + OpenGL 3 backend on top of the
scene, into the same framebuffer the screenshot reads.

The panel only edits `ViewerState`; the frame loop hands the settings to the renderer. imgui is
imported here, not in the package, so `tessera view --help` and the unit tests never load it.

The panel names no technique: it lists the registry's techniques with their keys (and why one
asked for is off), then gives each technique with controls a section of its own, drawn by the
technique's `panel(ui, state)` through `PanelUI` (by default its declared settings, one control
each), so a user's technique gets its controls without a line of UI code.
"""

from __future__ import annotations

import numpy as np

from tessera.passes import registry
from tessera.viewer import keys
from tessera.viewer.state import MSAA_LEVELS, ViewerState, apply_action, msaa_levels
from tessera.viewer.stats import WALL_CLOCK, FrameStats

PANEL_WIDTH = 340
ERROR_RED = (1.0, 0.35, 0.3, 1.0)
NOTE_GREY = (0.65, 0.65, 0.65, 1.0)
MAP_SIZES = (512, 1024, 2048, 4096)  # the choices of a `size` setting (shadow maps)


class Panel:
    """Owns the imgui + implot contexts and the GL backend; `draw()` once per frame."""

    def __init__(self, window_handle):
        from imgui_bundle import imgui, implot
        from imgui_bundle.python_backends.glfw_backend import GlfwRenderer

        self.imgui, self.implot = imgui, implot
        self.context = imgui.create_context()
        self.plot_context = implot.create_context()
        imgui.get_io().set_ini_filename("")  # no imgui.ini dropped in the user's folder
        self.backend = GlfwRenderer(window_handle, attach_callbacks=False)

    # Input is forwarded by the viewer's own GLFW callbacks, which also drive the key map.
    def wants_keyboard(self) -> bool:
        return bool(self.imgui.get_io().want_capture_keyboard)

    def wants_mouse(self) -> bool:
        return bool(self.imgui.get_io().want_capture_mouse)

    def draw(self, state: ViewerState, stats: FrameStats, info: dict) -> None:
        """Build this frame's UI and render it into the currently bound framebuffer."""
        imgui = self.imgui
        self.backend.process_inputs()
        imgui.new_frame()
        if state.panel_visible:
            self._settings_window(state, stats, info)
        elif info.get("errors"):
            self._error_banner(info["errors"])
        if state.help_visible:
            self._help_card(state)
        imgui.render()
        self.backend.render(imgui.get_draw_data())

    # --- windows -----------------------------------------------------------------------------

    def _settings_window(self, state: ViewerState, stats: FrameStats, info: dict) -> None:
        imgui = self.imgui
        display = imgui.get_io().display_size
        width = min(PANEL_WIDTH, max(120.0, display.x * 0.6))  # a small window keeps a view of the scene
        # On the right: the renderer's bitmap-font HUD owns the top-left corner.
        imgui.set_next_window_pos(imgui.ImVec2(max(0.0, display.x - width - 8), 8), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size(imgui.ImVec2(width, max(60.0, display.y - 16)), imgui.Cond_.first_use_ever)
        imgui.set_next_window_bg_alpha(0.85)
        expanded, _ = imgui.begin(f"tessera ({_key('toggle-panel')} hides, {_key('toggle-help')} keys)###panel", None)
        if expanded:
            self._statistics(stats, info)
            self._shader_status(state, info)
            self._techniques(state, info)
            ui = PanelUI(self.imgui)
            for technique in registry.techniques():
                if technique.has_panel() and imgui.collapsing_header(technique.title or technique.name, imgui.TreeNodeFlags_.default_open):
                    imgui.push_id(technique.name)
                    technique.panel(ui, state)
                    imgui.pop_id()
            self._camera(state)
            self._display(state)
            for note in state.messages:
                imgui.text_colored(imgui.ImVec4(*NOTE_GREY), note)
        imgui.end()

    def _error_banner(self, errors: list[str]) -> None:
        imgui = self.imgui
        display = imgui.get_io().display_size
        imgui.set_next_window_pos(imgui.ImVec2(display.x - 8, 8), imgui.Cond_.always, imgui.ImVec2(1.0, 0.0))
        imgui.set_next_window_size_constraints(imgui.ImVec2(0, 0), imgui.ImVec2(display.x - 16, display.y - 16))
        imgui.set_next_window_bg_alpha(0.85)
        flags = imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
        imgui.begin("shader errors", None, flags)
        for error in errors:
            imgui.text_colored(imgui.ImVec4(*ERROR_RED), error)
        imgui.end()

    def _help_card(self, state: ViewerState) -> None:
        imgui = self.imgui
        display = imgui.get_io().display_size
        imgui.set_next_window_pos(imgui.ImVec2(display.x * 0.5, display.y * 0.5), imgui.Cond_.appearing,
                                  imgui.ImVec2(0.5, 0.5))
        imgui.set_next_window_bg_alpha(0.9)
        imgui.begin(f"keys ({_key('toggle-help')} hides)###keys", None, imgui.WindowFlags_.always_auto_resize)
        if imgui.begin_table("keys", 2):
            for key, text in keys.help_lines():
                imgui.table_next_row()
                imgui.table_set_column_index(0)
                imgui.text(key)
                imgui.table_set_column_index(1)
                imgui.text(text)
            imgui.end_table()
        imgui.end()

    # --- sections ----------------------------------------------------------------------------

    def _statistics(self, stats: FrameStats, info: dict) -> None:
        imgui, implot = self.imgui, self.implot
        if not imgui.collapsing_header("Statistics", imgui.TreeNodeFlags_.default_open):
            return
        imgui.text(info.get("renderer", ""))
        fps, percentiles = stats.fps(), stats.percentiles()
        if fps is not None:
            imgui.text(f"{fps:.1f} FPS   {stats.latest_ms():.1f} ms/frame")
            imgui.text_colored(imgui.ImVec4(*NOTE_GREY), f"  frame to frame, {WALL_CLOCK}")
        if percentiles:
            imgui.text("p50 {p50:.1f}  p95 {p95:.1f}  p99 {p99:.1f} ms".format(**percentiles))
            imgui.text_colored(imgui.ImVec4(*NOTE_GREY), f"  over the last {len(stats.frame_ms)} frames")
        history, axis = stats.history_array(), stats.plot_axis()
        flags = implot.Flags_.no_title | implot.Flags_.no_menus | implot.Flags_.no_box_select
        if axis is not None and implot.begin_plot("frame time", imgui.ImVec2(-1, 120), flags):
            # Our own ticks: implot's repeat one value at every tick while the history is flat.
            implot.setup_axes("", "ms", implot.AxisFlags_.no_tick_labels)
            implot.setup_axis_limits(implot.ImAxis_.x1, 0, float(stats.frame_ms.maxlen), implot.Cond_.always)
            implot.setup_axis_limits(implot.ImAxis_.y1, axis.low, axis.high, implot.Cond_.always)
            implot.setup_axis_ticks(implot.ImAxis_.y1, list(axis.values), list(axis.labels))
            implot.plot_line("frame", history)
            for name, value in (percentiles or {}).items():
                implot.plot_inf_lines(name, np.array([value], dtype=np.float64),
                                      implot.Spec(flags=implot.InfLinesFlags_.horizontal))
            implot.end_plot()
        passes = stats.pass_means()
        if passes:
            label = _timing_label(stats.pass_method, info.get("software", False))
            imgui.text(f"per pass ({label}):")
            for name, value in passes.items():
                imgui.text(f"  {name:<8} {value:7.2f} ms")
        else:
            imgui.text_colored(imgui.ImVec4(*NOTE_GREY), "per-pass times: no timer (frame wall clock only)")
        if stats.primitives is not None:
            imgui.text(f"primitives per frame: {stats.primitives:,} ({stats.pass_method or 'query'})")

    def _shader_status(self, state: ViewerState, info: dict) -> None:
        imgui = self.imgui
        errors = info.get("errors") or []
        if errors:
            imgui.separator_text("Shader errors (last good program still drawing)")
            for error in errors:
                imgui.push_text_wrap_pos(PANEL_WIDTH - 16)
                imgui.text_colored(imgui.ImVec4(*ERROR_RED), error)
                imgui.pop_text_wrap_pos()
        if imgui.button(f"Reload shaders ({_key('reload-shaders')})"):
            state.reload_requested = True
        imgui.same_line()
        imgui.text_disabled("edits reload on their own")

    def _techniques(self, state: ViewerState, info: dict) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("Techniques and view", imgui.TreeNodeFlags_.default_open):
            return
        off = info.get("off", {})
        for key, name in keys.technique_keys().items():
            on = name in state.settings.techniques
            changed, _ = imgui.checkbox(f"{name} ({key})", on)
            if imgui.is_item_hovered():
                imgui.set_tooltip(registry.get(name).summary)
            if changed:
                apply_action(state, f"toggle-technique:{name}")
            if on and name in off:  # asked for, but cannot run: say why instead of drawing nothing
                imgui.same_line()
                imgui.text_colored(imgui.ImVec4(*NOTE_GREY), f"off: {off[name]}")
        views = list(keys.view_keys().values())
        current = views.index(state.settings.view) if state.settings.view in views else 0
        changed, index = imgui.combo("view", current, views)
        if changed:
            state.update_settings(view=views[index])

    def _camera(self, state: ViewerState) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("Camera", imgui.TreeNodeFlags_.default_open):
            return
        camera = state.camera
        if imgui.radio_button("orbit", camera.mode == "orbit"):
            camera.set_mode("orbit")
        imgui.same_line()
        if imgui.radio_button(f"free-fly ({_key('toggle-camera')})", camera.mode == "free"):
            camera.set_mode("free")
        changed, paused = imgui.checkbox(f"pause orbit ({_key('toggle-pause')})", camera.orbit.paused)
        if changed:
            camera.orbit.paused = paused
        changed, speed = imgui.slider_float("orbit speed", camera.orbit.speed, 1 / 16, 16.0, "x%.2f",
                                            imgui.SliderFlags_.logarithmic)
        if changed:
            camera.orbit.speed = speed
        if camera.free is not None:
            changed, speed = imgui.slider_float("fly speed", camera.free.speed, 0.05, 200.0, "%.2f /s",
                                                imgui.SliderFlags_.logarithmic)
            if changed:
                camera.free.speed = speed
        imgui.text(camera.describe())
        if imgui.button(f"Reset ({_key('reset-camera')})"):
            camera.reset()

    def _display(self, state: ViewerState) -> None:
        imgui = self.imgui
        if not imgui.collapsing_header("Display", imgui.TreeNodeFlags_.default_open):
            return
        changed, vsync = imgui.checkbox(f"vsync ({_key('toggle-vsync')})", state.vsync)
        if changed:
            state.vsync = vsync
        levels = msaa_levels(state.max_samples)
        current = levels.index(state.msaa) if state.msaa in levels else 0
        changed, index = imgui.combo(f"MSAA ({_key('cycle-msaa')})", current, [f"{v}x" if v else "off" for v in levels])
        if changed:
            state.msaa = levels[index]
        if imgui.button(f"Screenshot ({_key('screenshot')})"):
            state.screenshot_requested = True

    def release(self) -> None:
        self.backend.shutdown()
        self.implot.destroy_context(self.plot_context)
        self.imgui.destroy_context(self.context)


class PanelUI:
    """What a technique's `panel(ui, state)` draws with: a few imgui controls, so techniques
    (in passes/, which never import the viewer) need not know imgui. Each returns
    (changed, value) like imgui; `setting` draws a declared Setting and applies its change."""

    def __init__(self, imgui):
        self.imgui = imgui

    def setting(self, state: ViewerState, setting) -> None:
        value = state.settings.value(setting.name)
        label = setting.panel_label
        if setting.kind == "bool":
            changed, value = self.checkbox(label, bool(value))
        elif setting.kind == "size":
            sizes = sorted(set(MAP_SIZES) | {value})
            changed, index = self.combo(label, sizes.index(value), [str(v) for v in sizes])
            value = sizes[index]
        elif setting.kind == "choice":
            choices = list(setting.choices)
            changed, index = self.combo(label, choices.index(value) if value in choices else 0, [str(c) for c in choices])
            value = choices[index]
        elif setting.kind == "color":
            changed, value = self.color(label, value)
        elif setting.kind == "int":
            low, high = setting.panel_range
            changed, value = self.slider_int(label, int(value), int(low), int(high))
        else:
            low, high = setting.panel_range
            changed, value = self.slider(label, float(value), low, high, setting.fmt)
        if self.imgui.is_item_hovered():
            self.imgui.set_tooltip(setting.help + (f" ({setting.flag})" if setting.flag else ""))
        if changed:
            state.update_settings(**{setting.name: value})

    def slider(self, label: str, value: float, low: float, high: float, fmt: str = "%.3f", logarithmic: bool = False):
        flags = self.imgui.SliderFlags_.logarithmic if logarithmic else 0
        return self.imgui.slider_float(label, float(value), low, high, fmt, flags)

    def slider_int(self, label: str, value: int, low: int, high: int):
        return self.imgui.slider_int(label, int(value), low, high)

    def combo(self, label: str, index: int, items: list[str]):
        return self.imgui.combo(label, index, items)

    def checkbox(self, label: str, value: bool):
        return self.imgui.checkbox(label, value)

    def color(self, label: str, rgb):
        changed, value = self.imgui.color_edit3(label, list(rgb))
        return changed, tuple(value)

    def vector(self, label: str, xyz, low: float, high: float):
        changed, value = self.imgui.slider_float3(label, list(xyz), low, high)
        return changed, tuple(value)

    def text(self, text: str) -> None:
        self.imgui.text(text)

    def note(self, text: str) -> None:
        self.imgui.text_disabled(text)

    def key(self, action: str) -> str:
        return _key(action)


def _key(action: str) -> str:
    """The key bound to an action, for labels: the key map stays the one place keys are named."""
    binding = keys.find(action)
    assert binding is not None, action
    return binding.key


def _timing_label(method: str | None, software: bool) -> str:
    if method == "cpu-finish":
        return "cpu-finish on llvmpipe" if software else "cpu-finish"
    return method or WALL_CLOCK


__all__ = ["Panel", "MSAA_LEVELS"]
