"""GL tier: one headless context for the session. These tests never skip: in CI they run on
llvmpipe, and a machine that cannot make a context fails them loudly.

TESSERA_TEST_DRIVER names the driver a run must be on (test_second_driver.py runs the image
tests with TESSERA_TEST_DRIVER=zink and Mesa's zink variables): the session fails at once when
the context is on another driver, so a missing Vulkan driver can never pass as llvmpipe."""

import os
from pathlib import Path

import pytest

from tessera.golden import check_golden, load_tolerances

GOLDEN = Path(__file__).resolve().parent.parent / "golden"
REQUIRED_DRIVER = os.environ.get("TESSERA_TEST_DRIVER")  # e.g. "zink"; None: whatever EGL gives


@pytest.fixture(scope="session")
def gl():
    from tessera.gl.context import create_headless

    context = create_headless(debug=True)
    if REQUIRED_DRIVER and not context.caps.driver.startswith(REQUIRED_DRIVER):
        context.release()
        pytest.fail(f"TESSERA_TEST_DRIVER={REQUIRED_DRIVER} but the context is {context.caps.driver} "
                    f"({context.caps.renderer})", pytrace=False)
    yield context
    context.release()


@pytest.fixture
def no_gl_errors(gl):
    """Fails the test if it caused any KHR_debug error."""
    before = gl.debug.errors
    yield gl
    assert gl.debug.errors == before, f"KHR_debug errors: {list(gl.debug.recent)}"


@pytest.fixture(scope="session")
def golden(request):
    tolerances = load_tolerances(GOLDEN / "tolerances.toml")
    approve = request.config.getoption("--approve-golden")
    if approve and REQUIRED_DRIVER:
        pytest.fail("goldens are approved on the default driver (llvmpipe), not under TESSERA_TEST_DRIVER", pytrace=False)

    def check(case: str, image):
        from tessera.golden import Tolerance

        result = check_golden(image, GOLDEN / f"{case}.png", tolerances.get(case, Tolerance()), approve,
                              label=REQUIRED_DRIVER)
        assert result.passed, f"golden {case}: {result.message}"

    return check
