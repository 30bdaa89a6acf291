"""The viewer's panel drawn from its last image (viewer/panel_image.py) looks as the panel drawn
by imgui over the same scene: premultiplied alpha composited over a noisy background, where a
wrong alpha (imgui's own blend function accumulated into the image) shows as a darker, more
transparent panel. In a subprocess: imgui and GLFW need the private Xvfb's display."""

import json
import subprocess
import sys

from test_viewer_window import xvfb_env  # noqa: F401 (the fixture)

COMPARE = """
import json
import numpy as np
from tessera.assets.bake import default_scene_path
from tessera.gl.window import Window
from tessera.renderer import RenderSettings
from tessera.scene.loader import load_scene
from tessera.viewer.camera import CameraController
from tessera.viewer.layout import Rect
from tessera.viewer.panel import Panel
from tessera.viewer.screenshot import read_back_buffer_rgb
from tessera.viewer.state import ViewerState
from tessera.viewer.stats import FrameStats

size = (320, 180)
window = Window(*size, "panel image", msaa=0, vsync=False)
ctx = window.context.ctx
scene = load_scene(default_scene_path())
state = ViewerState(RenderSettings(), CameraController(scene.camera, 0.0), msaa=0, max_samples=4, vsync=False,
                    panel_visible=True, scene=scene)
stats = FrameStats()
for ms in range(40, 70):
    stats.add_frame(ms)
stats.add_passes({"shadow": 1.0, "main": 30.0}, "cpu-finish")
info = {"renderer": "llvmpipe", "software": True, "errors": [], "off": {}, "timed_every": 4, "render_scale": "scale 25%"}
noise = (np.random.default_rng(3).random((size[1], size[0], 3)) * 255).astype("u1")
background = ctx.texture(size, 3, noise.tobytes())
shown = noise[::-1]  # GL's rows bottom first, the screenshot's top first
background_fbo = ctx.framebuffer(color_attachments=[background])
place = Rect(150, 8, 162, 164)
images = {}
for name, keep in (("direct", False), ("image", True)):
    panel = Panel(window, keep_image=keep)
    for _ in range(4):  # imgui settles its layout over a few frames
        ctx.copy_framebuffer(ctx.screen, background_fbo)
        ctx.screen.use()
        panel.draw(state, stats, info, place, place, size)
    images[name] = read_back_buffer_rgb(ctx, size).astype(int)
    if keep:
        ctx.copy_framebuffer(ctx.screen, background_fbo)
        ctx.screen.use()
        panel.draw(state, stats, info, place, place, size, reuse=True)
        images["again"] = read_back_buffer_rgb(ctx, size).astype(int)
        covered = panel.image.covered
    panel.release()
x, y, w, h = covered  # GL's box, from the bottom left
outside = np.ones(size[::-1], bool)
outside[size[1] - y - h:size[1] - y, x:x + w] = False
print(json.dumps({"max": int(np.abs(images["image"] - images["direct"]).max()),
                  "again": int(np.abs(images["again"] - images["image"]).max()),
                  "panel_differs_from_noise": float(np.abs(images["direct"] - shown).mean()),
                  "outside_untouched": bool((images["image"][outside] == shown[outside]).all()),
                  "covered": covered}))
window.close()
"""


def test_the_panel_drawn_from_its_image_is_the_panel_imgui_draws(xvfb_env):  # noqa: F811
    result = subprocess.run([sys.executable, "-c", COMPARE], env=xvfb_env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    found = json.loads(result.stdout.strip().splitlines()[-1])
    assert found["panel_differs_from_noise"] > 20, found  # the panel is there at all
    assert found["max"] <= 2, found  # 8-bit rounding of the premultiplied colour, blended again
    assert found["again"] == 0, found  # drawn again: the same pixels
    assert found["outside_untouched"], found  # drawn only inside the box it covered
    x, y, w, h = found["covered"]  # GL's box, from the bottom left: around the panel's place
    assert x <= 150 and 180 - y - h <= 8 and x + w >= 150 + 162 and 180 - y >= 8 + 164, found
    assert w * h < 0.6 * 320 * 180, found  # and not the whole window
