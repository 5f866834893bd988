"""Shared fixtures: quality triangle meshes made with Shewchuk's Triangle."""

from __future__ import annotations

import pytest
from shapes import square_mesh


@pytest.fixture(scope="session")
def coarse_square():
    return square_mesh("pq34a0.01")


@pytest.fixture(scope="session")
def medium_square():
    return square_mesh("pq30.25a0.0000973")
