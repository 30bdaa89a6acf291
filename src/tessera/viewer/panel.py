"""The imgui-bundle panel: every setting, live statistics with their clocks, shader errors, and
the help card. Drawn with imgui_bundle's pure-Python GLFW + OpenGL 3 backend on top of the
scene, into the same framebuffer the screenshot reads.

The panel only edits `ViewerState`; the frame loop hands the settings to the renderer. imgui is
imported here, not in the package, so `tessera view --help` and the unit tests never load it.

The panel names no technique: it lists the registry's techniques with their keys (and why one
asked for is off), then gives each technique with controls a section of its own, drawn by the
technique's `panel(ui, state)` through `PanelUI` (by default its declared settings, one control
each), so a user's technique gets its controls without a line of UI code.

Layout (issue 13): the viewer places the panel (viewer/layout.py) from the window's size and the
HUD's extent; the panel says how wide it would like to be — its widest row at full control
width, measured with imgui's calc_text_size as it draws — and fits what it is given: a label
that does not fit beside its control goes above it, text wraps. Every control's rectangle is
checked against the window's content edge after imgui lays it out, and what reaches past it is
reported (`Panel.report["clipped"]`, printed by --log-frames), so a clipped label is a failing
test, not a screenshot someone has to notice.
"""

from __future__ import annotations

import math

import numpy as np

from tessera.gpu_materials import TEXTURE_FILTERS
from tessera.passes import registry
from tessera.passes.lighting import DISPATCH_MODES
from tessera.viewer import keys
from tessera.viewer.layout import MARGIN, Rect, help_columns
from tessera.viewer.render_scale import SOFTWARE_TARGET_FPS
from tessera.viewer.state import MSAA_LEVELS, ViewerState, apply_action, msaa_levels
from tessera.viewer.stats import WALL_CLOCK, FrameStats

DEFAULT_PANEL_WIDTH = 360  # before the first frame has measured the panel's rows
CONTROL_WIDTH = 180  # a slider's or combo's width beside its label, where the panel has the room
MIN_CONTROL_WIDTH = 90  # narrower than this, the label goes above the control instead
ERROR_RED = (1.0, 0.35, 0.3, 1.0)
NOTE_GREY = (0.65, 0.65, 0.65, 1.0)
MAP_SIZES = (512, 1024, 2048, 4096)  # the choices of a `size` setting (shadow maps)
HELP_ROW_PADDING = 0  # no padding between the card's rows: the key map then fits 800x450 in three column pairs
TITLE = "tessera ({panel} hides, {help} keys)"


