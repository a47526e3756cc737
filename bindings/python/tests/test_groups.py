"""Light groups: one solve per group, and `Solution.mix` equal to a solve of the scene with
the groups' emissions scaled (the radiosity equation is linear in the emission)."""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import pytest
import radiosity as rad


def room(ceiling: float = 1.0, desk: float = 1.0) -> dict[str, Any]:
    """A 4 × 2.5 × 4 m room with a ceiling lamp and a desk lamp in two groups, their
    emissions scaled by `ceiling` and `desk`."""
    wall = {"reflectance": [0.7, 0.65, 0.6]}
    return {
        "materials": {
            "wall": wall,
            "floor": {"reflectance": 0.35},
            "ceiling lamp": {
                "reflectance": 0.5,
                "emission": [40 * ceiling, 36 * ceiling, 30 * ceiling],
                "group": "ceiling",
            },
            "desk lamp": {
                "reflectance": 0.5,
                "emission": [60 * desk, 30 * desk, 10 * desk],
                "group": "desk",
            },
        },
        "surfaces": [
            {
                "name": "floor",
                "material": "floor",
                "polygon": [[0, 0, 0], [0, 0, 4], [4, 0, 4], [4, 0, 0]],
            },
            {
                "name": "ceiling",
                "material": "wall",
                "polygon": [[0, 2.5, 0], [4, 2.5, 0], [4, 2.5, 4], [0, 2.5, 4]],
            },
            {
                "name": "west",
                "material": "wall",
                "polygon": [[0, 0, 0], [0, 2.5, 0], [0, 2.5, 4], [0, 0, 4]],
            },
            {
                "name": "east",
                "material": "wall",
                "polygon": [[4, 0, 0], [4, 0, 4], [4, 2.5, 4], [4, 2.5, 0]],
            },
            {
                "name": "north",
                "material": "wall",
                "polygon": [[0, 0, 0], [4, 0, 0], [4, 2.5, 0], [0, 2.5, 0]],
            },
            {
                "name": "south",
                "material": "wall",
                "polygon": [[0, 0, 4], [0, 2.5, 4], [4, 2.5, 4], [4, 0, 4]],
            },
            {
                "name": "ceiling lamp",
                "material": "ceiling lamp",
                "polygon": [[1.5, 2.48, 1.5], [2.5, 2.48, 1.5], [2.5, 2.48, 2.5], [1.5, 2.48, 2.5]],
            },
            {
                "name": "desk lamp",
                "material": "desk lamp",
                "polygon": [[3.0, 1.2, 3.0], [3.2, 1.2, 3.0], [3.2, 1.2, 3.2], [3.0, 1.2, 3.2]],
            },
        ],
    }


def solve(scene: dict[str, Any]) -> rad.Solution:
    # The draft preset's uniform mesh depends on the geometry only, so scaled scenes mesh alike;
    # the tight tolerance leaves only the linearity to compare.
    return rad.solve(scene, quality="draft", elements=400, tolerance=1e-10, max_iterations=100_000)


def test_each_group_is_solved_and_the_groups_sum_to_the_solution() -> None:
    solution = solve(room())
    assert solution.groups == ["ceiling", "desk"]
    per_group = solution.group_radiosity
    assert per_group.shape == (2, solution.radiosity.shape[0], 3)
    assert per_group.dtype == np.float64
    np.testing.assert_allclose(per_group.sum(axis=0), solution.radiosity, rtol=1e-6, atol=1e-9)
    # The desk lamp alone lights the room far less than the 1 m² ceiling lamp.
    assert per_group[1].sum() < 0.2 * per_group[0].sum()


@pytest.mark.parametrize(
    ("weights", "ceiling", "desk"),
    [([0.5, 2.0], 0.5, 2.0), ({"desk": 3.0}, 1.0, 3.0), ([1.0, 1.0], 1.0, 1.0)],
)
def test_the_mix_is_the_solve_of_the_scaled_scene(
    weights: Any, ceiling: float, desk: float
) -> None:
    mixed = solve(room()).mix(weights)
    scaled = solve(room(ceiling, desk)).radiosity
    assert mixed.shape == scaled.shape
    np.testing.assert_allclose(mixed, scaled, rtol=1e-4, atol=1e-9 * scaled.max())


def test_coloured_weights_scale_each_channel() -> None:
    solution = solve(room())
    mixed = solution.mix([[1.0, 0.0, 0.0], [0.0, 0.0, 2.0]])
    per_group = solution.group_radiosity
    np.testing.assert_allclose(mixed[:, 0], per_group[0][:, 0])
    np.testing.assert_allclose(mixed[:, 1], 0.0)
    np.testing.assert_allclose(mixed[:, 2], 2.0 * per_group[1][:, 2])


def test_bad_weights_are_refused_with_the_groups_named() -> None:
    solution = solve(room())
    with pytest.raises(rad.OptionError, match=r'no light group "lamp".*ceiling, desk'):
        solution.mix({"lamp": 1.0})
    with pytest.raises(rad.OptionError, match="1 weights for 2 light groups"):
        solution.mix([1.0])
    with pytest.raises(rad.OptionError, match="negative"):
        solution.mix([1.0, -1.0])
    not_a_number: list[Any] = ["bright", 1.0]
    with pytest.raises(rad.OptionError, match="RGB triple"):
        solution.mix(not_a_number)


def test_one_group_mixes_its_solution() -> None:
    scene = copy.deepcopy(room())
    del scene["materials"]["desk lamp"]["group"]
    scene["materials"]["desk lamp"]["emission"] = 0
    solution = solve(scene)
    assert solution.groups == ["ceiling"]
    assert solution.group_radiosity.shape[0] == 1
    np.testing.assert_allclose(solution.mix([2.0]), 2.0 * solution.radiosity)
