"""Viewer GL tier: `tessera view` in a real window on Xvfb, driven by --frames/--script.

The test starts its own Xvfb on a free display (Xvfb picks it: -displayfd), so nothing depends on
the machine's display. One scripted run visits every debug view and toggles techniques, the
camera and the panel, writing a screenshot (F12) per step; the tests below then check each
screenshot against the others — views differ from the lit image in the way the view says,
turning shadows off brightens the image, a reset camera gives back the first image exactly.
Images are 320x180 at a fixed LOD with a small shadow map: llvmpipe is slow with tessellation.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tessera.passes import VIEWS
from tessera.viewer.keys import VIEW_KEY_BY_NAME

SIZE = (320, 180)
FAST = ["--size", f"{SIZE[0]}x{SIZE[1]}", "--lod", "fixed:1", "--shadow-map-size", "512", "--msaa", "0"]
SCENE_ARGS: list[str] = []  # the default scene


@pytest.fixture(scope="module")
def xvfb_env():
    """Environment for subprocesses with DISPLAY pointing at a private Xvfb."""
    with private_xvfb("1280x720x24") as env:
        yield env


@contextlib.contextmanager
def private_xvfb(screen: str):
    """A private Xvfb with one screen of `screen` (WxHxDepth); yields the subprocess environment."""
    read_fd, write_fd = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_fd), "-screen", "0", screen, "-nolisten", "tcp"],
                              pass_fds=(write_fd,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_fd)
    try:
        with os.fdopen(read_fd) as pipe:
            number = pipe.readline().strip()  # written once the server accepts connections
        assert number.isdigit(), "Xvfb did not start (is the xvfb package installed?)"
        env = {k: v for k, v in os.environ.items() if k != "WAYLAND_DISPLAY"}
        env["DISPLAY"] = f":{number}"
        yield env
    finally:
        server.terminate()
        server.wait(timeout=10)


def view(env, *args, timeout=120, cwd=None):
    command = [sys.executable, "-m", "tessera", "view", *SCENE_ARGS, *args]
    return subprocess.run(command, env=env, cwd=cwd, capture_output=True, text=True, timeout=timeout)


def screenshot_paths(stdout: str) -> list[Path]:
    return [Path(line.split(" ", 2)[2]) for line in stdout.splitlines() if line.startswith("tessera: screenshot ")]


def load(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)


def mean_diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).mean())


def share(mask: np.ndarray) -> float:
    return float(mask.mean())


# --- one scripted run, many checks -------------------------------------------------------------

DEBUG_VIEWS = [name for name in VIEWS if name != "lit"]

# One entry per frame drawn: (keys pressed before it is drawn, name of the F12 screenshot taken
# after it, or None). Each debug view gets a frame, its key read from the viewer's key map.
STEPS = [
    ([], "lit"),
    *[([VIEW_KEY_BY_NAME[name]], name) for name in DEBUG_VIEWS],
    (["0", "3"], "no-shadows"),
    (["3", "1"], "no-displacement"),
    (["1", "C"], "free-start"),
    (["]"] * 16 + ["W down"], None),  # 1.25^16 = 35x the fly speed, then hold W for one frame
    (["W up"], "moved"),
    (["R"], "reset"),
    (["F1"], "panel"),  # every panel section is open: this frame runs all of the panel's widgets
    (["F1", "F8", "F7"], "msaa"),  # MSAA off -> 2 (a new target; llvmpipe makes it 4), vsync off
    (["G"], "height-normals"),
    (["resize 240x135"], None),
    ([], None),  # the resize reaches the framebuffer size by the frame after
    ([], "resized"),
]
FRAMES = len(STEPS)


def script_text() -> str:
    lines = ["# written by test_viewer_window.py"]
    for frame, (keys, name) in enumerate(STEPS, start=1):
        lines += [f"{frame} {key}" for key in keys]
        if name:
            lines.append(f"{frame} F12  # {name}")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def scripted(xvfb_env, tmp_path_factory):
    folder = tmp_path_factory.mktemp("viewer-scripted")
    script = folder / "steps.txt"
    script.write_text(script_text())
    final = folder / "final.png"
    # text off: the HUD's FPS digits change from run to run and would blur the comparisons.
    result = view(xvfb_env, *FAST, "--techniques", "displacement,lighting,shadows,normalmap", "--paused",
                  "--no-panel", "--frames", str(FRAMES), "--script", str(script), "--screenshot", str(final),
                  "--screenshot-dir", str(folder), "--time", "3.0", timeout=240)
    assert result.returncode == 0, result.stderr
    paths = screenshot_paths(result.stdout)
    names = [name for _, name in STEPS if name]
    assert len(paths) == len(names) + 1, result.stdout  # one per F12, then --screenshot
    assert paths[-1] == final.resolve()
    shots = {name: load(path) for name, path in zip(names, paths)}
    return shots, load(final), result


def test_lit_frame_is_a_picture_of_the_scene(scripted):
    shots, _, _ = scripted
    lit = shots["lit"]
    assert lit.shape == (SIZE[1], SIZE[0], 3)
    assert lit.std() > 20, "the lit frame is nearly uniform"


@pytest.mark.parametrize("view_name", DEBUG_VIEWS)
def test_each_debug_view_changes_the_image(scripted, view_name):
    shots, _, _ = scripted
    assert mean_diff(shots[view_name], shots["lit"]) > 8.0, view_name


def test_views_differ_from_each_other(scripted):
    shots, _, _ = scripted
    for i, a in enumerate(DEBUG_VIEWS):
        for b in DEBUG_VIEWS[i + 1:]:
            assert mean_diff(shots[a], shots[b]) > 4.0, (a, b)


def test_wireframe_views_draw_lines_and_only_one_keeps_the_shading(scripted):
    shots, _, _ = scripted
    lit, over, alone = shots["lit"], shots["wireframe"], shots["wireframe-only"]
    # Lines are WIRE_COLOR (0.1, 1.0, 0.3); alone they are blended with black only.
    greenish = (over[..., 1] > 200) & (over[..., 0] < 60)
    assert 0.02 < share(greenish) < 0.9, "wireframe over the shaded scene: some pixels are lines, not all"
    assert share(over[..., 0] > 60) > 0.05, "wireframe over the shaded scene keeps the shading between lines"
    assert share(alone[..., 0] > 35) < 0.005, "wireframe alone: nothing but lines on black"
    assert share(alone[..., 1] > 128) > 0.05
    assert share(lit[..., 0] > 60) > 0.2


def test_shadowmap_view_is_grey(scripted):
    shots, _, _ = scripted
    image = shots["shadowmap"]
    assert np.abs(image[..., 0] - image[..., 1]).max() <= 2 and np.abs(image[..., 1] - image[..., 2]).max() <= 2


def test_turning_shadows_off_brightens_the_image(scripted):
    shots, _, _ = scripted
    brighter = shots["no-shadows"].mean() - shots["lit"].mean()
    assert brighter > 1.0
    assert (shots["no-shadows"] >= shots["lit"] - 3).all(), "removing shadows must never darken a pixel"


def test_displacement_toggle_changes_the_image(scripted):
    shots, _, _ = scripted
    assert mean_diff(shots["no-displacement"], shots["lit"]) > 1.0


def test_free_fly_starts_where_the_orbit_is_moves_and_reset_restores_the_first_frame(scripted):
    shots, _, _ = scripted
    assert mean_diff(shots["free-start"], shots["lit"]) < 0.5, "switching to free-fly must not move the camera"
    assert mean_diff(shots["moved"], shots["lit"]) > 5.0
    assert np.array_equal(shots["reset"], shots["lit"]), "R must return to the orbit at the start time"


def test_panel_covers_the_right_side_and_nothing_else(scripted):
    """The panel sits at the right (the renderer's HUD owns the top-left corner)."""
    shots, _, _ = scripted
    panel, lit = shots["panel"], shots["lit"]
    assert mean_diff(panel[:60, -150:], lit[:60, -150:]) > 10.0
    assert np.array_equal(panel[:, :100], lit[:, :100])


def test_msaa_key_smooths_edges_only(scripted):
    shots, _, _ = scripted
    difference = np.abs(shots["msaa"] - shots["lit"]).max(axis=2)
    assert difference.any(), "F8 must change the MSAA level of the target"
    assert share(difference > 0) < 0.25 and mean_diff(shots["msaa"], shots["lit"]) < 2.0, "only edges change"


def test_normals_key_switches_to_height_derivatives(scripted):
    shots, _, _ = scripted
    assert mean_diff(shots["height-normals"], shots["msaa"]) > 0.5


def test_resize_and_final_screenshot(scripted):
    shots, final, _ = scripted
    assert shots["resized"].shape == (135, 240, 3)
    assert np.array_equal(final, shots["resized"]), "--screenshot saves the last frame the window showed"


def test_every_frame_was_logged_without_shader_errors(scripted):
    _, _, result = scripted
    assert "Traceback" not in result.stderr
    assert "GL: " not in result.stderr, "KHR_debug reported a problem"


# --- all techniques, unscripted ---------------------------------------------------------------

def test_subroutine_dispatch_switches_views_and_techniques_to_the_same_pictures(scripted, xvfb_env, tmp_path):
    """`--dispatch subroutines` in the window: the scripted run's first views and its shadows
    toggle, switched by subroutine uniforms, give the variants' screenshots. Not bit for bit:
    two viewer runs of the same script differ in one silhouette pixel now and then (seen with
    variants on both sides too: pixel (82, 108) of the lit frame, by 52), so a handful may differ."""
    shots, _, _ = scripted
    steps = [([], "lit"), ([VIEW_KEY_BY_NAME["normals"]], "normals"), ([VIEW_KEY_BY_NAME["tesslevel"]], "tesslevel"),
             (["0", "3"], "no-shadows")]
    lines = [f"{frame} {key}" for frame, (keys, _) in enumerate(steps, start=1) for key in keys]
    lines += [f"{frame} F12" for frame in range(1, len(steps) + 1)]
    script = tmp_path / "steps.txt"
    script.write_text("\n".join(sorted(lines, key=lambda line: int(line.split()[0]))) + "\n")
    result = view(xvfb_env, *FAST, "--dispatch", "subroutines", "--techniques", "displacement,lighting,shadows,normalmap",
                  "--paused", "--no-panel", "--frames", str(len(steps)), "--script", str(script),
                  "--screenshot-dir", str(tmp_path), "--time", "3.0", timeout=240)
    assert result.returncode == 0, result.stderr
    paths = screenshot_paths(result.stdout)
    assert len(paths) == len(steps), result.stdout
    for (_, name), path in zip(steps, paths):
        differing = np.abs(load(path) - shots[name]).max(axis=2) > 0
        assert differing.sum() <= 4, f"{name}: {differing.sum()} pixels differ"


def test_frames_and_screenshot_with_all_techniques_match_a_headless_render(xvfb_env, tmp_path):
    """30 frames along the orbit, then the window's image: the same picture `tessera render`
    makes at the time of the last frame (frame N is drawn at (N-1)/60 s), apart from the HUD,
    whose FPS line only the viewer has (it sits in the top-left corner, so compare the bottom)."""
    shot = tmp_path / "view.png"
    result = view(xvfb_env, *FAST, "--techniques", "all", "--no-panel", "--frames", "30", "--screenshot", str(shot),
                  timeout=240)
    assert result.returncode == 0, result.stderr
    assert screenshot_paths(result.stdout) == [shot.resolve()]
    headless = tmp_path / "render.png"
    render = subprocess.run([sys.executable, "-m", "tessera", "render", *SCENE_ARGS, *FAST, "--techniques", "all",
                             "--time", repr(29 / 60), "--out", str(headless)],
                            env=xvfb_env, capture_output=True, text=True, timeout=120)
    assert render.returncode == 0, render.stderr
    window, alone = load(shot), load(headless)
    assert window.shape == alone.shape == (SIZE[1], SIZE[0], 3)
    bottom = slice(SIZE[1] // 2, SIZE[1])
    differing = np.abs(window[bottom] - alone[bottom]).max(axis=2) > 8
    assert share(differing) < 0.01 and mean_diff(window[bottom], alone[bottom]) < 1.0
    start = subprocess.run([sys.executable, "-m", "tessera", "render", *SCENE_ARGS, *FAST, "--techniques", "all",
                            "--time", "0", "--out", str(tmp_path / "t0.png")], env=xvfb_env, capture_output=True,
                           text=True, timeout=120)
    assert start.returncode == 0, start.stderr
    assert mean_diff(window[bottom], load(tmp_path / "t0.png")[bottom]) > 2.0, "the orbit moved during the 30 frames"


# --- hot reload --------------------------------------------------------------------------------

class LineLog:
    """Collects a subprocess's stderr lines (with arrival times) on a thread, so the test can wait
    for a line while the viewer keeps running."""

    def __init__(self, stream):
        import threading

        self.lines: list[tuple[float, str]] = []
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream) -> None:
        import time

        for line in stream:
            with self._cond:
                self.lines.append((time.monotonic(), line.rstrip("\n")))
                self._cond.notify_all()

    def wait_for(self, predicate, timeout: float, start: int = 0) -> tuple[int, float, str]:
        """The first line from index `start` that satisfies `predicate`: (index, time, text)."""
        import time

        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for index in range(start, len(self.lines)):
                    if predicate(self.lines[index][1]):
                        return (index, *self.lines[index])
                remaining = deadline - time.monotonic()
                if remaining <= 0 or not self._thread.is_alive() and start >= len(self.lines):
                    text = "\n".join(line for _, line in self.lines[-20:])
                    raise AssertionError(f"no matching line within {timeout} s; last lines:\n{text}")
                self._cond.wait(min(remaining, 0.2))

    def text(self) -> str:
        return "\n".join(line for _, line in self.lines)


def frame_fields(line: str) -> dict | None:
    if not line.startswith("tessera: frame "):
        return None
    fields = dict(part.split("=", 1) for part in line.split() if "=" in part)
    fields["frame"] = int(line.split()[2])
    return fields


def test_hot_reload_keeps_drawing_through_a_broken_edit_and_picks_up_the_fix(xvfb_env, tmp_path):
    import shutil
    import signal
    import time

    from tessera.gl.programs import SHADER_ROOT

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, shaders)
    stage = shaders / "lighting" / "lit.frag"
    good_source = stage.read_text()
    env = dict(xvfb_env, TESSERA_SHADER_DIR=str(shaders))
    final = tmp_path / "final.png"
    command = [sys.executable, "-m", "tessera", "view", *SCENE_ARGS, *FAST, "--techniques", "lighting", "--paused",
               "--no-panel", "--log-frames", "--frames", "5000", "--screenshot", str(final)]
    viewer = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
    try:
        log = LineLog(viewer.stderr)
        start, _, first = log.wait_for(lambda l: (frame_fields(l) or {}).get("frame") == 2, timeout=60)
        good = frame_fields(first)

        lines = good_source.splitlines()
        broken = "\n".join([lines[0], "this line is not GLSL;", *lines[1:]]) + "\n"
        edited_at = time.monotonic()
        stage.write_text(broken)
        index, seen_at, error = log.wait_for(lambda l: "lit.frag:2:" in l, timeout=30, start=start)
        latency = seen_at - edited_at
        assert str(stage) in error, error  # file:line of the user's copy, not the packaged shader
        # It keeps drawing the scene with the last good program, the error banner on top.
        after = index
        for _ in range(3):
            after, _, line = log.wait_for(lambda l: frame_fields(l) is not None, timeout=30, start=after + 1)
            fields = frame_fields(line)
            assert fields["shader_errors"] != "0" and fields["scene"] == good["scene"], line
        assert fields["window"] != good["window"], "the error banner shows while the edit is broken"

        stage.write_text(good_source)
        fixed, _, line = log.wait_for(lambda l: (frame_fields(l) or {}).get("shader_errors") == "0",
                                      timeout=30, start=after + 1)
        assert frame_fields(line)["scene"] == good["scene"]
        assert frame_fields(line)["window"] == good["window"], "the banner goes once the fix compiles"
        viewer.send_signal(signal.SIGTERM)  # a clean stop: finish the frame, save --screenshot
        assert viewer.wait(timeout=60) == 0, log.text()
    finally:
        if viewer.poll() is None:
            viewer.kill()
            viewer.wait()
    assert final.is_file()
    frames = [frame_fields(l)["frame"] for _, l in log.lines if frame_fields(l)]
    assert frames == list(range(1, len(frames) + 1)), "every frame was drawn and logged, none skipped"
    print(f"hot reload: broken edit reported {latency:.2f} s after the write")
    assert latency < 5.0, f"the broken edit took {latency:.2f} s to show (the target is about a second)"