class Panel:
    """Owns the imgui + implot contexts and the GL backend; `draw()` once per frame."""

    def __init__(self, window, keep_image: bool = False):
        from imgui_bundle import imgui, implot

        from tessera.viewer.panel_image import PanelImage

        self.imgui, self.implot = imgui, implot
        # keep_image: imgui renders into a PanelImage, which draw(reuse=True) draws again
        self.image = PanelImage(window.context.ctx) if keep_image else None
        self.context = imgui.create_context()
        self.plot_context = implot.create_context()
        imgui.get_io().set_ini_filename("")  # no imgui.ini dropped in the user's folder
        self.backend = _backend(window)
        self._needed: float | None = None  # the widest row of the last frame, window padding excluded
        self._placed: Rect | None = None  # where the panel was last put (the user may move it since)
        self._title_need = 0.0
        self._help_appearing = True
        self.report: dict = {}

    # Input is forwarded by the viewer's own GLFW callbacks, which also drive the key map.
    def wants_keyboard(self) -> bool:
        return bool(self.imgui.get_io().want_capture_keyboard)

    def wants_mouse(self) -> bool:
        return bool(self.imgui.get_io().want_capture_mouse)

    def wanted_width(self) -> float:
        """How wide the panel would like to be (imgui units): its widest row, its padding and
        room for the scrollbar (the panel usually scrolls)."""
        if self._needed is None:
            return DEFAULT_PANEL_WIDTH
        style = self.imgui.get_style()
        return math.ceil(self._needed + 2 * style.window_padding.x + style.scrollbar_size)

    def draw(self, state: ViewerState, stats: FrameStats, info: dict, panel: Rect, banner: Rect,
             size: tuple[int, int], reuse: bool = False) -> None:
        """Build this frame's UI and render it into the currently bound framebuffer (`size`
        pixels). `panel` and `banner`: where the settings window and the error banner go (imgui
        units). `reuse` (with keep_image): draw the last image again instead, where it fits."""
        if reuse and self.image is not None and self.image.size == size:
            self.image.composite()
            return
        self._build(state, stats, info, panel, banner)
        if self.image is None:
            self.backend.render(self.imgui.get_draw_data())
            return
        self.image.capture(self.backend, self.imgui.get_draw_data(), size)
        self.image.composite()

    def _build(self, state: ViewerState, stats: FrameStats, info: dict, panel: Rect, banner: Rect) -> None:
        """This frame's imgui windows, up to imgui's draw data."""
        imgui = self.imgui
        self.backend.process_inputs()
        imgui.new_frame()
        self.report = {"panel": None, "help": None, "help_scroll": 0.0, "clipped": []}
        if state.panel_visible:
            self._settings_window(state, stats, info, panel)
        elif info.get("errors"):
            self._error_banner(info["errors"], banner)
        if state.help_visible:
            self._help_card(state)
        else:
            self._help_appearing = True
        imgui.render()

    # --- windows -----------------------------------------------------------------------------

    def _settings_window(self, state: ViewerState, stats: FrameStats, info: dict, place: Rect) -> None:
        imgui = self.imgui
        if place != self._placed:  # a new layout (first frame, resize, HUD moved): put it there
            imgui.set_next_window_pos(imgui.ImVec2(place.x, place.y), imgui.Cond_.always)
            imgui.set_next_window_size(imgui.ImVec2(place.w, place.h), imgui.Cond_.always)
            self._placed = place
        imgui.set_next_window_bg_alpha(0.85)
        expanded, _ = imgui.begin(self._title(place.w) + "###panel", None)
        ui = PanelUI(imgui)
        if expanded:
            ui.begin_window()
            self._statistics(ui, stats, info)
            self._shader_status(ui, state, info)
            self._techniques(ui, state, info)
            for technique in registry.techniques():
                if technique.has_panel() and ui.section(technique.title or technique.name):
                    imgui.push_id(technique.name)
                    technique.panel(ui, state)
                    imgui.pop_id()
            self._camera(ui, state)
            self._display(ui, state, info)
            for note in state.messages:
                ui.text(note, NOTE_GREY)
            self._needed = max(ui.needed, self._title_need)
        self.report["panel"] = _window_rect(imgui)
        self.report["clipped"] += ui.clipped
        imgui.end()

    def _title(self, width: float) -> str:
        """The title with its key hints where they fit, else the name alone."""
        imgui, style = self.imgui, self.imgui.get_style()
        full = TITLE.format(panel=_key("toggle-panel"), help=_key("toggle-help"))
        arrow = imgui.get_font_size() + 2 * style.frame_padding.x + style.item_inner_spacing.x
        self._title_need = imgui.calc_text_size(full).x + arrow
        return full if self._title_need + 2 * style.window_padding.x <= width else "tessera"

    def _error_banner(self, errors: list[str], place: Rect) -> None:
        """Across the bottom of the window, below the HUD, as tall as its lines (wrapped)."""
        imgui = self.imgui
        imgui.set_next_window_pos(imgui.ImVec2(place.x, place.bottom), imgui.Cond_.always, imgui.ImVec2(0.0, 1.0))
        imgui.set_next_window_size_constraints(imgui.ImVec2(place.w, 0), imgui.ImVec2(place.w, place.h))
        imgui.set_next_window_bg_alpha(0.85)
        flags = imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.always_auto_resize
        imgui.begin("shader errors", None, flags)
        ui = PanelUI(imgui)
        ui.begin_window()
        for error in errors:
            ui.text(error, ERROR_RED)
        self.report["clipped"] += ui.clipped
        imgui.end()

    def _help_card(self, state: ViewerState) -> None:
        """The key map in as many column pairs (key, what it does) as it takes to fit the window
        without scrolling, help texts wrapped to their column; centred; never larger than the
        window (it scrolls where even that is too small)."""
        imgui, style = self.imgui, self.imgui.get_style()
        display = imgui.get_io().display_size
        lines = keys.help_lines()
        key_width = max(imgui.calc_text_size(key).x for key, _ in lines)
        padding = imgui.ImVec2(style.cell_padding.x, HELP_ROW_PADDING)
        room = (display.x - 2 * MARGIN - 2 * style.window_padding.x - style.scrollbar_size,
                display.y - 2 * MARGIN - 2 * style.window_padding.y - imgui.get_frame_height())
        pairs, text_width = help_columns(
            [imgui.calc_text_size(text).x for _, text in lines], key_width, room, imgui.get_font_size(), padding.x,
            padding.y, lambda index, width: imgui.calc_text_size(lines[index][1], False, width).y / imgui.get_font_size())
        imgui.set_next_window_pos(imgui.ImVec2(display.x * 0.5, display.y * 0.5), imgui.Cond_.always,
                                  imgui.ImVec2(0.5, 0.5))
        imgui.set_next_window_size_constraints(imgui.ImVec2(0, 0),
                                               imgui.ImVec2(display.x - 2 * MARGIN, display.y - 2 * MARGIN))
        imgui.set_next_window_bg_alpha(0.9)
        imgui.begin(f"keys ({_key('toggle-help')} hides)###keys", None, imgui.WindowFlags_.always_auto_resize)
        ui = PanelUI(imgui)
        ui.begin_window()
        rows = math.ceil(len(lines) / pairs)
        imgui.push_style_var(imgui.StyleVar_.cell_padding, padding)
        if imgui.begin_table("keys", 2 * pairs, imgui.TableFlags_.sizing_fixed_fit):
            for pair in range(pairs):
                imgui.table_setup_column(f"key{pair}", imgui.TableColumnFlags_.width_fixed, key_width)
                imgui.table_setup_column(f"does{pair}", imgui.TableColumnFlags_.width_fixed, text_width)
            for row in range(rows):
                imgui.table_next_row()
                for index in range(row, len(lines), rows):
                    key, text = lines[index]
                    imgui.table_next_column()
                    ui.text(key)
                    imgui.table_next_column()
                    ui.text(text, wrap=True)
            imgui.end_table()
        imgui.pop_style_var()
        # imgui sizes an auto-fitted window in a hidden first frame, and its scroll range lags a
        # frame behind its content: report the card once it has been shown.
        if not self._help_appearing:
            self.report["help"] = _window_rect(imgui)
            self.report["help_scroll"] = float(imgui.get_scroll_max_y())
            self.report["help_pairs"] = pairs
            self.report["clipped"] += [f"keys: {what}" for what in ui.clipped]
        self._help_appearing = imgui.is_window_appearing()
        imgui.end()

    # --- sections ----------------------------------------------------------------------------

    def _statistics(self, ui: PanelUI, stats: FrameStats, info: dict) -> None:
        imgui, implot = self.imgui, self.implot
        if not ui.section("Statistics"):
            return
        ui.text(info.get("renderer", ""))
        if info.get("render_scale"):
            ui.text(info["render_scale"])
        fps, percentiles = stats.fps(), stats.percentiles()
        if fps is not None:
            ui.text(f"{fps:.1f} FPS   {stats.latest_ms():.1f} ms/frame")
            ui.text(f"  frame to frame, {WALL_CLOCK}", NOTE_GREY)
        if percentiles:
            ui.text("p50 {p50:.1f}  p95 {p95:.1f}  p99 {p99:.1f} ms".format(**percentiles))
            ui.text(f"  over the last {len(stats.frame_ms)} frames", NOTE_GREY)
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
            every = info.get("timed_every", 1)
            ui.text(f"per pass ({label}{f', 1 frame in {every}' if every > 1 else ''}):")
            for name, value in passes.items():
                ui.text(f"  {name:<8} {value:7.2f} ms")
        else:
            ui.text("per-pass times: no timer (frame wall clock only)", NOTE_GREY)
        if stats.primitives is not None:
            ui.text(f"primitives per frame: {stats.primitives:,} ({stats.pass_method or 'query'})")

    def _shader_status(self, ui: PanelUI, state: ViewerState, info: dict) -> None:
        errors = info.get("errors") or []
        if errors:
            ui.heading("Shader errors (last good program still drawing)")
            for error in errors:
                ui.text(error, ERROR_RED, wrap=True)
        if ui.button(f"Reload shaders ({_key('reload-shaders')})"):
            state.reload_requested = True
        ui.beside("edits reload on their own", disabled=True)

    def _techniques(self, ui: PanelUI, state: ViewerState, info: dict) -> None:
        if not ui.section("Techniques and view"):
            return
        off = info.get("off", {})
        for key, name in keys.technique_keys().items():
            on = name in state.settings.techniques
            changed, _ = ui.checkbox(f"{name} ({key})", on)
            ui.tooltip(registry.get(name).summary)
            if changed:
                apply_action(state, f"toggle-technique:{name}")
            if on and name in off:  # asked for, but cannot run: say why instead of drawing nothing
                ui.beside(f"off: {off[name]}", NOTE_GREY)
        views = list(keys.view_keys().values())
        current = views.index(state.settings.view) if state.settings.view in views else 0
        changed, index = ui.combo("view", current, views)
        if changed:
            state.update_settings(view=views[index])
        _choice(ui, state, "dispatch", DISPATCH_MODES,
                "how the lit pass switches techniques and views: variants (a program per set) or subroutines "
                "(one program, subroutine uniforms choose per draw)")
        _choice(ui, state, "texture_filter", TEXTURE_FILTERS,
                "material maps from two mip levels (trilinear) or the nearer one (bilinear: half the fetches); "
                "auto: bilinear on software renderers, trilinear on hardware")

    def _camera(self, ui: PanelUI, state: ViewerState) -> None:
        if not ui.section("Camera"):
            return
        camera = state.camera
        if ui.radio_button("orbit", camera.mode == "orbit"):
            camera.set_mode("orbit")
        if ui.radio_button(f"free-fly ({_key('toggle-camera')})", camera.mode == "free", beside=True):
            camera.set_mode("free")
        changed, paused = ui.checkbox(f"pause orbit ({_key('toggle-pause')})", camera.orbit.paused)
        if changed:
            camera.orbit.paused = paused
        changed, speed = ui.slider("orbit speed", camera.orbit.speed, 1 / 16, 16.0, "x%.2f", logarithmic=True)
        if changed:
            camera.orbit.speed = speed
        if camera.free is not None:
            changed, speed = ui.slider("fly speed", camera.free.speed, 0.05, 200.0, "%.2f /s", logarithmic=True)
            if changed:
                camera.free.speed = speed
        ui.text(camera.describe())
        if ui.button(f"Reset ({_key('reset-camera')})"):
            camera.reset()

    def _display(self, ui: PanelUI, state: ViewerState, info: dict) -> None:
        if not ui.section("Display"):
            return
        changed, vsync = ui.checkbox(f"vsync ({_key('toggle-vsync')})", state.vsync)
        if changed:
            state.vsync = vsync
        levels = msaa_levels(state.max_samples)
        current = levels.index(state.msaa) if state.msaa in levels else 0
        changed, index = ui.combo(f"MSAA ({_key('cycle-msaa')})", current, [f"{v}x" if v else "off" for v in levels])
        if changed:
            state.msaa = levels[index]
        changed, hold = ui.checkbox("hold a frame rate (render scale)", state.target_fps is not None)
        if changed:
            state.target_fps = float(state.target_fps or SOFTWARE_TARGET_FPS) if hold else None
        if state.target_fps is not None:
            changed, fps = ui.slider_int("target FPS", int(round(state.target_fps)), 5, 120)
            if changed:
                state.target_fps = float(fps)
        ui.text(info.get("render_scale", ""), NOTE_GREY)
        if ui.button(f"Screenshot ({_key('screenshot')})"):
            state.screenshot_requested = True

    def release(self) -> None:
        if self.image is not None:
            self.image.release()
        self.backend.shutdown()
        self.implot.destroy_context(self.plot_context)
        self.imgui.destroy_context(self.context)


