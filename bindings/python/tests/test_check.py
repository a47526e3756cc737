"""`rad.check`: the path tracer's error bars through the Python API, against a closed form."""

from __future__ import annotations

import math

import pytest
import radiosity as rad


def test_the_white_furnace_estimate_is_the_closed_form() -> None:
    # Closed cube, ρ = 0.5, E = 1 W/m² on every face: B = E / (1 − ρ) = 2 W/m² per channel.
    report = rad.check(rad.scenes.furnace(), quality="draft", elements=96, samples=2048, seed=3)
    assert report["scene"] == "furnace"
    assert len(report["surfaces"]) == 6
    for surface in report["surfaces"]:
        assert surface["samples"] == 2048
        assert surface["standard_error_sum"] > 0.0
        assert abs(surface["estimate_sum"] - 6.0) <= 3.0 * surface["standard_error_sum"]
        for value in surface["estimate"]:
            assert value == pytest.approx(2.0, rel=0.005)
        # The solve meets the same closed form.
        assert surface["solved_sum"] == pytest.approx(6.0, rel=1e-3)
    summary = report["summary"]
    assert summary["surfaces"] == 6
    assert summary["samples"] == 6 * 2048
    assert summary["pilot_samples"] == 0


def test_the_report_mirrors_the_json_and_is_reproducible() -> None:
    solution = rad.solve(rad.scenes.cornell_box(), quality="draft", elements=150)
    first = rad.check(solution, samples=256, seed=1)
    again = rad.check(solution, samples=256, seed=1)
    first["summary"]["seconds"] = again["summary"]["seconds"] = 0.0
    assert first == again
    assert first["scalar"].startswith("sum of the R, G and B")
    for surface in first["surfaces"]:
        z = surface["z"]
        assert z is not None
        assert math.isfinite(z)
        if surface["standard_error_sum"] > 0.0:
            difference = surface["solved_sum"] - surface["estimate_sum"]
            assert z == pytest.approx(difference / surface["standard_error_sum"], rel=1e-9)
    names = [s["name"] for s in first["surfaces"]]
    assert names == solution.mesh.scene.surfaces


def test_too_few_samples_raise_an_option_error_naming_the_fix() -> None:
    solution = rad.solve(rad.scenes.cornell_box(), quality="draft", elements=60)
    with pytest.raises(rad.OptionError, match="--samples 64"):
        rad.check(solution, samples=10)


def test_progress_reports_the_check_stage() -> None:
    solution = rad.solve(rad.scenes.cornell_box(), quality="draft", elements=60)
    calls: list[tuple[str, int, int]] = []
    rad.check(
        solution, samples=64, progress=lambda stage, done, total: calls.append((stage, done, total))
    )
    check_calls = [c for c in calls if c[0] == "check"]
    # One unit per batch: 19 surfaces × 32 batches, and the stage ends complete.
    assert check_calls[-1] == ("check", 19 * 32, 19 * 32)
