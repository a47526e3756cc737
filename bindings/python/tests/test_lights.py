"""Lights that are not surfaces, from Python: illuminance at points against the cos³ law of a
point source, the lights' flux, and the photometric solution document."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import radiosity as rad


def floor_with_bulb(candela: float, height: float) -> dict[str, Any]:
    """A 10 m × 10 m grey floor at y = 0 under a white point light of `candela` cd."""
    return {
        "materials": {"floor": {"reflectance": 0.5}},
        "surfaces": [
            {
                "name": "floor",
                "material": "floor",
                "polygon": [[-5, 0, -5], [-5, 0, 5], [5, 0, 5], [5, 0, -5]],
            }
        ],
        "lights": [
            {"type": "point", "name": "bulb", "position": [0, height, 0], "candela": candela}
        ],
    }


def test_illuminance_follows_the_cosine_cubed_law() -> None:
    candela, height = 500.0, 2.0
    solution = rad.solve(floor_with_bulb(candela, height), quality="draft")
    xs = [0.0, 1.0, 2.5, 4.0]
    points = [[x, 0.0, 0.0] for x in xs]
    # No hemisphere rays: only the exact direct light (the floor cannot light itself).
    lux = solution.illuminance(points, rays=0)
    expected = [candela * (height / math.hypot(x, height)) ** 3 / height**2 for x in xs]
    np.testing.assert_allclose(lux, expected, rtol=1e-9)
    irradiance = solution.irradiance(points, rays=0)
    assert irradiance.shape == (4, 3)
    # White light: every channel is lux / 683 W/m².
    np.testing.assert_allclose(irradiance[:, 1], np.array(expected) / 683.0, rtol=1e-9)


def test_lights_report_their_flux_and_the_document_its_photometry() -> None:
    solution = rad.solve(floor_with_bulb(100.0, 2.0), quality="draft")
    (bulb,) = solution.lights
    assert bulb["name"] == "bulb"
    assert bulb["type"] == "point"
    assert bulb["group"] == "lights"
    assert math.isclose(bulb["flux_lm"], 4 * math.pi * 100.0, rel_tol=1e-12)
    assert bulb["stated_flux_lm"] is None
    document = json.loads(solution.to_json(photometric=True))
    (floor,) = document["surfaces"]
    # ρ = 0.5 grey: illuminance is 683·Y(B/ρ), luminance 683·Y(B)/π.
    b = floor["radiosity"][1]
    assert math.isclose(floor["illuminance_lx"], 683.0 * b / 0.5, rel_tol=1e-9)
    assert math.isclose(floor["luminance_cd_m2"], 683.0 * b / math.pi, rel_tol=1e-9)
    assert "luminance_cd_m2" not in json.loads(solution.to_json())["surfaces"][0]
