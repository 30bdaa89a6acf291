"""GL tier: one headless context for the session. These tests never skip: in CI they run on
llvmpipe, and a machine that cannot make a context fails them loudly."""

from pathlib import Path

import pytest

from tessera.golden import check_golden, load_tolerances

GOLDEN = Path(__file__).resolve().parent.parent / "golden"


@pytest.fixture(scope="session")
def gl():
    from tessera.gl.context import create_headless

    context = create_headless(debug=True)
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

    def check(case: str, image):
        from tessera.golden import Tolerance

        result = check_golden(image, GOLDEN / f"{case}.png", tolerances.get(case, Tolerance()), approve)
        assert result.passed, f"golden {case}: {result.message}"

    return check
