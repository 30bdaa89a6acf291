"""`tessera view`: the renderer live in a window, with keys, a panel, hot reload and automation.

The frame, in order: script events; requests (vsync, resize, shader reload, new settings); the
camera moves on by the time since the last frame; the 3D passes render into an offscreen
multisampled target at the render scale's size; that is resolved and blitted (upscaled) straight
into the window's back buffer, where the HUD and then the panel are drawn; swap. The window's own
framebuffer is single-sampled: MSAA lives in the offscreen target, so the MSAA level can change
while the viewer runs (a new target, not a new window). A screenshot reads the back buffer
before the swap, exactly what the window shows. (An intermediate window-sized target, copied to
the window, cost llvmpipe a full-window copy a frame, outside every timed pass.)

Dynamic render scale (viewer/render_scale.py, `--target-fps`; by default 20 FPS on a software
renderer, off on hardware and in `--frames` runs): the 3D passes are drawn at a fraction of the
window's size so that llvmpipe still answers at an interactive rate; the HUD and the panel say
at what scale. `render` and `bench` always draw the size asked for.

The panel is rebuilt by imgui on input, when what it shows changes and twice a second for its
figures; the frames between draw its last image (viewer/panel_image.py, PANEL_REFRESH_S).

Nothing changes, nothing is drawn: with the orbit paused, no input, no reload and no message,
the loop waits in glfwWaitEventsTimeout (woken by any input, or for the next shader-file poll)
instead of redrawing the same image, so an idle viewer costs ~0 % CPU; any event draws the
next frame at once (and REDRAW_AFTER_INPUT frames, so the panel settles after a click).

With `--frames N` the clock is fixed-step (1/60 s per frame) so a scripted run draws the same
frames on any machine; interactively it follows the wall clock. Shader files are polled for
changes every `HOT_RELOAD_PERIOD_S` of wall-clock time in both cases.
"""

from __future__ import annotations

import json
import logging
import signal
import sys
import time
import zlib
from pathlib import Path

from tessera.errors import TesseraError
from tessera.gl.window import NO_DISPLAY_MESSAGE, Window, display_available
from tessera.io import check_writable
from tessera.passes.shadow import relief_hud_line
from tessera.passes.text import text_scale
from tessera.viewer import keys, layout, screenshot
from tessera.viewer.camera import CameraController
from tessera.viewer.panel_image import PanelRebuilds
from tessera.viewer.render_scale import RenderScale, default_target_fps
from tessera.viewer.script import ScriptPlayer, load_script
from tessera.viewer.state import ViewerState, apply_action
from tessera.viewer.stats import WALL_CLOCK, FrameStats

log = logging.getLogger("tessera.viewer")

HOT_RELOAD_PERIOD_S = 0.25  # an edit shows within a second even at a few frames per second
FIXED_STEP_S = 1.0 / 60.0  # simulated time per frame in --frames runs
# A long stall (a shader rebuild, dragging the window) must not fling the camera, but on a
# software rasterizer a frame can take a second or two and the orbit should still keep time.
MAX_STEP_S = 1.0
MINIMISED_WAIT_S = 0.1
REDRAW_AFTER_INPUT = 2  # imgui answers a press in the frame after it (hover, release, focus)
# A cpu-finish timer (software rasterizers) ends every pass with glFinish: llvmpipe then cannot
# rasterize one pass while Python queues the next, and each pass drawn into the window stores
# and reloads its tiles. The viewer times one frame in this many with it (the panel says so);
# the others draw untimed. A GPU timer's queries stall nothing: it times every frame.
CPU_FINISH_TIMED_EVERY = 4
# Between inputs the panel is rebuilt this often (its FPS, plot and pass times change), and its
# last image drawn again in the frames between (viewer/panel_image.py; on llvmpipe a rebuild
# costs ~10 ms, drawing the image again ~1.8, the panel drawn every frame ~8.4). Any input, and
# any change to what it shows, rebuilds it in the next frame. `--frames` runs build it every
# frame, so a scripted frame does not depend on the wall clock.
PANEL_REFRESH_S = 0.5
DEFAULT_SIZE = (1280, 720)


