"""Shared scenes and solutions of the Python tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import radiosity as rad

REPO = Path(__file__).resolve().parents[3]
"""The repository root: scenes/, README.md."""

CORNELL_JSON = REPO / "scenes" / "cornell.json"


def unit_square_pair(second: list[list[float]]) -> dict[str, Any]:
    """Unit square a (z = 0, facing +z) and a second square, as a dict scene."""
    return {
        "materials": {"g": {"reflectance": 0.5}},
        "surfaces": [
            {"name": "a", "material": "g", "polygon": [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]},
            {"name": "b", "material": "g", "polygon": second},
        ],
    }


OPPOSED = unit_square_pair([[0, 0, 1], [0, 1, 1], [1, 1, 1], [1, 0, 1]])
"""Two unit squares facing each other at distance 1."""
PERPENDICULAR = unit_square_pair([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]])
"""Two unit squares at right angles sharing an edge."""


@pytest.fixture(scope="session")
def cornell_solution() -> rad.Solution:
    """The Cornell box at a few hundred elements, solved once for the session."""
    return rad.solve(rad.scenes.cornell_box().mesh(elements=400))