def _backend(window):
    """imgui_bundle's GLFW backend, fed the window's remembered sizes: its own per-frame input
    step asks GLFW for the window and framebuffer sizes, two X server round trips a frame."""
    from imgui_bundle import imgui
    from imgui_bundle.python_backends.glfw_backend import GlfwRenderer

    class Backend(GlfwRenderer):
        def process_inputs(self) -> None:
            io = self.io
            io.display_size = imgui.ImVec2(*window.window_size())
            io.display_framebuffer_scale = imgui.ImVec2(*window.framebuffer_scale())
            now = window.glfw.get_time()  # a clock read, no round trip
            io.delta_time = max(now - self._gui_time, 1e-3) if self._gui_time else 1.0 / 60.0
            self._gui_time = now

    return Backend(window.handle, attach_callbacks=False)


class PanelUI:
    """What a technique's `panel(ui, state)` draws with: a few imgui controls, so techniques
    (in passes/, which never import the viewer) need not know imgui. Each returns
    (changed, value) like imgui; `setting` draws a declared Setting and applies its change.

    Every control is measured as it is drawn: `needed` is the widest row at full control width
    (what the panel asks for next frame), and a control whose label does not fit beside it in
    the width the panel has gets its label above it. `clipped` lists what imgui still drew past
    the window's content edge (nothing, unless the fitting is wrong)."""

    def __init__(self, imgui):
        self.imgui = imgui
        self.needed = 0.0
        self.clipped: list[str] = []
        self._left = self._right = None

    def begin_window(self) -> None:
        """Call right after imgui.begin(): where the window's content starts and ends."""
        left = self.imgui.get_cursor_screen_pos().x
        self._left, self._right = left, left + self.imgui.get_content_region_avail().x

    # --- measuring ---------------------------------------------------------------------------

    def _width(self, text: str) -> float:
        return self.imgui.calc_text_size(text).x

    def _need(self, width: float) -> None:
        """A row `width` wide from the current cursor (indents and same-line items included)."""
        start = self.imgui.get_cursor_screen_pos().x - (self._left or 0.0)
        self.needed = max(self.needed, start + width)

    def _check(self, what: str) -> None:
        """imgui's own rectangle for the item just drawn must end inside the content edge."""
        if self._right is not None and self.imgui.get_item_rect_max().x > self._right + 0.5:
            self.clipped.append(_visible(what))

    def _labelled(self, label: str, draw):
        """A control with its label on the right (imgui's way), or — where both do not fit — the
        label on its own line and the control below it, full width."""
        imgui = self.imgui
        text = _visible(label)
        spacing = imgui.get_style().item_inner_spacing.x
        label_width = self._width(text)
        self._need(CONTROL_WIDTH + spacing + label_width)
        room = imgui.get_content_region_avail().x
        control = min(CONTROL_WIDTH, room - spacing - label_width)
        if control >= MIN_CONTROL_WIDTH:
            imgui.set_next_item_width(control)
            result = draw(label)
        else:
            self.text(text)
            imgui.set_next_item_width(room)
            result = draw(f"##{label}")
        self._check(label)
        return result

    def _boxed(self, label: str, draw, beside: bool = False):
        """A checkbox or radio button: the box, then its label; a label too long for the line
        wraps beside the box instead of running past the edge. `beside`: on the previous
        control's line where it fits."""
        imgui, style = self.imgui, self.imgui.get_style()
        text = _visible(label)
        width = imgui.get_frame_height() + style.item_inner_spacing.x + self._width(text)
        if beside:
            self._same_line_if_fits(width)
        self._need(width)
        if width <= imgui.get_content_region_avail().x:
            result = draw(label)
            self._check(label)
            return result
        result = draw(f"##{label}")
        imgui.same_line()
        self.text(text, wrap=True)
        return result

    def _same_line_if_fits(self, width: float) -> bool:
        imgui = self.imgui
        after = imgui.get_item_rect_max().x + imgui.get_style().item_spacing.x
        if self._right is None or after + width <= self._right:
            imgui.same_line()
            return True
        return False

    # --- what the panel and techniques draw with ----------------------------------------------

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
        self.tooltip(setting.help + (f" ({setting.flag})" if setting.flag else ""))
        if changed:
            state.update_settings(**{setting.name: value})

    def slider(self, label: str, value: float, low: float, high: float, fmt: str = "%.3f", logarithmic: bool = False):
        flags = self.imgui.SliderFlags_.logarithmic if logarithmic else 0
        return self._labelled(label, lambda shown: self.imgui.slider_float(shown, float(value), low, high, fmt, flags))

    def slider_int(self, label: str, value: int, low: int, high: int):
        return self._labelled(label, lambda shown: self.imgui.slider_int(shown, int(value), low, high))

    def combo(self, label: str, index: int, items: list[str]):
        return self._labelled(label, lambda shown: self.imgui.combo(shown, index, items))

    def checkbox(self, label: str, value: bool):
        return self._boxed(label, lambda shown: self.imgui.checkbox(shown, value))

    def radio_button(self, label: str, active: bool, beside: bool = False) -> bool:
        return self._boxed(label, lambda shown: self.imgui.radio_button(shown, active), beside)

    def color(self, label: str, rgb):
        changed, value = self._labelled(label, lambda shown: self.imgui.color_edit3(shown, list(rgb)))
        return changed, tuple(value)

    def vector(self, label: str, xyz, low: float, high: float):
        changed, value = self._labelled(label, lambda shown: self.imgui.slider_float3(shown, list(xyz), low, high))
        return changed, tuple(value)

    def button(self, label: str) -> bool:
        imgui = self.imgui
        self._need(self._width(_visible(label)) + 2 * imgui.get_style().frame_padding.x)
        clicked = imgui.button(label)
        self._check(label)
        return clicked

    def section(self, title: str) -> bool:
        """A collapsing header (open by default); its title counts towards the panel's width."""
        imgui, style = self.imgui, self.imgui.get_style()
        arrow = imgui.get_font_size() + 2 * style.frame_padding.x + style.item_inner_spacing.x
        self._need(arrow + self._width(title))
        if self._right is not None and arrow + self._width(title) > self._right - imgui.get_cursor_screen_pos().x:
            self.clipped.append(title)  # imgui would cut it short with an ellipsis
        return imgui.collapsing_header(title, imgui.TreeNodeFlags_.default_open)

    def heading(self, text: str) -> None:
        """A separator with a title, or a plain separator and the title as text where it is long."""
        imgui = self.imgui
        width = self._width(text) + 2 * imgui.get_style().separator_text_padding.x
        if width <= imgui.get_content_region_avail().x:
            self._need(width)
            imgui.separator_text(text)
        else:
            imgui.separator()
            self.text(text, wrap=True)

    def text(self, text: str, color=None, wrap: bool = False, disabled: bool = False) -> None:
        """One line of text; wrapped at the content edge where it does not fit (it counts as
        needed width unless `wrap`: error messages and help texts wrap by design)."""
        imgui = self.imgui
        width = self._width(text)
        if not wrap:
            self._need(width)
        wrapped = wrap or width > imgui.get_content_region_avail().x
        if wrapped:
            imgui.push_text_wrap_pos(0.0)
        if disabled:
            imgui.text_disabled(text)
        elif color is not None:
            imgui.text_colored(imgui.ImVec4(*color), text)
        else:
            imgui.text(text)
        if wrapped:
            imgui.pop_text_wrap_pos()
        self._check(text)

    def beside(self, text: str, color=None, disabled: bool = False) -> None:
        """Text on the previous control's line where it fits, else on the next line."""
        self._need_beside(self._width(text))
        self._same_line_if_fits(self._width(text))
        self.text(text, color, disabled=disabled)

    def _need_beside(self, width: float) -> None:
        imgui = self.imgui
        after = imgui.get_item_rect_max().x + imgui.get_style().item_spacing.x - (self._left or 0.0)
        self.needed = max(self.needed, after + width)

    def note(self, text: str) -> None:
        self.text(text, disabled=True)

    def tooltip(self, text: str) -> None:
        if self.imgui.is_item_hovered():
            self.imgui.set_tooltip(text)

    def key(self, action: str) -> str:
        return _key(action)


def _visible(label: str) -> str:
    """What imgui shows of a label: the part before '##' (the rest is its id)."""
    return label.split("##", 1)[0]


def _window_rect(imgui) -> Rect:
    position, size = imgui.get_window_pos(), imgui.get_window_size()
    return Rect(position.x, position.y, size.x, size.y)


def _key(action: str) -> str:
    """The key bound to an action, for labels: the key map stays the one place keys are named."""
    binding = keys.find(action)
    assert binding is not None, action
    return binding.key


def _timing_label(method: str | None, software: bool) -> str:
    if method == "cpu-finish":
        return "cpu-finish on llvmpipe" if software else "cpu-finish"
    return method or WALL_CLOCK


def _choice(ui: PanelUI, state: ViewerState, setting: str, choices, tooltip: str) -> None:
    """A combo for one of the render settings that takes a value from a fixed list."""
    choices = list(choices)
    changed, index = ui.combo(setting.replace("_", " "), choices.index(getattr(state.settings, setting)), choices)
    ui.tooltip(tooltip)
    if changed:
        state.update_settings(**{setting: choices[index]})


__all__ = ["Panel", "MSAA_LEVELS"]