def run_viewer(args) -> int:
    """Open the viewer for an argparse namespace of `tessera view` (also used by `tessera demo`)."""
    if not display_available():
        raise TesseraError("view", NO_DISPLAY_MESSAGE)
    frames = getattr(args, "frames", None)
    if frames is not None and frames < 1:
        raise TesseraError("--frames", f"must be at least 1, not {frames}")
    script_path = getattr(args, "script", None)
    events = load_script(script_path, frames) if script_path else []
    shot_path = getattr(args, "screenshot", None)
    final_shot = screenshot.check_output_png(shot_path) if shot_path else None
    shot_dir = Path(getattr(args, "screenshot_dir", None) or ".")
    if not shot_dir.is_dir():
        raise TesseraError(shot_dir, "screenshot folder does not exist")
    check_writable(shot_dir / "tessera-screenshot.png")

    from tessera.commands.args import scene_from_args, settings_from_args

    scene = scene_from_args(args)
    settings = settings_from_args(args, scene)  # the scene file's [shadows] where the flags leave them
    width, height = getattr(args, "size", None) or DEFAULT_SIZE
    window = Window(width, height, "tessera view", msaa=0, vsync=not getattr(args, "no_vsync", False),
                    debug=True, visible=True)
    try:
        viewer = Viewer(window, scene, settings, args, ScriptPlayer(events), shot_dir)
        try:
            return viewer.run(frames, final_shot)
        finally:
            viewer.release()
    finally:
        window.close()


