"""`solve(quality=...)` is the command line's `--quality`: the same meshes, the same numbers."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import radiosity as rad
from conftest import CORNELL_JSON, REPO
from radiosity._radiosity import quality_elements


def cli() -> Path:
    """The release `radiosity` program ($RADIOSITY_CLI, else the workspace's target folder).

    `scripts/test-python` builds it and sets $RADIOSITY_CLI; the test fails rather than skips
    without it, since the comparison is the point.
    """
    given = os.environ.get("RADIOSITY_CLI")
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    path = Path(given) if given else target / "release" / "radiosity"
    assert path.is_file(), (
        f"no radiosity CLI at {path}: run `cargo build --release -p radiosity-cli` "
        "(scripts/test-python does) or set RADIOSITY_CLI"
    )
    return path


def cli_solve(tmp_path: Path, *args: str) -> dict[str, Any]:
    out = tmp_path / "solution.json"
    run = subprocess.run(
        [str(cli()), "solve", str(CORNELL_JSON), "--quiet", "-o", str(out), *args],
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    document: dict[str, Any] = json.loads(out.read_text())
    return document


def test_the_quality_names_are_the_command_lines() -> None:
    assert rad.quality_names() == ["draft", "default", "high"]


def test_draft_meshes_as_the_command_line_does(tmp_path: Path) -> None:
    document = cli_solve(tmp_path, "--quality", "draft")
    solution = rad.solve(CORNELL_JSON, quality="draft")
    assert solution.mesh.n_elements == document["elements"]
    # Draft is a uniform mesh of the preset's 2 000 elements (the core's figure), unrefined.
    assert quality_elements("draft") == 2000
    assert solution.mesh.n_elements == cornell_elements(2000)
    assert solution.radiosity.shape == (document["elements"], 3)


def cornell_elements(target: int) -> int:
    """Elements of scenes/cornell.json's uniform mesh for an element target."""
    return rad.load(CORNELL_JSON).mesh(elements=target).n_elements


def test_the_default_solve_is_the_command_lines(tmp_path: Path) -> None:
    # The defaults of both, the seed given to both: the same refined mesh and solution.
    document = cli_solve(tmp_path, "--seed", "1")
    solution = rad.solve(CORNELL_JSON, seed=1)
    assert solution.mesh.n_elements == document["elements"]
    assert solution.radiosity.shape == (document["elements"], 3)
    # The default preset refines its 1 000 base elements adaptively: more than it started with.
    assert document["elements"] > cornell_elements(quality_elements("default"))
    assert solution.report.solver == document["report"]["solver"]
    assert rad.load(CORNELL_JSON).surfaces == [s["name"] for s in document["surfaces"]]
    expected = np.array([s["radiosity"] for s in document["surfaces"]])
    np.testing.assert_allclose(solution.surface_radiosity, expected, rtol=1e-9, atol=1e-12)


def test_explicit_elements_override_the_presets_base_count() -> None:
    solution = rad.solve(CORNELL_JSON, quality="draft", elements=300)
    assert solution.mesh.n_elements == cornell_elements(300)


def test_an_unknown_quality_names_the_accepted_ones() -> None:
    with pytest.raises(ValueError, match=r'unknown quality "best".*draft, default, high'):
        rad.solve(CORNELL_JSON, quality="best")
    # Also for a Mesh, which is solved as it is but still gets its quality checked.
    mesh = rad.load(CORNELL_JSON).mesh(elements=60)
    with pytest.raises(rad.OptionError, match=r'unknown quality "Draft"'):
        rad.solve(mesh, quality="Draft")


def test_to_json_is_the_command_lines_solution_document(tmp_path: Path) -> None:
    # One core type writes both: the same keys, and the same numbers for the same solve.
    document = cli_solve(tmp_path, "--quality", "draft", "--seed", "3")
    ours = json.loads(rad.solve(CORNELL_JSON, quality="draft", seed=3).to_json())
    assert set(ours) == set(document)
    for key in ("scene", "elements", "units", "solver_choice", "surfaces"):
        assert ours[key] == document[key], key
    timing = {"seconds"}
    report = {k: v for k, v in ours["report"].items() if k not in timing}
    assert report == {k: v for k, v in document["report"].items() if k not in timing}
    assert set(ours["times"]) == set(document["times"])
