"""Shared fixtures: quality triangle meshes made with Shewchuk's Triangle.

Under CI the hypothesis tests draw a fixed sequence of examples (the "ci"
profile), so that a run's verdict is the code's and not the draw's; a
developer's run explores new examples each time and keeps what fails in its
example database.  New findings go into tests/test_known_bugs.py or get
fixed; the fuzzer (benchmarks/fuzz.py) explores by the thousand.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import settings
from shapes import square_mesh

settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI", "").lower() not in ("", "0", "false", "no"):
    settings.load_profile("ci")


@pytest.fixture(scope="session")
def coarse_square():
    return square_mesh("pq34a0.01")


@pytest.fixture(scope="session")
def medium_square():
    return square_mesh("pq30.25a0.0000973")