def test_a_users_technique_toggles_by_its_key_and_hot_reloads_with_its_last_good_version(xvfb_env, tmp_path):
    """Issue 14: the example technique from a folder outside the package gets the next free key
    (F6), its GLSL edit shows, a broken edit of its Python is one line naming the file and line
    while the last good version keeps drawing, and the fix loads."""
    import os
    import shutil
    import signal

    folder = tmp_path / "mine"
    shutil.copytree(Path(__file__).resolve().parents[2] / "examples" / "techniques" / "fog", folder / "fog")
    glsl, module = folder / "fog" / "fog.glsl", folder / "fog" / "fog.py"
    good_glsl, good_module = glsl.read_text(), module.read_text()

    def rewrite(path, text):  # a later mtime than the last write, whatever the clock's resolution
        before = path.stat().st_mtime_ns
        path.write_text(text)
        os.utime(path, ns=(before + 2_000_000_000,) * 2)

    script = tmp_path / "press.txt"
    script.write_text("2 F6\n")
    command = [sys.executable, "-m", "tessera", "view", *SCENE_ARGS, *FAST, "--technique-path", str(folder),
               "--techniques", "lighting", "--fog-density", "0.15", "--paused", "--no-panel", "--log-frames",
               "--frames", "5000", "--script", str(script)]
    viewer = subprocess.Popen(command, env=xvfb_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
    try:
        log = LineLog(viewer.stderr)
        _, _, line = log.wait_for(lambda l: (frame_fields(l) or {}).get("frame") == 1, timeout=60)
        without = frame_fields(line)
        index, _, line = log.wait_for(lambda l: (frame_fields(l) or {}).get("frame") == 3, timeout=60)
        fogged = frame_fields(line)
        assert fogged["techniques"] == "fog,lighting" and fogged["scene"] != without["scene"], line

        rewrite(glsl, good_glsl.replace("u_fog_density * distance", "3.0 * u_fog_density * distance"))
        index, _, line = log.wait_for(lambda l: (frame_fields(l) or {}).get("scene") not in (None, fogged["scene"]),
                                      timeout=30, start=index + 1)
        thicker = frame_fields(line)
        assert thicker["shader_errors"] == "0", line

        broken = good_module.replace("    def bind(self, frame) -> dict:", "    undefined_name\n\n    def bind(self, frame) -> dict:")
        rewrite(module, broken)
        bad_line = broken.splitlines().index("    undefined_name") + 1
        index, _, error = log.wait_for(lambda l: f"{module}:{bad_line}: NameError" in l, timeout=30, start=index + 1)
        for _ in range(3):  # it keeps drawing the last good version
            index, _, line = log.wait_for(lambda l: frame_fields(l) is not None, timeout=30, start=index + 1)
            assert frame_fields(line)["scene"] == thicker["scene"] and frame_fields(line)["shader_errors"] == "1", line

        rewrite(module, good_module)
        index, _, line = log.wait_for(lambda l: (frame_fields(l) or {}).get("shader_errors") == "0", timeout=30, start=index + 1)
        assert frame_fields(line)["scene"] == thicker["scene"], line
        viewer.send_signal(signal.SIGTERM)
        assert viewer.wait(timeout=60) == 0, log.text()
    finally:
        if viewer.poll() is None:
            viewer.kill()
            viewer.wait()


def test_switching_to_a_view_whose_shader_is_broken_keeps_the_previous_view(xvfb_env, tmp_path):
    """The TBN view's line shader is broken before the viewer starts; it is only built when
    the view is first shown. Pressing B must not close the window: the lit view stays, the
    error is logged with its file:line, and every frame is still drawn."""
    import shutil

    from tessera.gl.programs import SHADER_ROOT

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, shaders)
    stage = shaders / "debug" / "tbn.vert"
    lines = stage.read_text().splitlines()
    stage.write_text("\n".join([lines[0], "not glsl at all;", *lines[1:]]) + "\n")
    script = tmp_path / "press.txt"
    script.write_text(f"2 {VIEW_KEY_BY_NAME['tbn']}\n")
    env = dict(xvfb_env, TESSERA_SHADER_DIR=str(shaders))
    result = subprocess.run([sys.executable, "-m", "tessera", "view", *SCENE_ARGS, *FAST, "--techniques", "lighting",
                             "--no-panel", "--frames", "4", "--script", str(script), "--log-frames"],
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert f"{stage}:2:" in result.stderr and "cannot switch" in result.stderr
    frames = [frame_fields(l) for l in result.stderr.splitlines() if frame_fields(l)]
    assert [f["frame"] for f in frames] == [1, 2, 3, 4]
    assert {f["view"] for f in frames} == {"lit"}


# --- bad input stops before the window opens ---------------------------------------------------

def test_bad_script_line_stops_with_file_and_line(xvfb_env, tmp_path):
    script = tmp_path / "drive.txt"
    script.write_text("1 F3\n2 F99\n")
    result = view(xvfb_env, *FAST, "--frames", "5", "--script", str(script), timeout=60)
    assert result.returncode == 2
    assert result.stderr.strip() == f"tessera: {script}:2: unknown key or action 'F99' (see `tessera view --help`)"


def test_unwritable_screenshot_path_stops_before_drawing(xvfb_env, tmp_path):
    target = tmp_path / "missing-folder" / "shot.png"
    result = view(xvfb_env, *FAST, "--frames", "1", "--screenshot", str(target), timeout=60)
    assert result.returncode == 2
    assert "does not exist" in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not target.parent.exists()


# --- real X input ------------------------------------------------------------------------------

class FakeInput:
    """Key presses and mouse drags through the XTEST extension, so they arrive the way a
    person's do: X server -> GLFW callbacks -> the viewer's key map (scripts skip that path)."""

    def __init__(self, display: str):
        import ctypes

        self.ct = ctypes
        self.x11 = ctypes.CDLL("libX11.so.6")
        self.xtst = ctypes.CDLL("libXtst.so.6")
        self.x11.XOpenDisplay.restype = ctypes.c_void_p
        self.x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        self.x11.XStringToKeysym.restype = ctypes.c_ulong
        self.x11.XStringToKeysym.argtypes = [ctypes.c_char_p]
        self.x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        self.x11.XKeysymToKeycode.argtypes = [ctypes.c_void_p, ctypes.c_ulong]
        self.x11.XFlush.argtypes = [ctypes.c_void_p]
        self.x11.XCloseDisplay.argtypes = [ctypes.c_void_p]
        self.xtst.XTestFakeKeyEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.xtst.XTestFakeButtonEvent.argtypes = [ctypes.c_void_p, ctypes.c_uint, ctypes.c_int, ctypes.c_ulong]
        self.xtst.XTestFakeMotionEvent.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_int,
                                                   ctypes.c_ulong]
        self.display = self.x11.XOpenDisplay(display.encode())
        assert self.display, f"cannot open X display {display}"

    def move(self, x: int, y: int) -> None:
        self.xtst.XTestFakeMotionEvent(self.display, -1, x, y, 0)
        self.x11.XFlush(self.display)

    def key(self, keysym: str) -> None:
        code = self.x11.XKeysymToKeycode(self.display, self.x11.XStringToKeysym(keysym.encode()))
        assert code, keysym
        self.xtst.XTestFakeKeyEvent(self.display, code, 1, 0)
        self.xtst.XTestFakeKeyEvent(self.display, code, 0, 0)
        self.x11.XFlush(self.display)

    def drag(self, start: tuple[int, int], end: tuple[int, int]) -> None:
        self.move(*start)
        self.xtst.XTestFakeButtonEvent(self.display, 1, 1, 0)
        self.move(*end)
        self.xtst.XTestFakeButtonEvent(self.display, 1, 0, 0)
        self.x11.XFlush(self.display)

    def close(self) -> None:
        self.x11.XCloseDisplay(self.display)