class Viewer:
    def __init__(self, window: Window, scene, settings, args, script: ScriptPlayer, shot_dir: Path):
        from tessera.renderer import Renderer

        self.window = window
        self.glfw = window.glfw
        self.ctx = window.context.ctx
        self.args = args
        self.script = script
        self.shot_dir = shot_dir
        self.log_frames = bool(getattr(args, "log_frames", False))
        self.renderer = Renderer(window.context, scene, settings)
        from tessera.commands.args import print_notes
        from tessera.passes.lighting import dispatch_notes

        print_notes(self.renderer.gpu_scene.notes + dispatch_notes(settings))
        self.applied_settings = settings
        self.drawn_settings = None  # the settings of the last frame that drew without an error
        self.settings_error: str | None = None
        max_samples = int(window.context.caps.max_samples)
        camera = CameraController(scene.camera, float(getattr(args, "time", 0.0) or 0.0))
        camera.orbit.paused = bool(getattr(args, "paused", False))
        self.state = ViewerState(settings, camera, msaa=min(settings.msaa, max_samples), max_samples=max_samples,
                                 vsync=window.vsync, panel_visible=not getattr(args, "no_panel", False), scene=scene)
        self.stats = FrameStats()
        self.timer = self._make_timer()
        requested_fps = getattr(args, "target_fps", None)
        self.render_scale = RenderScale(default_target_fps(requested_fps, window.context.caps.software,
                                                           scripted=getattr(args, "frames", None) is not None))
        self.state.target_fps = self.render_scale.target_fps
        self.window_size: tuple[int, int] | None = None  # of the last frame drawn (the back buffer's)
        self._final_image = None  # --screenshot: the last frame's window image, read before its swap
        self.scene_target = None  # the 3D passes' multisampled target, at the render scale's size
        self._asked_msaa = self.state.msaa  # the MSAA the scene target was last made for
        self._redraw = 1  # frames still to draw whatever else happens (the first one; after input)
        self._drawn: tuple | None = None  # what the last frame showed (see _wants_frame)
        self.shader_errors: list[str] = []
        self.stop_signal = False
        self._scene_crc = self._window_crc = 0
        self._layout: dict = {}  # the last frame's overlay rectangles (--log-frames)
        self._tapped: list[str] = []
        self._drag_from: tuple[float, float] | None = None
        self._cursor: tuple[float, float] | None = None
        self._look = [0.0, 0.0]
        from tessera.viewer.panel import Panel

        self.panel = Panel(window, keep_image=getattr(args, "frames", None) is None)
        self.panel_rebuilds = PanelRebuilds(PANEL_REFRESH_S, REDRAW_AFTER_INPUT)
        self.key_table = keys.glfw_table(self.glfw)
        self._install_callbacks()
        self._previous_sigterm = signal.signal(signal.SIGTERM, self._on_sigterm)

    def _make_timer(self):
        try:
            from tessera.gl.timing import choose_timer
        except ImportError:
            return None  # frame wall time only, labelled WALL_CLOCK
        return choose_timer(self.window.context)

    # --- input -------------------------------------------------------------------------------

    def _install_callbacks(self) -> None:
        glfw, handle = self.glfw, self.window.handle
        glfw.set_key_callback(handle, self._on_key)
        glfw.set_char_callback(handle, self._on_char)
        glfw.set_cursor_pos_callback(handle, self._on_cursor)
        glfw.set_mouse_button_callback(handle, self._on_mouse_button)
        glfw.set_scroll_callback(handle, self._on_scroll)
        # The window uncovered, resized, focused: its pixels (or the panel's look) need a frame.
        glfw.set_window_refresh_callback(handle, lambda w: self._input())
        glfw.set_window_focus_callback(handle, lambda w, focused: self._input())

    def _input(self) -> None:
        """Something happened: draw the next frames even with the orbit paused (and rebuild the
        panel in them: imgui answers an event in the frame it sees it)."""
        self._redraw = REDRAW_AFTER_INPUT
        self.panel_rebuilds.input()

    def _on_char(self, window, char) -> None:
        self._input()
        self.panel.backend.char_callback(window, char)

    def _on_key(self, window, key, scancode, action, mods) -> None:
        self._input()
        self.panel.backend.keyboard_callback(window, key, scancode, action, mods)
        binding = self.key_table.get(key)
        if binding is None or action == self.glfw.REPEAT:
            return
        pressed = action == self.glfw.PRESS
        if pressed and self.panel.wants_keyboard():
            return  # typing into a panel field, not a shortcut
        if pressed or binding.hold:
            apply_action(self.state, binding.action, pressed)

    def _on_cursor(self, window, x, y) -> None:
        self._input()
        self.panel.backend.mouse_callback(window, x, y)
        self._cursor = (x, y)
        if self._drag_from is not None:
            self._look[0] += x - self._drag_from[0]
            self._look[1] += y - self._drag_from[1]
            self._drag_from = (x, y)

    def _on_mouse_button(self, window, button, action, mods) -> None:
        self._input()
        self.panel.backend.mouse_button_callback(window, button, action, mods)
        if action == self.glfw.PRESS and not self.panel.wants_mouse():
            # Where the last motion event put the cursor, not where it is now: one poll may hold
            # a press, motion and release together, and the live position is already the end.
            self._drag_from = self._cursor if self._cursor is not None else self.glfw.get_cursor_pos(window)
        elif action == self.glfw.RELEASE:
            self._drag_from = None

    def _on_scroll(self, window, x_offset, y_offset) -> None:
        self._input()
        self.panel.backend.scroll_callback(window, x_offset, y_offset)
        if not self.panel.wants_mouse():
            self.state.camera.scale_speed(y_offset)

    def _on_sigterm(self, signum, frame) -> None:
        self.stop_signal = True  # finish the frame, save --screenshot, close cleanly

    def _play_script(self, frame: int) -> None:
        for event in self.script.due(frame):
            log.info("script line %d: frame %d %s", event.line, frame, event.describe())
            if event.mode == "resize":
                self.state.resize_to = event.size
            elif event.mode == "up":
                apply_action(self.state, event.binding.action, False)
            else:
                apply_action(self.state, event.binding.action, True)
                if event.mode == "tap" and event.binding.hold:
                    self._tapped.append(event.binding.action)

    # --- requests ----------------------------------------------------------------------------

    def _carry_out_requests(self) -> None:
        state = self.state
        if state.vsync != self.window.vsync:
            self.window.set_vsync(state.vsync)
            self._note(f"vsync {'on' if state.vsync else 'off'}")
        if state.target_fps != self.render_scale.target_fps:
            self.render_scale.retarget(state.target_fps)
            self._note(self.render_scale.describe(self.window.framebuffer_size()))
        if state.resize_to is not None:
            self.glfw.set_window_size(self.window.handle, *state.resize_to)
            self.window.refresh_sizes()  # this frame draws at the new size, as before its event arrives
            state.resize_to = None
        if state.reload_requested or state.reload_poll_due:
            manual = state.reload_requested
            state.reload_requested = state.reload_poll_due = False
            self._reload_shaders(manual)
        if state.settings.msaa != state.msaa:  # the settings record what the target asks for
            state.update_settings(msaa=state.msaa)  # (the note comes with the new target: what it got)
        if state.settings != self.applied_settings:
            try:
                self.renderer.settings = state.settings  # compiles what the new settings draw with
            except TesseraError as exc:
                self._refuse_settings(exc)
                return
            self.applied_settings = state.settings

    def _refuse_settings(self, exc: TesseraError) -> None:
        """A toggle needs a program that does not compile (a broken edit not yet built): stay on
        the last settings that drew, and say why, instead of closing the window."""
        if self.drawn_settings is None:
            raise exc  # nothing ever drew: the user's shaders are broken from the start
        message = exc.one_line()
        log.error("cannot switch: %s; keeping the previous settings", message)
        self.state.note(f"cannot switch: {message}")
        self.settings_error = message
        if self.timer is not None:  # the failed frame left the timer inside a frame: start afresh
            self.timer.release()
            self.timer = self._make_timer()
        self.state.settings = self.applied_settings = self.drawn_settings
        self.renderer.settings = self.drawn_settings

    def _reload_shaders(self, manual: bool) -> None:
        errors = list(self.renderer.reload_shaders() or [])
        if self.renderer.reloaded:  # an edited file rebuilt (or failed): the image may differ
            self._input()
        if not errors:
            self.settings_error = None  # a fixed edit: the refused switch may be tried again
        if errors != self.shader_errors:
            # The program library has logged each failure with its file:line already.
            self._note(f"{len(errors)} shader program(s) failing; the last good ones keep drawing"
                       if errors else "shaders rebuilt without errors")
        elif manual:
            self._note("shaders reloaded" + (f"; {len(errors)} still failing" if errors else ""))
        self.shader_errors = errors

    def _note(self, text: str) -> None:
        log.info("%s", text)
        self.state.note(text)

    def _ensure_targets(self, size: tuple[int, int], scene_size: tuple[int, int]) -> None:
        from tessera.gl.targets import OffscreenTarget, msaa_text

        srgb = self.renderer.output_srgb
        self.window_size = size
        # The render scale's last rung turns the asked-for MSAA off (the HUD says so).
        self.render_scale.msaa_rung = self.state.msaa > 1
        msaa = self.state.msaa if self.render_scale.state[1] else 0
        target, samples = self.scene_target, _target_samples(msaa, self.ctx)
        if target is not None and target.size == scene_size and target.samples == samples:
            return
        if target is not None:
            target.release()
        self.scene_target = OffscreenTarget(self.ctx, scene_size, msaa, name="viewer", srgb=srgb)
        asked_before, self._asked_msaa = self._asked_msaa, self.state.msaa
        if target is not None and asked_before != self.state.msaa:  # the user's change, not the scale's
            self._note(msaa_text(self.state.msaa, self.scene_target.samples_used))

    def _present(self, size: tuple[int, int]):
        """The Present step of the frame (renderer.Present): the 3D image into the window's back
        buffer in one blit (bilinear where it is smaller), a multisampled one resolved at its own
        size first (GL blits no multisampled image to another size or format)."""
        from tessera.gl.targets import blit
        from tessera.renderer import Present

        scene, screen = self.scene_target, self.ctx.screen

        def run() -> None:
            source = scene.fbo
            if scene.samples:
                scene.resolve()
                source = scene.resolve_fbo
            blit(self.ctx, source, scene.size, screen, size)

        return Present(run, screen, size)

    # --- the loop ----------------------------------------------------------------------------

    def run(self, frames: int | None, final_shot: Path | None) -> int:
        fixed_step = frames is not None
        frame = 0
        last_time = time.perf_counter()
        next_poll = last_time + HOT_RELOAD_PERIOD_S
        while not (self.window.should_close() or self.state.quit_requested or self.stop_signal):
            self._play_script(frame + 1)
            now = time.perf_counter()
            if now >= next_poll:
                next_poll = now + HOT_RELOAD_PERIOD_S
                self.state.reload_poll_due = True
            self._carry_out_requests()
            size = self.window.framebuffer_size()
            if size[0] == 0 or size[1] == 0:  # minimised: nothing to draw into, nothing to count
                self.glfw.wait_events_timeout(MINIMISED_WAIT_S)
                last_time = time.perf_counter()
                continue
            if not fixed_step and not self._wants_frame(size):
                # Nothing to show that is not on screen already: sleep until an event arrives or
                # the next shader-file poll is due. The idle time is no frame's time.
                self.glfw.wait_events_timeout(max(0.0, next_poll - time.perf_counter()))
                last_time = time.perf_counter()
                continue
            self._redraw = max(0, self._redraw - 1)
            # Frame 1 is drawn at the start time (like `tessera render --time T`); each later
            # frame first moves time on by the step since the previous one.
            if frame > 0:
                self._advance_camera(FIXED_STEP_S if fixed_step else min(now - last_time, MAX_STEP_S))
            try:
                self._draw_frame(size)
            except TesseraError as exc:  # a program built on first use failed: not this frame
                self._refuse_settings(exc)
                continue
            self.drawn_settings = self.state.settings
            self._drawn = self._showing(size)
            if self.state.screenshot_requested:
                self.state.screenshot_requested = False
                self._save_timestamped()
            if self.log_frames:
                self._window_crc = zlib.crc32(self._window_image().tobytes())
            if final_shot is not None:  # any frame may be the last (a quit, SIGTERM, closing the window)
                self._final_image = self._window_image()  # after the swap the back buffer is undefined
            self.window.swap_and_poll()
            frame += 1
            end = time.perf_counter()
            frame_ms = (end - last_time) * 1000.0
            self.stats.add_frame(frame_ms)
            if self.render_scale.add_frame(frame_ms):
                self._input()  # show the new scale even if the orbit is paused meanwhile
            last_time = end
            self._collect_timer()
            if self.log_frames:
                self._log_frame(frame)
            if frames is not None and frame >= frames:
                break
        if final_shot is not None:
            if self._final_image is None:
                raise TesseraError(final_shot, "no frame was drawn (the window stayed minimised)")
            path = screenshot.save(self._final_image, final_shot)
            print(f"tessera: screenshot {path.resolve()}", flush=True)
        return 0

    def _showing(self, size: tuple[int, int]) -> tuple:
        """What a frame shows beyond the camera: if none of it changed, neither did the image."""
        return size, self.state.settings, self.state.msaa, self.state.panel_visible, self.state.help_visible, \
            tuple(self.state.messages), tuple(self.shader_errors), self.settings_error, self.render_scale.state

    def _wants_frame(self, size: tuple[int, int]) -> bool:
        """Whether the next frame would differ from the last one drawn (or was asked for)."""
        state = self.state
        moving = not state.camera.orbit.paused or state.held_moves or any(self._look) or self._tapped
        return bool(self._redraw or moving or not self.script.finished or self._drawn != self._showing(size)
                    or state.screenshot_requested or state.resize_to is not None)

    def _advance_camera(self, dt: float) -> None:
        look, self._look = self._look, [0.0, 0.0]
        self.state.camera.look(*look)
        self.state.camera.advance(dt, set(self.state.held_moves))
        for action in self._tapped:  # a scripted tap of a movement key lasts one frame
            apply_action(self.state, action, False)
        self._tapped = []

    def _draw_frame(self, size: tuple[int, int]) -> None:
        scene_size = self.render_scale.pixels(size)
        self._ensure_targets(size, scene_size)
        camera = self.state.camera
        ui_scale = self.window.framebuffer_scale()[0]  # framebuffer pixels per imgui unit (HiDPI: 2)
        wanted = self.panel.wanted_width() * ui_scale if self.state.panel_visible else None
        plan = layout.plan_overlays(size, wanted, text_scale(size[1]))
        hud = self._hud(size) | {"max_width": plan.hud_max_width}
        # The camera of the window's shape, whatever the 3D passes' rounded size makes of it.
        view = self._camera_view(size) or self.renderer.camera_at(camera.orbit.t, size)
        self.renderer.render(self.scene_target.fbo, scene_size, camera.orbit.t, timer=self._frame_timer(), hud=hud,
                             camera=view, present=self._present(size))
        if self.log_frames:  # the scene alone, before the panel or an error banner covers part of it
            self._scene_crc = zlib.crc32(self._window_image().tobytes())
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, *size)
        extent = self.renderer.overlay_extent
        hud_rect = layout.Rect(*extent) if extent else None
        panel, banner = layout.place_panel(plan, hud_rect), layout.place_banner(size, hud_rect)
        panel, banner = panel.scaled(1 / ui_scale), banner.scaled(1 / ui_scale)
        showing = (self._showing(size), panel, banner)
        reuse = self.panel.image is not None and not self.panel_rebuilds.needed(time.perf_counter(), showing)
        info = None if reuse else self._panel_info()
        self.panel.draw(self.state, self.stats, info, panel, banner, size, reuse=reuse)
        self._layout = self._layout_report(size, hud_rect, ui_scale)

    def _layout_report(self, size, hud_rect, ui_scale: float) -> dict:
        """Where this frame's overlays went (framebuffer pixels) and what was clipped: the
        `tessera: layout` line of --log-frames, which the layout tests read."""
        report = self.panel.report
        rect = lambda r: r.scaled(ui_scale).as_list() if r is not None else None
        return {"window": list(size), "hud": hud_rect.as_list() if hud_rect else None, "panel": rect(report["panel"]),
                "help": rect(report["help"]), "help_scroll": report["help_scroll"],
                "help_pairs": report.get("help_pairs"), "clipped": report["clipped"]}

    def _camera_view(self, size: tuple[int, int]):
        """None in orbit mode (the renderer follows the scene's orbit), else the free camera."""
        pose = self.state.camera.pose()
        if pose is None:
            return None
        from tessera.passes.frame import CameraView

        lens = self.state.camera.scene_camera
        return CameraView.look_at(pose[0], pose[1], lens.fov_deg, size[0] / max(size[1], 1), lens.near, lens.far)

    def _hud(self, size: tuple[int, int]) -> dict:
        fps, latest = self.stats.fps(), self.stats.latest_ms()
        hud = {"timing": WALL_CLOCK, "lines": [self.state.camera.describe()],
               "samples_used": self.scene_target.samples_used}
        caps = self.window.context.caps
        relief = relief_hud_line(self.state.settings, self.state.settings.lod_policy(caps.renderer, caps.software))
        if relief is not None:
            hud["lines"].append(relief)
        if self.render_scale.enabled:  # off, the 3D passes draw at the window's size, as always
            hud.update(render_scale=self.render_scale.describe(size),
                       render_scale_short=f"scale {self.render_scale.scale * 100:.0f}%")
        if fps is not None:
            hud.update(fps=fps, frame_ms=latest)
        if self.shader_errors:
            hud["lines"].append(f"{len(self.shader_errors)} shader program(s) failing: see the panel or log")
        return hud

    def _panel_info(self) -> dict:
        caps = self.window.context.caps
        errors = self.shader_errors + ([f"cannot switch: {self.settings_error}"] if self.settings_error else [])
        off = {name: reason for name in self.state.settings.techniques if (reason := self.renderer.off_reason(name, self.state.settings))}
        return {"renderer": caps.renderer, "software": caps.software, "errors": errors, "off": off,
                "timed_every": self._timed_every(),
                "render_scale": self.render_scale.describe(self.window_size)}

    def _timed_every(self) -> int:
        """One frame in how many is timed (see CPU_FINISH_TIMED_EVERY)."""
        return CPU_FINISH_TIMED_EVERY if self.timer is not None and self.timer.method == "cpu-finish" else 1

    def _frame_timer(self):
        """The timer for this frame, or None for an untimed one."""
        return self.timer if self.stats.frames % self._timed_every() == 0 else None

    def _collect_timer(self) -> None:
        if self.timer is None:
            return
        for record in self.timer.collect():
            self.stats.add_passes(record.passes_ms, self.timer.method)
            if record.primitives:
                self.stats.primitives = sum(record.primitives.values())

    def _log_frame(self, frame: int) -> None:
        """One line per frame for scripted runs. `scene=` and `window=` are CRCs of the rendered
        scene and of the window image (scene plus panel/banner), so a test can tell that frames keep
        coming and what changed, e.g. that a broken shader edit leaves the scene as it was;
        `render_scale=` and `scene_size=` what the 3D passes drew at."""
        settings = self.state.settings
        window = self._window_crc  # read before the swap
        print(f"tessera: frame {frame} {self.stats.latest_ms():.1f} ms view={settings.view} "
              f"techniques={','.join(sorted(settings.techniques)) or 'none'} lod={settings.lod} "
              f"camera={self.state.camera.mode} shader_errors={len(self.shader_errors)} "
              f"scene={self._scene_crc:08x} window={window:08x} "
              f"render_scale={self.render_scale.scale * 100:.0f}% scene_size={'x'.join(map(str, self.scene_target.size))}",
              file=sys.stderr, flush=True)
        print(f"tessera: layout {json.dumps({'frame': frame, **self._layout})}", file=sys.stderr, flush=True)

    # --- screenshots -------------------------------------------------------------------------

    def _window_image(self):
        return screenshot.read_back_buffer_rgb(self.ctx, self.window_size)

    def _save_timestamped(self) -> None:
        path = screenshot.save(self._window_image(), screenshot.timestamped_path(self.shot_dir))
        print(f"tessera: screenshot {path.resolve()}", flush=True)
        self.state.note(f"saved {path}")

    def release(self) -> None:
        signal.signal(signal.SIGTERM, self._previous_sigterm)
        self.panel.release()
        if self.scene_target is not None:
            self.scene_target.release()
        if self.timer is not None:
            self.timer.release()
        self.renderer.release()


def _target_samples(msaa: int, ctx) -> int:
    """What OffscreenTarget makes of an MSAA request, so a no-op request keeps the target."""
    return min(int(msaa), ctx.max_samples) if msaa > 1 else 0
