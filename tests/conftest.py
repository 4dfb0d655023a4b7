"""Shared test fixtures: paths to the real external measurements."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def _external_root() -> Path:
    env = os.environ.get("FRICXR_EXTERNAL_DATA")
    if env:
        return Path(env)
    # ../shared/datasets/external beside the checkout (developers and CI)
    for base in (REPO.parent, REPO.parent.parent):
        cand = base / "shared" / "datasets" / "external"
        if cand.is_dir():
            return cand
    return REPO.parent / "shared" / "datasets" / "external"


EXTERNAL = _external_root()


@pytest.fixture(scope="session")
def external():
    """Root of ../shared/datasets/external (tests needing it are skipped if absent)."""
    if not EXTERNAL.is_dir():
        pytest.skip(f"external data not found at {EXTERNAL}; set FRICXR_EXTERNAL_DATA")
    return EXTERNAL
