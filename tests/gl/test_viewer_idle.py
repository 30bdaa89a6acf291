"""Viewer GL tier (Xvfb): a viewer with nothing to show sleeps, and the dynamic render scale
draws the 3D passes smaller and says so in the HUD (issue 16, Deliver 3).

Costs ~3 viewer starts at 320x180 with the lighting technique alone (a few seconds each)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from test_viewer_window import FAST, LineLog, frame_fields, load, private_xvfb

from tessera.viewer.render_scale import MIN_SCALE

QUIET_S = 1.0  # no frame for this long: the viewer has settled (its first frames, window events)
MEASURE_S = 1.0


@pytest.fixture(scope="module")
def xvfb_env():
    with private_xvfb("1280x720x24") as env:
        yield env


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process `pid`, all its threads (llvmpipe's included)."""
    with open(f"/proc/{pid}/stat") as stat:
        fields = stat.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def frames_logged(log: LineLog) -> list[tuple[float, int]]:
    return [(at, fields["frame"]) for at, line in list(log.lines) if (fields := frame_fields(line))]


def test_a_paused_viewer_with_no_input_draws_nothing_and_sleeps(xvfb_env):
    command = [sys.executable, "-m", "tessera", "view", *FAST, "--techniques", "lighting", "--paused",
               "--log-frames", "--target-fps", "20"]
    viewer = subprocess.Popen(command, env=xvfb_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, bufsize=1)
    try:
        log = LineLog(viewer.stderr)
        log.wait_for(lambda l: (frame_fields(l) or {}).get("frame") == 1, timeout=60)
        deadline = time.monotonic() + 30
        while time.monotonic() - frames_logged(log)[-1][0] < QUIET_S:
            assert time.monotonic() < deadline, f"still drawing after 30 s: {len(frames_logged(log))} frames, paused"
            time.sleep(0.1)
        before, cpu_before, started = len(frames_logged(log)), cpu_seconds(viewer.pid), time.monotonic()
        time.sleep(MEASURE_S)
        after, cpu_after, elapsed = len(frames_logged(log)), cpu_seconds(viewer.pid), time.monotonic() - started
        viewer.send_signal(signal.SIGTERM)  # handled within one shader-file poll (0.25 s) of waiting
        assert viewer.wait(timeout=30) == 0, log.text()
    finally:
        if viewer.poll() is None:
            viewer.kill()
            viewer.wait()
    share = (cpu_after - cpu_before) / elapsed
    print(f"paused viewer: {before} frame(s) to settle, then {after - before} in {elapsed:.2f} s, CPU {share:.1%}")
    assert after == before, f"{after - before} frame(s) redrawn in {elapsed:.2f} s with nothing changing"
    assert share < 0.05, f"the idle viewer used {share:.1%} of a CPU"
    assert before <= 4, f"{before} frames before it settled (the first, and a couple for window events)"


def scripted_run(env, tmp_path, target_fps: str, frames: int, shots: list[int]) -> tuple[list[dict], list[dict], list]:
    """(frame fields, layout records, screenshots) of a --frames run with F12 at frames `shots`."""
    import json

    script = tmp_path / f"shots-{target_fps}.txt"
    script.write_text("".join(f"{frame} F12\n" for frame in shots))
    command = [sys.executable, "-m", "tessera", "view", *FAST, "--techniques", "lighting,text", "--no-panel",
               "--log-frames", "--frames", str(frames), "--target-fps", target_fps, "--script", str(script),
               "--screenshot-dir", str(tmp_path)]
    result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    lines = result.stderr.splitlines()
    fields = [f for line in lines if (f := frame_fields(line))]
    layouts = [json.loads(line.split(" ", 2)[2]) for line in lines if line.startswith("tessera: layout ")]
    paths = [line.split(" ", 2)[2] for line in result.stdout.splitlines() if line.startswith("tessera: screenshot ")]
    return fields, layouts, [load(path) for path in paths]


def detail(image: np.ndarray) -> float:
    """Mean absolute difference of horizontally neighbouring pixels below the HUD (the scene)."""
    scene = image[90:].astype(np.float64)
    return float(np.abs(np.diff(scene, axis=1)).mean())


def test_the_render_scale_drops_to_hold_the_target_and_the_hud_names_it(xvfb_env, tmp_path):
    # 1000 FPS cannot be held: after its first decision (4 frames) the scale goes to its floor.
    fields, layouts, (full, scaled) = scripted_run(xvfb_env, tmp_path, "1000", 10, shots=[1, 10])
    assert (fields[0]["render_scale"], fields[0]["scene_size"]) == ("100%", "320x180")
    floor = (f"{MIN_SCALE * 100:.0f}%", f"{round(320 * MIN_SCALE)}x{round(180 * MIN_SCALE)}")  # no MSAA: no MSAA rung
    assert (fields[-1]["render_scale"], fields[-1]["scene_size"]) == floor, fields[-1]
    # The 3D passes really drew at the floor's size: upscaled, neighbouring pixels differ far less.
    assert detail(scaled) < 0.6 * detail(full), (detail(scaled), detail(full))
    # The HUD has a line for the scale that it has not with --target-fps 0 (the same frame else).
    off_fields, off_layouts, _ = scripted_run(xvfb_env, tmp_path, "0", 10, shots=[])
    assert off_fields[-1]["render_scale"] == "100%"
    with_scale, without = layouts[-1]["hud"][3], off_layouts[-1]["hud"][3]
    assert with_scale > without + 4, f"HUD {with_scale} px tall with the scale line, {without} px without"