def test_real_key_presses_and_a_mouse_drag_reach_the_viewer(xvfb_env):
    command = [sys.executable, "-m", "tessera", "view", *SCENE_ARGS, *FAST, "--techniques", "lighting", "--paused",
               "--no-panel", "--log-frames", "--frames", "5000"]
    viewer = subprocess.Popen(command, env=xvfb_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
    fake = FakeInput(xvfb_env["DISPLAY"])
    try:
        log = LineLog(viewer.stderr)
        start, _, _ = log.wait_for(lambda l: (frame_fields(l) or {}).get("frame") == 2, timeout=60)
        fake.move(100, 100)  # no window manager: keyboard focus follows the pointer into the window
        fake.key("F3")
        start, _, _ = log.wait_for(lambda l: (frame_fields(l) or {}).get("view") == "wireframe", timeout=30, start=start)
        fake.key("3")  # shadows on
        start, _, line = log.wait_for(lambda l: "shadows" in (frame_fields(l) or {}).get("techniques", ""),
                                      timeout=30, start=start)
        assert frame_fields(line)["camera"] == "orbit"
        fake.drag((100, 100), (160, 120))  # look around: switches to free-fly
        start, _, _ = log.wait_for(lambda l: (frame_fields(l) or {}).get("camera") == "free", timeout=30, start=start)
        fake.key("Escape")
        assert viewer.wait(timeout=60) == 0, log.text()
    finally:
        fake.close()
        if viewer.poll() is None:
            viewer.kill()
            viewer.wait()


MINIMISED_RUN = """
import sys
from tessera.gl.window import Window
from tessera.cli import main

real_size = Window.framebuffer_size
calls = {"n": 0}

def minimised_at_first(self):  # Xvfb has no window manager to iconify to: report 0x0 instead
    calls["n"] += 1
    return (0, 0) if calls["n"] <= 5 else real_size(self)

Window.framebuffer_size = minimised_at_first
code = main(sys.argv[1:])
print("framebuffer size asked", calls["n"], "times", file=sys.stderr)
sys.exit(code)
"""


def test_a_minimised_window_is_not_drawn_and_drawing_resumes(xvfb_env, tmp_path):
    """While the framebuffer is 0x0 (minimised) nothing is drawn or counted; then the frames come."""
    shot = tmp_path / "after.png"
    result = subprocess.run([sys.executable, "-c", MINIMISED_RUN, "view", *SCENE_ARGS, *FAST, "--techniques", "lighting",
                             "--no-panel", "--frames", "3", "--log-frames", "--screenshot", str(shot)],
                            env=xvfb_env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    frames = [frame_fields(l)["frame"] for l in result.stderr.splitlines() if frame_fields(l)]
    assert frames == [1, 2, 3]
    assert "framebuffer size asked 8 times" in result.stderr  # 5 minimised polls, then one per frame
    assert load(shot).shape == (SIZE[1], SIZE[0], 3)


COUNTING_RUN = """
import sys
import glfw
from tessera.cli import main
from tessera.gl import timing

asked = {"sizes": 0, "timed": 0}

def counted(function, key):
    def call(*args, **kwargs):
        asked[key] += 1
        return function(*args, **kwargs)
    return call

# Each is a round trip to the X server on X11; the timer's frames are the ones that glFinish per pass.
glfw.get_window_size = counted(glfw.get_window_size, "sizes")
glfw.get_framebuffer_size = counted(glfw.get_framebuffer_size, "sizes")
timing.CpuFinishTimer.begin_frame = counted(timing.CpuFinishTimer.begin_frame, "timed")
code = main(sys.argv[1:])
print("asked", asked["sizes"], "sizes, timed", asked["timed"], "frames", file=sys.stderr)
sys.exit(code)
"""


def counted_run(env, frames: int) -> tuple[int, int]:
    result = subprocess.run([sys.executable, "-c", COUNTING_RUN, "view", *SCENE_ARGS, *FAST, "--techniques", "lighting",
                             "--frames", str(frames)], env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    words = result.stderr.strip().splitlines()[-1].split()
    return int(words[1]), int(words[4])


def test_a_frame_asks_the_display_nothing_and_cpu_finish_times_one_frame_in_four(xvfb_env):
    """The window and framebuffer sizes come from GLFW's resize events, not from a round trip to
    the X server per frame (the viewer's frame used to ask four times: waits on another process,
    the longer the busier the machine); a cpu-finish timer, which ends every pass with glFinish,
    times one frame in CPU_FINISH_TIMED_EVERY (the panel says so)."""
    from tessera.viewer.app import CPU_FINISH_TIMED_EVERY

    sizes_short, timed_short = counted_run(xvfb_env, 2)
    sizes_long, timed_long = counted_run(xvfb_env, 2 + 2 * CPU_FINISH_TIMED_EVERY)
    assert sizes_long == sizes_short, f"{sizes_long - sizes_short} size queries in {2 * CPU_FINISH_TIMED_EVERY} more frames"
    assert (timed_short, timed_long) == (1, 3)
