"""`--lod auto`: one row per device class, written by `bench --quality --lod-table`, read at
startup; unmeasured classes get the conservative choice and say so."""

import json

import pytest

from tessera.passes import lod_choice
from tessera.passes.lod_choice import CONSERVATIVE_LOD, best_setting, choose, device_class, write_row
from tessera.renderer import RenderSettings


@pytest.mark.parametrize("renderer, klass", [
    ("llvmpipe (LLVM 15.0.6, 256 bits)", "llvmpipe"),
    ("NVIDIA H100 80GB HBM3/PCIe/SSE2", "nvidia"),
    ("AMD Radeon RX 7900 XTX (radeonsi, navi31, LLVM 16.0.6, DRM 3.54)", "amd"),
    ("Mesa Intel(R) UHD Graphics 630 (CFL GT2)", "intel"),
    ("zink Vulkan 1.3(llvmpipe (LLVM 15.0.6, 256 bits) (MESA_LLVMPIPE))", "llvmpipe"),
    ("SwiftShader Device (Subzero)", "software"),
    ("Some Future GPU", "hardware"),
])
def test_device_classes(renderer, klass):
    assert device_class(renderer) == klass


def result(lod, psnr, ms):
    return {"lod": lod, "psnr_db": psnr, "frame_ms": {"mean": ms}}


def test_the_rule_takes_the_best_psnr_within_the_budget_of_the_cheapest_march():
    llvmpipe = [result("seed", 35.1, 416.0), result("parallax", 35.3, 35.0), result("contour", 36.0, 44.0),
                result("screen:2", 36.5, 335.0)]
    assert best_setting(llvmpipe) == "contour"  # 44 <= 1.3 x 35; screen:2 is 9.6x
    gpu = [result("seed", 35.1, 1.1), result("parallax", 35.3, 0.9), result("screen:2", 36.5, 1.1)]
    assert best_setting(gpu) == "screen:2"  # where tessellation is cheap, the finest wins
    assert best_setting([result("parallax", 35.3, 35.0), result("contour", 36.0, 46.0)]) == "parallax"


def test_a_row_written_by_a_quality_run_is_what_auto_picks(tmp_path):
    document = {"device": {"renderer": "NVIDIA H100", "software": False}, "created": "2026-12-22T10:00:00+00:00",
                "settings": {"size": [1280, 720], "views": 8, "timing": "gpu-timer"},
                "results": [result("parallax", 35.3, 0.9), result("screen:2", 36.5, 1.1)]}
    table_path = tmp_path / "table.json"
    klass, row = write_row(table_path, document)
    table = json.loads(table_path.read_text())
    assert klass == "nvidia" and row["lod"] == "screen:2" and row["measured"]
    assert choose("NVIDIA H100", table=table).lod == "screen:2"
    unmeasured = choose("AMD Radeon", table=table)
    assert (unmeasured.lod, unmeasured.measured) == (CONSERVATIVE_LOD, False)
    assert "not measured" in unmeasured.describe()


def test_the_shipped_table_has_every_class_and_hardware_stays_conservative_until_measured():
    table = lod_choice.load_table()
    assert set(table["rows"]) == set(lod_choice.DEVICE_CLASSES)
    for klass, row in table["rows"].items():
        if not row["measured"]:
            assert row["lod"] == CONSERVATIVE_LOD, klass
        else:
            assert row["candidates"][row["lod"]]["psnr_db"] > 0, klass  # a measured row carries its evidence


def test_auto_resolves_per_renderer_and_says_how():
    settings = RenderSettings()
    assert settings.lod == "auto"
    policy = settings.lod_policy("NVIDIA GeForce RTX 4090")
    assert policy.chosen_by.startswith("auto for nvidia") and policy.label.endswith(f"({policy.chosen_by})")
    assert RenderSettings(lod="screen:4").lod_policy("NVIDIA").chosen_by == ""
