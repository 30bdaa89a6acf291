"""The golden comparator itself: thresholds, the actual/diff images, approval."""

import numpy as np
from PIL import Image

from tessera.golden import Tolerance, check_golden, compare, load_tolerances


def image(value=100, size=(20, 10)):
    return np.full((size[1], size[0], 3), value, np.uint8)


def test_small_differences_within_tolerance_pass():
    assert compare(image(101), image(100), Tolerance()).passed


def test_share_of_differing_pixels_is_enforced():
    actual = image()
    actual[0, :5] = 200  # 5 of 200 pixels = 2.5 %
    assert not compare(actual, image(), Tolerance(max_differing_share=0.02, max_mean_error=255)).passed
    assert compare(actual, image(), Tolerance(max_differing_share=0.03, max_mean_error=255)).passed


def test_mean_error_is_enforced():
    assert not compare(image(102), image(100), Tolerance(channel_tolerance=5, max_mean_error=1.0)).passed


def test_size_mismatch_fails():
    assert not compare(image(size=(20, 10)), image(size=(10, 10)), Tolerance()).passed


def test_failure_writes_actual_and_diff_and_names_them(tmp_path):
    expected = tmp_path / "case.png"
    Image.fromarray(image(100)).save(expected)
    result = check_golden(image(180), expected, Tolerance(), approve=False)
    assert not result.passed
    assert (tmp_path / "case.actual.png").exists() and (tmp_path / "case.diff.png").exists()
    assert str(tmp_path / "case.actual.png") in result.message and str(tmp_path / "case.diff.png") in result.message


def test_missing_expected_image_fails_and_approve_writes_it(tmp_path):
    expected = tmp_path / "new.png"
    assert not check_golden(image(), expected, Tolerance(), approve=False).passed
    assert not expected.exists()
    assert check_golden(image(), expected, Tolerance(), approve=True).passed
    assert check_golden(image(), expected, Tolerance(), approve=False).passed


def test_tolerances_load_from_toml_with_reasons(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text('[lines]\nchannel_tolerance = 3\nmax_differing_share = 0.01\nmax_mean_error = 1.0\nreason = "thin lines"\n')
    assert load_tolerances(path)["lines"] == Tolerance(3, 0.01, 1.0, "thin lines")
