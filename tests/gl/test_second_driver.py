"""The image tests again on a second OpenGL driver: zink (GL 4.6 on Vulkan) over lavapipe.

zink compiles GLSL through NIR to SPIR-V and draws with Vulkan, so it catches what llvmpipe's
own GLSL path forgives (and, on a GPU machine, runs over the GPU's Vulkan driver). Its pixels
come from lavapipe's rasterizer, which is llvmpipe's, so the goldens hold at their llvmpipe
tolerances: measured with Mesa 22.3.6, 26 of the 28 golden cases are bit-identical to llvmpipe
and the other two differ in 0.01 % of pixels by at most 2 — no per-driver tolerance is needed.
If a future Mesa needs one, put it in tests/golden/tolerances.toml with its reason.

The image tests (goldens, analytic checks, shadows, lights, textures, tessellation, every
technique combination) run in a pytest subprocess with Mesa's zink variables and
TESSERA_TEST_DRIVER=zink, whose conftest fails the session if the context is not zink; the other
GL tests (CLI, viewer window, soak, bench) are driver-agnostic plumbing and stay on llvmpipe only,
which keeps CI inside its budget (the zink tier adds ~20 s). Failure images are written as
`tests/golden/<case>.zink.actual.png` / `.zink.diff.png`.
"""

import json
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ElementTree
from pathlib import Path

from tessera.gl.context import ZINK_ENVIRONMENT

HERE = Path(__file__).resolve().parent
IMAGE_TESTS = ("test_golden.py", "test_renderer_analytic.py", "test_lights.py", "test_parallax.py", "test_ao.py",
               "test_shadow_cache.py", "test_tessellation.py", "test_textures.py", "test_combinations.py")
TIMEOUT_S = 600


def zink_environment(tmp_path) -> dict:
    runtime = tmp_path / "xdg-runtime"  # Mesa's Vulkan WSI code wants one (0700), even headless
    runtime.mkdir(mode=0o700, exist_ok=True)
    return {**os.environ, **ZINK_ENVIRONMENT, "XDG_RUNTIME_DIR": str(runtime), "TESSERA_TEST_DRIVER": "zink"}


def test_zink_is_available_and_tessera_info_names_it(tmp_path):
    done = subprocess.run([sys.executable, "-m", "tessera", "info", "--json"], capture_output=True, text=True,
                          env=zink_environment(tmp_path), timeout=120)
    assert done.returncode == 0, f"zink unavailable (make test installs mesa-vulkan-drivers): {done.stderr.strip()}"
    caps = json.loads(done.stdout)
    assert caps["driver"] == "zink (GL on Vulkan: lavapipe)" and caps["renderer"].startswith("zink")
    assert caps["version_code"] >= 460 and caps["extensions"]["tessellation"]


def test_image_tests_pass_on_zink(tmp_path):
    report = tmp_path / "zink.xml"
    command = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", f"--junitxml={report}",
               "--rootdir", str(HERE.parent.parent), *(str(HERE / name) for name in IMAGE_TESTS)]
    done = subprocess.run(command, capture_output=True, text=True, env=zink_environment(tmp_path),
                          cwd=HERE.parent.parent, timeout=TIMEOUT_S)
    output = done.stdout + done.stderr
    assert report.is_file(), f"the zink run wrote no report:\n{output[-3000:]}"
    suite = ElementTree.parse(report).getroot().find("testsuite")
    counts = {key: int(suite.get(key)) for key in ("tests", "failures", "errors", "skipped")}
    failed = [f"{case.get('classname')}::{case.get('name')}" for case in suite.iter("testcase")
              if case.find("failure") is not None or case.find("error") is not None]
    assert done.returncode == 0 and counts["failures"] == counts["errors"] == 0, (
        f"on zink: {counts}; failed: {failed}\n{output[-3000:]}")
    assert counts["skipped"] == 0, f"image tests never skip, {counts['skipped']} did on zink"
    assert counts["tests"] >= expected_minimum(), counts  # every module collected, none silently empty


def expected_minimum() -> int:
    """At least one test per `def test_` in the modules (parametrised ones count more)."""
    return sum(len(re.findall(r"^def test_", (HERE / name).read_text(), re.M)) for name in IMAGE_TESTS)
