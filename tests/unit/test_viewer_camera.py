"""Viewer tier 1: orbit and free-fly camera math (no GL)."""

import math

from pyglm import glm
import pytest

from tessera.scene.scene import Camera
from tessera.viewer.camera import (FLY_SPEED_RANGE, ORBIT_SPEED_RANGE, PITCH_LIMIT, CameraController,
                                   FreeFlyCamera, OrbitCamera)


def close(a, b, tol=1e-5):
    return glm.length(glm.vec3(a) - glm.vec3(b)) < tol


def test_orbit_advances_with_speed_and_stops_when_paused():
    orbit = OrbitCamera(t=1.0)
    orbit.advance(0.5)
    assert orbit.t == pytest.approx(1.5)
    orbit.scale_speed(2)  # two steps of x1.25
    orbit.advance(1.0)
    assert orbit.t == pytest.approx(1.5 + 1.5625)
    orbit.paused = True
    orbit.advance(10.0)
    assert orbit.t == pytest.approx(3.0625)


def test_speeds_are_clamped():
    orbit = OrbitCamera()
    orbit.scale_speed(1000)
    assert orbit.speed == ORBIT_SPEED_RANGE[1]
    fly = FreeFlyCamera()
    fly.scale_speed(-1000)
    assert fly.speed == FLY_SPEED_RANGE[0]


@pytest.mark.parametrize("eye, target", [((6, 3, 6), (0, 1, 0)), ((0, 0, 5), (0, 0, 0)), ((1, 2, 3), (-4, 0.5, 2))])
def test_free_fly_looking_at_points_at_the_target(eye, target):
    fly = FreeFlyCamera.looking_at(eye, target)
    expected = glm.normalize(glm.vec3(target) - glm.vec3(eye))
    assert close(fly.forward(), expected)
    eye_out, target_out = fly.eye_target()
    assert close(eye_out, eye) and close(glm.normalize(target_out - eye_out), expected)


def test_yaw_zero_looks_down_minus_z_and_right_is_plus_x():
    fly = FreeFlyCamera()
    assert close(fly.forward(), (0, 0, -1))
    assert close(fly.right(), (1, 0, 0))


def test_move_is_in_camera_space_at_speed():
    fly = FreeFlyCamera(glm.vec3(0), yaw=math.pi / 2, pitch=0.0, speed=2.0)  # looking down +X
    fly.move((0, 0, 1), 0.5)
    assert close(fly.position, (1, 0, 0))
    fly.move((1, 0, 0), 0.5)  # right of +X is +Z
    assert close(fly.position, (1, 0, 1))
    fly.pitch = 0.5
    fly.move((0, 1, 0), 1.0)  # up follows the world, whatever the pitch
    assert close(fly.position, (1, 2, 1))
    before = glm.vec3(fly.position)
    fly.move((1, 0, 1), 1.0)  # diagonals are not faster
    assert glm.length(fly.position - before) == pytest.approx(2.0)


def test_look_turns_and_clamps_pitch():
    fly = FreeFlyCamera()
    fly.look(100, 0, sensitivity=math.radians(0.9))  # 90 degrees right
    assert close(fly.forward(), (1, 0, 0))
    fly.look(0, -10_000, sensitivity=math.radians(1))  # mouse far up
    assert fly.pitch == pytest.approx(PITCH_LIMIT)
    assert math.isfinite(glm.length(fly.right()))


def test_controller_enters_free_fly_from_the_orbit_without_a_jump():
    scene_camera = Camera()
    controller = CameraController(scene_camera, start_time=2.0)
    assert controller.pose() is None  # orbit: the renderer follows the scene's orbit
    controller.orbit.advance(3.0)
    controller.advance(0.0, {"forward"})  # a held movement key switches to free-fly
    assert controller.mode == "free"
    eye, target = controller.pose()
    orbit_eye, orbit_target = scene_camera.at(5.0)
    assert close(eye, orbit_eye)
    assert close(glm.normalize(target - eye), glm.normalize(orbit_target - orbit_eye))


def test_controller_reset_returns_to_the_start_of_the_orbit():
    controller = CameraController(Camera(), start_time=1.5)
    controller.orbit.scale_speed(3)
    controller.orbit.paused = True
    controller.advance(1.0, {"left"})
    controller.look(10, 5)
    controller.reset()
    assert controller.mode == "orbit" and controller.pose() is None
    assert controller.orbit.t == 1.5 and controller.orbit.speed == 1.0
    assert controller.orbit.paused  # reset moves the camera; it does not unpause


def test_scale_speed_goes_to_the_active_camera():
    controller = CameraController(Camera())
    controller.scale_speed(1)
    assert controller.orbit.speed == pytest.approx(1.25)
    controller.toggle_mode()
    fly_before = controller.free.speed
    controller.scale_speed(-1)
    assert controller.free.speed == pytest.approx(fly_before / 1.25)
    assert controller.orbit.speed == pytest.approx(1.25)
