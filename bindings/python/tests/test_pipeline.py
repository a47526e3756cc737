"""Each stage through the Python API, against closed forms, with numpy shapes and dtypes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import radiosity as rad
from conftest import CORNELL_JSON, OPPOSED, PERPENDICULAR

# Exact view factors (Howell's catalogue), to 15 figures.
F_OPPOSED = 0.199824895698387
F_PERPENDICULAR = 0.200043776075403


def test_a_scene_loads_from_a_file_a_dict_and_the_built_ins() -> None:
    from_file = rad.load(CORNELL_JSON)
    from_str = rad.load(str(CORNELL_JSON))
    from_dict = rad.load(json.loads(CORNELL_JSON.read_text()))
    built_in = rad.scenes.cornell_box()
    for scene in (from_file, from_str, from_dict, built_in):
        assert isinstance(scene, rad.Scene)
        assert len(scene.surfaces) == 19
        assert scene.cameras == ["default"]
        assert scene.metres_per_unit == pytest.approx(0.001)
    assert from_file.name == "cornell"
    assert rad.load(built_in) is built_in
    assert set(rad.scenes.names()) == {"cornell", "furnace"}
    areas = built_in.surface_areas
    assert areas.shape == (19,)
    assert areas.dtype == np.float64
    assert areas.sum() == pytest.approx(built_in.total_area)


def test_mesh_arrays_have_one_row_per_element() -> None:
    mesh = rad.scenes.furnace().mesh(elements=600)
    n = mesh.n_elements
    assert len(mesh) == n
    assert 540 <= n <= 700
    assert mesh.areas.shape == (n,)
    assert mesh.areas.dtype == np.float64
    assert mesh.areas.sum() == pytest.approx(6.0, rel=1e-12)  # six faces of a 1 m cube
    for array in (mesh.centroids, mesh.normals):
        assert array.shape == (n, 3)
        assert array.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, rtol=1e-12)
    assert mesh.surface_index.shape == (n,)
    assert mesh.surface_index.dtype == np.int64
    assert set(mesh.surface_index.tolist()) == set(range(6))
    assert mesh.is_back.dtype == np.bool_
    assert not mesh.is_back.any()
    assert mesh.vertices.shape == (mesh.n_vertices, 3)
    assert mesh.scene.name == "furnace"


@pytest.mark.parametrize(
    ("scene", "exact"),
    [(OPPOSED, F_OPPOSED), (PERPENDICULAR, F_PERPENDICULAR)],
    ids=["opposed", "perpendicular"],
)
def test_view_factors_of_unit_squares_match_the_closed_form(
    scene: dict[str, Any], exact: float
) -> None:
    # The default settings (2000 elements) claim 0.1 %.
    F = rad.view_factors(scene)
    assert F.shape == (2, 2)
    assert F.dtype == np.float64
    assert F[0, 1] == pytest.approx(exact, rel=1e-3)
    assert F[1, 0] == pytest.approx(exact, rel=1e-3)  # equal areas: reciprocity
    assert F[0, 0] == 0.0  # a flat surface does not see itself


def test_rows_of_the_closed_furnace_sum_to_one() -> None:
    F = rad.view_factors(rad.scenes.furnace(), elements=300)
    assert F.shape == (6, 6)
    np.testing.assert_allclose(F.sum(axis=1), 1.0, rtol=5e-3)
    np.testing.assert_allclose(F, F.T, atol=1e-6)  # equal areas: reciprocity


@pytest.mark.parametrize("solver", rad.solver_names())
def test_the_white_furnace_solves_to_e_over_one_minus_rho(solver: str) -> None:
    # A closed cube, ρ = 0.5, E = 1 W/m²: B = E / (1 − ρ) = 2 W/m² everywhere.
    # The hierarchical solver is checked refined close to element level: its coarse links
    # are not yet accurate enough for 0.5 % per element (see BENCHMARKS.md).
    sol = rad.solve(
        rad.scenes.furnace(),
        quality="draft",
        elements=300,
        solver=solver,
        tolerance=1e-6,
        link_error=1e-7,
    )
    assert sol.radiosity.shape == (sol.mesh.n_elements, 3)
    np.testing.assert_allclose(sol.radiosity, 2.0, rtol=5e-3)
    np.testing.assert_allclose(sol.surface_radiosity, 2.0, rtol=5e-3)
    # "auto" names the solver it chose: a dense one at 300 elements.
    assert sol.report.solver == (solver if solver != "auto" else "gauss-seidel")
    assert sol.report.residual <= 1e-6


def test_a_solution_has_arrays_a_report_and_renders(cornell_solution: rad.Solution) -> None:
    sol = cornell_solution
    n = sol.mesh.n_elements
    assert sol.radiosity.shape == (n, 3)
    assert sol.radiosity.dtype == np.float64
    assert (sol.radiosity >= 0).all()
    assert sol.vertex_radiosity.shape == (sol.mesh.n_vertices, 3)
    assert sol.surface_radiosity.shape == (19, 3)
    report = sol.report
    assert report.solver == "gauss-seidel"
    assert report.iterations >= 1
    assert report.residuals.dtype == np.float64
    assert report.residuals.shape == (report.iterations + 1,)
    assert report.residuals[-1] == report.residual <= report.tolerance == 1e-4
    assert report.residuals[0] > report.residual
    # The Cornell box's factors are sound: the power bound leaves every sender as it is.
    assert report.capped_senders == 0
    assert set(sol.times) == {"mesh", "bvh", "form_factors", "solve", "direct_light"}

    img = sol.render(camera="default", width=48, height=32, samples=4)
    assert isinstance(img, np.ndarray)
    assert isinstance(img, rad.Image)
    assert img.shape == (32, 48, 3)
    assert img.dtype == np.float32
    # The light is radiance (17, 12, 4) W/(m²·sr); nothing is brighter, and the box is lit.
    assert img.min() >= 0.0
    assert img.max() <= 17.0 + 1e-3
    assert img.mean() > 0.05
    assert np.array_equal(img, sol.render(width=48, height=32, samples=4))  # same seed, same bits
    assert np.array_equal(sol.render(flat=True, width=8, height=8).shape, (8, 8, 3))


def test_images_save_read_and_show_in_jupyter(
    cornell_solution: rad.Solution, tmp_path: Path
) -> None:
    img = cornell_solution.render(width=40, height=30, samples=1)
    png = img._repr_png_()
    assert png is not None
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    assert img[0]._repr_png_() is None  # a row is no image

    rad.save_image(tmp_path / "c.png", img, exposure=1.0)
    assert (tmp_path / "c.png").read_bytes().startswith(b"\x89PNG")
    rad.save_image(tmp_path / "c.exr", img)
    back = rad.read_image(tmp_path / "c.exr")
    assert isinstance(back, rad.Image)
    assert back.dtype == np.float32
    assert np.array_equal(back, img)  # EXR is lossless float32
    rad.save_image(tmp_path / "plain.pfm", np.ones((2, 3, 3)))  # any array-like of (h, w, 3)
    np.testing.assert_array_equal(rad.read_image(tmp_path / "plain.pfm"), 1.0)


def test_a_dict_and_a_file_give_identical_results() -> None:
    as_dict = json.loads(CORNELL_JSON.read_text())
    by_file = rad.solve(CORNELL_JSON, quality="draft", elements=300)
    by_dict = rad.solve(as_dict, quality="draft", elements=300)
    assert np.array_equal(by_file.radiosity, by_dict.radiosity)
    assert by_file.report.iterations == by_dict.report.iterations
    np.testing.assert_array_equal(
        rad.view_factors(CORNELL_JSON, elements=300), rad.view_factors(as_dict, elements=300)
    )
    img_file = by_file.render(width=16, height=16, samples=1)
    img_dict = by_dict.render(width=16, height=16, samples=1)
    assert np.array_equal(img_file, img_dict)


def test_a_dict_may_hold_numpy_values() -> None:
    scene = json.loads(CORNELL_JSON.read_text())
    scene["surfaces"][0]["polygon"] = np.array(scene["surfaces"][0]["polygon"])
    assert rad.load(scene).total_area == pytest.approx(rad.load(CORNELL_JSON).total_area)


def test_a_solved_scene_exports(cornell_solution: rad.Solution, tmp_path: Path) -> None:
    cornell_solution.export(str(tmp_path / "cornell.glb"))
    assert (tmp_path / "cornell.glb").read_bytes()[:4] == b"glTF"


def test_progressive_refinement_stops_after_shots_with_the_ambient_term() -> None:
    # The white furnace (closed, uniform ρ = 0.5, E = 1 W/m²): after any number of shots the
    # display radiosity B + ρ · ambient averages to the converged 2 W/m².
    mesh = rad.scenes.furnace().mesh(elements=300)
    early = rad.solve(mesh, solver="progressive", shots=10)
    assert early.is_intermediate
    assert early.report.iterations == 10
    assert early.report.residual > early.report.tolerance
    ambient = early.ambient
    assert ambient is not None
    assert ambient.shape == (3,)
    assert (ambient > 1.0).all()
    areas = mesh.areas
    raw_mean = (early.radiosity * areas[:, None]).sum(axis=0) / areas.sum()
    shown_mean = (early.display_radiosity * areas[:, None]).sum(axis=0) / areas.sum()
    assert (raw_mean < 1.1).all()
    np.testing.assert_allclose(shown_mean, 2.0, rtol=1e-5)
    np.testing.assert_allclose(early.display_radiosity, early.radiosity + 0.5 * ambient)
    assert early.render(width=8, height=8, samples=1).mean() > 0.9 * 2.0 / np.pi

    done = rad.solve(mesh, solver="progressive", shots=10**9)
    assert not done.is_intermediate
    assert done.ambient is not None
    assert (done.ambient < 1e-3).all()
    assert np.array_equal(done.display_radiosity, done.radiosity)
    plain = rad.solve(mesh, solver="progressive")
    assert np.array_equal(done.radiosity, plain.radiosity)
    assert plain.ambient is None
    assert not plain.is_intermediate


@pytest.mark.parametrize(
    ("solver", "shots"), [("progressive", 0), ("progressive", -2), ("jacobi", 5)]
)
def test_bad_shots_are_option_errors(solver: str, shots: int) -> None:
    with pytest.raises(rad.OptionError, match="shots"):
        rad.solve(rad.scenes.furnace(), quality="draft", elements=60, solver=solver, shots=shots)
