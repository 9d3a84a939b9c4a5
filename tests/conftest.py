"""Shared fixtures: the reference data in ``../shared/data`` is read in place."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

# Property tests draw the same examples on every run (derived from each test's source), so a
# red suite is reproducible and CI cannot fail on a lucky draw; explore new examples with
# HYPOTHESIS_PROFILE=explore (random draws, as hypothesis does by default).
settings.register_profile("wrprofile", derandomize=True, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "wrprofile"))

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of ``../shared/data``; skips the test when it is absent."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"reference data folder {SHARED_DATA} is absent (it sits beside the repository as ../shared)")
    return SHARED_DATA
