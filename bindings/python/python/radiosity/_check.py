"""The typed shape of `check`'s report: the JSON document of `radiosity check --json`."""

from __future__ import annotations

from typing import TypedDict


class SurfaceCheck(TypedDict):
    """One surface: solved against path-traced area-averaged radiosity (W/m²)."""

    name: str
    area: float
    """Geometric area of one side in m²."""
    sides: int
    """1, or 2 for a two-sided surface (whose values average both sides)."""
    solved: list[float]
    """The solution's area-averaged radiosity, W/m² per RGB channel."""
    solved_sum: float
    estimate: list[float]
    """The path tracer's estimate, W/m² per RGB channel."""
    estimate_sum: float
    standard_error: list[float]
    standard_error_sum: float
    relative_difference: float | None
    """(solved − estimate) / estimate of the channel sums; None where only the estimate is 0."""
    z: float | None
    """(solved − estimate) / standard error; None where they differ and the estimate is exact."""
    samples: int


class WorstSurface(TypedDict):
    """A surface of the largest |relative difference|."""

    name: str
    relative_difference: float | None
    z: float | None


class CheckSummary(TypedDict):
    """Totals over every surface."""

    surfaces: int
    area_weighted_mean_abs_relative_difference: float
    power_weighted_mean_abs_relative_difference: float
    power_weighted_mean_relative_standard_error: float
    worst: list[WorstSurface]
    beyond_3_standard_errors: int
    samples: int
    pilot_samples: int
    seconds: float


class CheckReport(TypedDict):
    """Every surface's solved against its path-traced radiosity (W/m²), and the totals."""

    scene: str
    method: str
    scalar: str
    """What the ``*_sum`` fields are: the sum of the R, G and B channels, W/m²."""
    seed: int
    batches: int
    samples_per_surface: int | None
    target_relative_error: float | None
    elements: int
    surfaces: list[SurfaceCheck]
    summary: CheckSummary
