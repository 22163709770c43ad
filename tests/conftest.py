"""Shared fixtures."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

#: The shared, read-only MovingAI development set beside the repository (../shared/data/movingai)
MOVINGAI_DIR = Path(__file__).resolve().parents[2] / "shared" / "data" / "movingai"


@pytest.fixture(scope="session")
def movingai_dir() -> Path:
    """Path of the shared MovingAI maps and scenarios; skips the test if the folder is absent."""
    if not (MOVINGAI_DIR / "SOURCES.md").is_file():
        if os.environ.get("CI") == "true":  # in CI the data must be there: a skip would hide a failure
            pytest.fail(f"shared MovingAI data not found at {MOVINGAI_DIR}")
        pytest.skip(f"shared MovingAI data not found at {MOVINGAI_DIR} (expected ../shared/data/movingai "
                    "beside the repository)")
    return MOVINGAI_DIR
