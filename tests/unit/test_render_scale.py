"""The viewer's dynamic render scale (viewer/render_scale.py), against a simulated renderer whose
frame costs a fixed part plus a part that grows with the pixels, as a real frame does."""

import random

import pytest

from tessera.viewer.render_scale import MIN_SCALE, MSAA_FLOOR, RenderScale, default_target_fps


MSAA_SHARE = 0.6  # of a frame's scaling part with 4x MSAA: what it costs without (llvmpipe)


def frame_cost(scale: float, full_ms: float, fixed_ms: float, multisample: bool = True) -> float:
    return fixed_ms + (full_ms - fixed_ms) * scale * scale * (1.0 if multisample else MSAA_SHARE)


def run(controller: RenderScale, frames: int, full_ms: float, fixed_ms: float = 8.0, noise: float = 0.0,
        seed: int = 1) -> list[float]:
    """The scale of each frame drawn."""
    rng = random.Random(seed)
    scales = []
    for _ in range(frames):
        scales.append(controller.scale)
        cost = frame_cost(controller.scale, full_ms, fixed_ms, controller.state[1]) * (1.0 + rng.uniform(-noise, noise))
        controller.add_frame(cost)
    return scales


def changes(scales: list[float]) -> int:
    return sum(1 for a, b in zip(scales, scales[1:]) if a != b)


@pytest.mark.parametrize("full_ms", [80.0, 150.0, 340.0])
def test_converges_into_the_band_below_the_budget(full_ms):
    controller = RenderScale(target_fps=20.0)
    run(controller, 200, full_ms)
    cost = frame_cost(controller.scale, full_ms, 8.0)
    assert 0.75 * 50.0 <= cost <= 50.0 or controller.scale == MIN_SCALE, (controller.scale, cost)
    # and it is the largest scale on its grid that fits: one step up would be over budget
    assert frame_cost(controller.scale + controller.step, full_ms, 8.0) > 0.75 * 50.0


def test_converges_within_a_few_seconds_of_frames():
    controller = RenderScale(target_fps=20.0)
    scales = run(controller, 60, 340.0)
    settled = scales[-1]
    first = scales.index(settled)
    assert first < 30, f"took {first} frames to reach {settled}"


def test_no_oscillation_with_noisy_frames():
    controller = RenderScale(target_fps=20.0)
    run(controller, 100, 200.0)
    settled = run(controller, 400, 200.0, noise=0.08, seed=7)
    assert changes(settled) == 0, f"the scale moved {changes(settled)} times under 8 % noise"


def test_frames_inside_the_band_keep_the_scale():
    controller = RenderScale(target_fps=20.0, scale=0.6)
    for ms in (38.0, 45.0, 49.9, 40.0) * 10:
        assert not controller.add_frame(ms)
    assert controller.scale == 0.6


def test_rises_when_the_frame_gets_cheaper_and_never_above_one():
    controller = RenderScale(target_fps=20.0)
    run(controller, 100, 340.0)
    low = controller.scale
    assert low < 0.5
    scales = run(controller, 100, 30.0)  # techniques turned off: the full size fits easily
    assert controller.scale == 1.0 and max(scales) <= 1.0
    assert min(scales) >= low


def test_never_below_its_floor():
    controller = RenderScale(target_fps=60.0)
    scales = run(controller, 200, 5000.0)
    assert min(scales) == MIN_SCALE == controller.scale


def test_one_slow_frame_does_not_halve_the_resolution():
    controller = RenderScale(target_fps=20.0, scale=0.8)
    for ms in (40.0, 40.0, 400.0, 40.0) * 5:  # a shader rebuild now and then
        controller.add_frame(ms)
    assert controller.scale == 0.8


def test_off_keeps_the_full_size():
    controller = RenderScale(target_fps=None)
    run(controller, 50, 500.0)
    assert controller.scale == 1.0
    assert controller.pixels((1280, 720)) == (1280, 720)
    assert "off" in controller.describe((1280, 720))


def test_pixels_and_words():
    controller = RenderScale(target_fps=20.0, scale=0.5)
    assert controller.pixels((1280, 720)) == (640, 360)
    assert controller.describe((1280, 720)) == "scale 50% (640x360) for 20 FPS"


def test_default_target_fps():
    assert default_target_fps(None, software=True, scripted=False) == 20.0
    assert default_target_fps(None, software=False, scripted=False) is None
    assert default_target_fps(None, software=True, scripted=True) is None  # --frames: same pixels anywhere
    assert default_target_fps(0.0, software=True, scripted=False) is None  # --target-fps 0: off
    assert default_target_fps(30.0, software=False, scripted=True) == 30.0


def test_msaa_goes_off_only_at_its_floor_and_comes_back_first():
    controller = RenderScale(target_fps=20.0)
    run(controller, 100, 900.0)  # 4x the budget even at 25 %: MSAA off there is enough
    assert controller.state == (MSAA_FLOOR, False)
    assert "MSAA off" in controller.describe((1280, 720))
    run(controller, 100, 300.0)  # cheaper: MSAA back (the model rises to MSAA before any larger scale)
    assert controller.state[1] is True
    states = []
    controller = RenderScale(target_fps=20.0)
    for _ in range(200):
        states.append(controller.state)
        controller.add_frame(frame_cost(controller.scale, 900.0, 8.0, controller.state[1]))
    assert all(scale == MSAA_FLOOR for scale, multisample in states if not multisample)


def test_below_the_msaa_floor_only_without_msaa_down_to_the_smallest_scale():
    """A frame that MSAA off at 25 % cannot bring inside the budget (llvmpipe's lit pass under
    load) goes on down without MSAA, never below MIN_SCALE; cheaper again, MSAA comes back only
    at the MSAA floor or above."""
    controller = RenderScale(target_fps=20.0)
    states = []
    for full_ms in (3000.0, 20000.0):
        for _ in range(100):
            states.append(controller.state)
            controller.add_frame(frame_cost(controller.scale, full_ms, 8.0, controller.state[1]))
    assert MIN_SCALE < MSAA_FLOOR
    assert controller.state == (MIN_SCALE, False)
    assert all(multisample for scale, multisample in states if scale > MSAA_FLOOR)
    assert not any(multisample for scale, multisample in states if scale < MSAA_FLOOR)
    assert min(scale for scale, _ in states) == MIN_SCALE
    run(controller, 200, 300.0)
    assert controller.state[1] is True and controller.scale >= MSAA_FLOOR


def test_msaa_turned_on_below_its_floor_does_not_multisample_there():
    controller = RenderScale(target_fps=20.0, msaa_rung=False)
    run(controller, 100, 20000.0)
    assert controller.scale == MIN_SCALE
    controller.msaa_rung = True  # the user turns the window's MSAA on
    assert controller.state == (MIN_SCALE, False)


def test_without_msaa_there_is_no_msaa_rung():
    controller = RenderScale(target_fps=20.0, msaa_rung=False)
    run(controller, 100, 5000.0)
    assert controller.state == (MIN_SCALE, True)
