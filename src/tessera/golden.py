"""Golden-image comparison with tolerances that are data, not code.

A comparison passes when (a) at most `max_differing_share` of the pixels differ by more than
`channel_tolerance` in any channel and (b) the mean absolute error over all channels stays
below `max_mean_error`. llvmpipe output differs by +-1 per channel across CPU instruction
sets, so exact hashes are never used. On failure `<case>.actual.png` and `<case>.diff.png` are
written beside the expected image and their paths are part of the message; approving (pytest
`--approve-golden`, or `TESSERA_APPROVE_GOLDEN=1`) copies the actual image over the expected one.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tessera.io import write_png


@dataclass(frozen=True)
class Tolerance:
    channel_tolerance: int = 2
    max_differing_share: float = 0.002
    max_mean_error: float = 1.0  # a +-1 shift over the whole image is still within llvmpipe noise
    reason: str = "default: llvmpipe differs by +-1 per channel across CPU instruction sets"


@dataclass
class Comparison:
    passed: bool
    differing_share: float
    mean_error: float
    max_error: int
    message: str


def load_tolerances(path: Path) -> dict[str, Tolerance]:
    """`[case]` tables with channel_tolerance, max_differing_share, max_mean_error, reason."""
    if not path.is_file():
        return {}
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return {case: Tolerance(**values) for case, values in data.items()}


def compare(actual: np.ndarray, expected: np.ndarray, tolerance: Tolerance) -> Comparison:
    if actual.shape != expected.shape:
        return Comparison(False, 1.0, 255.0, 255, f"size differs: actual {actual.shape}, expected {expected.shape}")
    difference = np.abs(actual.astype(np.int16) - expected.astype(np.int16))
    per_pixel = difference.max(axis=2)
    differing_share = float(np.mean(per_pixel > tolerance.channel_tolerance))
    mean_error = float(difference.mean())
    max_error = int(difference.max())
    passed = differing_share <= tolerance.max_differing_share and mean_error <= tolerance.max_mean_error
    message = (f"{differing_share:.4%} of pixels differ by more than {tolerance.channel_tolerance} "
               f"(allowed {tolerance.max_differing_share:.4%}), mean error {mean_error:.3f} "
               f"(allowed {tolerance.max_mean_error}), max error {max_error}")
    return Comparison(passed, differing_share, mean_error, max_error, message)


def diff_image(actual: np.ndarray, expected: np.ndarray) -> np.ndarray:
    """Grey expected image with differences in red, amplified so a +-3 error is visible."""
    difference = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).max(axis=2)
    grey = (expected.mean(axis=2) * 0.3).astype(np.uint8)
    out = np.stack([grey, grey, grey], axis=2)
    out[..., 0] = np.clip(grey + difference * 16, 0, 255).astype(np.uint8)
    return out


def check_golden(actual: np.ndarray, expected_path: Path, tolerance: Tolerance, approve: bool | None = None,
                 label: str | None = None) -> Comparison:
    """Compare with the expected PNG; write actual/diff images on failure; approve on request.
    `label` (a driver name) goes into the failure images' names: `<case>.zink.actual.png`."""
    from PIL import Image

    approve = approve if approve is not None else os.environ.get("TESSERA_APPROVE_GOLDEN") == "1"
    tag = f".{label}" if label else ""
    actual_path = expected_path.with_suffix(f"{tag}.actual.png")
    diff_path = expected_path.with_suffix(f"{tag}.diff.png")
    if approve or not expected_path.exists():
        if not approve:
            write_png(actual_path, actual)
            return Comparison(False, 1.0, 255.0, 255, f"no expected image {expected_path}; wrote {actual_path} "
                              "(look at it, then approve with --approve-golden)")
        write_png(expected_path, actual)
        return Comparison(True, 0.0, 0.0, 0, f"approved {expected_path}")
    expected = np.asarray(Image.open(expected_path).convert("RGB"))
    result = compare(actual, expected, tolerance)
    if not result.passed:
        write_png(actual_path, actual)
        if actual.shape == expected.shape:
            write_png(diff_path, diff_image(actual, expected))
        result.message += f"; actual: {actual_path}; diff: {diff_path}"
    else:
        for stale in (actual_path, diff_path):
            stale.unlink(missing_ok=True)
    return result
