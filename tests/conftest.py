"""Test-wide setup: paths to shared data, deterministic property tests."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

try:  # the Blender venv (tests/blender) has no hypothesis and no property tests
    from hypothesis import settings
except ImportError:
    settings = None
if settings is not None:
    # Property tests draw the same examples on every run, so a run cannot fail on a draw no
    # run made before (a flaky test stops CI). `HYPOTHESIS_PROFILE=explore` draws afresh to
    # look for new failures; whatever it finds becomes an `@example` or a fix.
    settings.register_profile("deterministic", derandomize=True, database=None)
    settings.register_profile("explore", derandomize=False)
    settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "deterministic"))

PROJECT_ROOT = Path(__file__).resolve().parent.parent
CMU_BVH = PROJECT_ROOT.parent / "shared" / "data" / "cmu-01_01.bvh"


@pytest.fixture
def cmu_bvh() -> Path:
    """The CMU capture in ../shared/data; skips with the reason when it is not there."""
    if not CMU_BVH.is_file():
        pytest.skip(f"motion capture not found at {CMU_BVH} (see ../shared/data/README.md)")
    return CMU_BVH


@pytest.fixture(scope="session")
def needs_gl() -> None:
    """Skips, with the reason, where no headless OpenGL 3.3 context can be made."""
    from app.render.headless import HeadlessUnavailableError, create_headless_context

    try:
        create_headless_context().release()
    except HeadlessUnavailableError as exc:
        pytest.skip(f"no OpenGL 3.3 context here: {exc}")
