"""The MSAA a target really has is what tessera reports: the `wrote` line, the HUD and the
benchmark's settings say the sample count read back from GL, and what was asked where the
driver gave another (llvmpipe makes every multisampled target 4x, whatever was asked)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tessera.gl.targets import OffscreenTarget, msaa_text, samples_of

BOX_SCENE = 'format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n'


def test_msaa_text_names_what_was_used_and_what_was_asked():
    assert msaa_text(4, 4) == "MSAA 4x"
    assert msaa_text(2, 4) == "MSAA 4x (asked 2x)"
    assert msaa_text(16, 8) == "MSAA 8x (asked 16x)"
    assert msaa_text(0, 0) == msaa_text(1, 0) == "MSAA off"


@pytest.mark.parametrize("asked", [0, 2, 4, 8, 16])
def test_a_target_reads_its_samples_back_from_gl(gl, no_gl_errors, asked):
    target = OffscreenTarget(gl.ctx, (16, 16), asked)
    try:
        target.fbo.use()
        assert target.samples_used == gl.GL.glGetIntegerv(gl.GL.GL_SAMPLES)  # (PyOpenGL only after the context)
        assert (target.samples_used > 1) == (asked > 1)
        assert samples_of(gl.ctx, target.fbo) == target.samples_used
    finally:
        target.release()


@pytest.mark.parametrize("asked", [2, 8, 16])
def test_render_says_the_msaa_it_used(gl, asked, tmp_path):
    target = OffscreenTarget(gl.ctx, (16, 16), asked)
    used = target.samples_used
    target.release()
    scene = tmp_path / "box.toml"
    scene.write_text(BOX_SCENE)
    out = tmp_path / "x.png"
    # A process of its own: the command makes (and releases) its own GL context.
    done = subprocess.run([sys.executable, "-m", "tessera", "render", "--scene", str(scene), "--size", "32x18",
                           "--msaa", str(asked), "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"(32x18, {msaa_text(asked, used)}, lod " in done.stdout and "rendered by " in done.stdout, done.stdout


def test_the_hud_says_the_msaa_it_used(gl, monkeypatch):
    import tessera.passes.text as text
    from scenes import render
    from tessera.renderer import RenderSettings
    from tessera.assets.bake import default_scene_path
    from tessera.scene.loader import load_scene

    shown = []
    real = text.hud_lines
    monkeypatch.setattr(text, "hud_lines", lambda *a, **k: shown.append(real(*a, **k)) or shown[-1])
    scene = load_scene(default_scene_path())  # it has the font
    scene.objects = scene.objects[:1]
    render(gl, scene, RenderSettings(techniques=frozenset({"text"}), msaa=2), size=(64, 36))
    probe = OffscreenTarget(gl.ctx, (64, 36), 2)
    expected = msaa_text(2, probe.samples_used)
    probe.release()
    assert shown and shown[-1][-1].text.endswith(expected), shown
