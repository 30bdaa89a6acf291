"""`tessera info` and every benchmark result name the OpenGL driver, read from the strings a
context reports (real strings from Mesa 22.3 here, and from vendors' drivers)."""

import pytest

from tessera.gl.context import driver_name


@pytest.mark.parametrize("vendor, renderer, version, driver", [
    ("Mesa/X.org", "llvmpipe (LLVM 15.0.6, 256 bits)", "4.5 (Core Profile) Mesa 22.3.6", "llvmpipe"),
    ("Collabora Ltd", "zink (llvmpipe (LLVM 15.0.6, 256 bits))", "4.6 (Core Profile) Mesa 22.3.6",
     "zink (GL on Vulkan: lavapipe)"),
    ("Collabora Ltd", "zink (NVIDIA GeForce RTX 3080)", "4.6 (Core Profile) Mesa 23.1", "zink (GL on Vulkan: NVIDIA GeForce RTX 3080)"),
    ("NVIDIA Corporation", "NVIDIA GeForce RTX 3080/PCIe/SSE2", "4.6.0 NVIDIA 535.54.03", "nvidia"),
    ("NVIDIA Corporation", "NVIDIA H100 80GB HBM3/PCIe/SSE2", "4.6.0 NVIDIA 550.54.15", "nvidia"),
    ("AMD", "AMD Radeon RX 6800 (navi21, LLVM 15.0.6, DRM 3.49, 6.1.0)", "4.6 (Core Profile) Mesa 22.3.6", "radeonsi"),
    ("Intel", "Mesa Intel(R) UHD Graphics 620 (KBL GT2)", "4.6 (Core Profile) Mesa 22.3.6", "iris or crocus (Mesa Intel)"),
    ("nouveau", "NV134", "4.3 (Core Profile) Mesa 22.3.6", "nouveau"),
    ("Google Inc.", "Google SwiftShader", "4.5", "swiftshader"),
])
def test_driver_named_from_the_context_strings(vendor, renderer, version, driver):
    assert driver_name(vendor, renderer, version) == driver
