"""When the viewer builds its panel afresh and when it draws the last image of it again
(viewer/panel_image.py PanelRebuilds): input never waits for a rebuild, nor does a change."""

from tessera.viewer.panel_image import PanelRebuilds

PERIOD = 0.5


def test_the_first_frame_builds_then_the_image_is_drawn_until_the_period_is_over():
    rebuilds = PanelRebuilds(PERIOD, fresh_frames=2)
    assert rebuilds.needed(0.0, "a")
    assert [rebuilds.needed(t, "a") for t in (0.1, 0.2, 0.49)] == [False, False, False]
    assert rebuilds.needed(0.5, "a")  # its figures (FPS, plot) are half a second old
    assert not rebuilds.needed(0.6, "a")


def test_an_input_rebuilds_the_next_frames_and_a_change_the_next_one():
    rebuilds = PanelRebuilds(PERIOD, fresh_frames=2)
    rebuilds.needed(0.0, "a")
    rebuilds.input()  # a click: imgui sees it in the next frame and answers in the one after
    assert [rebuilds.needed(t, "a") for t in (0.05, 0.1, 0.15)] == [True, True, False]
    assert rebuilds.needed(0.2, "b")  # what it shows changed (a key toggled a technique)
    assert not rebuilds.needed(0.25, "b")
