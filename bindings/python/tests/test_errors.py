"""Each exception class, raised by the bad input that should raise it, with the core's message."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import radiosity as rad
from conftest import CORNELL_JSON, OPPOSED


def cornell_dict() -> dict[str, Any]:
    scene: dict[str, Any] = json.loads(CORNELL_JSON.read_text())
    return scene


def test_every_class_is_a_radiosity_error() -> None:
    for cls in (
        rad.SceneError,
        rad.FileError,
        rad.OptionError,
        rad.MemoryLimitError,
        rad.ImageError,
        rad.ConvergenceError,
        rad.CancelledError,
    ):
        assert issubclass(cls, rad.RadiosityError)
    assert issubclass(rad.FileError, OSError)
    assert issubclass(rad.OptionError, ValueError)
    assert issubclass(rad.MemoryLimitError, MemoryError)


def test_an_impossible_reflectance_is_a_scene_error_naming_material_and_fix() -> None:
    scene = cornell_dict()
    scene["materials"]["white"]["reflectance"] = 1.0
    with pytest.raises(rad.SceneError, match=r'material "white": reflectance 1 is outside') as e:
        rad.load(scene)
    assert "Fix:" in str(e.value)


def test_an_unknown_field_is_a_scene_error_with_line_and_column() -> None:
    scene = copy.deepcopy(OPPOSED)
    scene["colour"] = "red"
    with pytest.raises(
        rad.SceneError, match=r"<dict scene 'scene'>:\d+:\d+: unknown field `colour`"
    ):
        rad.load(scene)


def test_broken_json_in_a_file_is_a_scene_error_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "broken.json"
    path.write_text('{"materials": {,}}')
    with pytest.raises(rad.SceneError, match=r"broken\.json:1:\d+: "):
        rad.load(path)


def test_an_undefined_material_is_a_scene_error_naming_the_surface() -> None:
    scene = copy.deepcopy(OPPOSED)
    scene["surfaces"][1]["material"] = "chalk"
    with pytest.raises(rad.SceneError, match=r'surface "b" .*material "chalk" is not defined'):
        rad.load(scene)


def test_solving_an_unlit_scene_is_a_scene_error() -> None:
    with pytest.raises(rad.SceneError, match="no surface emits light"):
        rad.solve(OPPOSED, quality="draft", elements=20)


def test_a_dict_with_mesh_includes_needs_a_base_dir(tmp_path: Path) -> None:
    (tmp_path / "quad.obj").write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    scene = {"materials": {}, "meshes": [{"mesh": "quad.obj"}]}
    with pytest.raises(rad.SceneError, match="needs a scene file to be relative to"):
        rad.load(scene)
    loaded = rad.load(scene, base_dir=tmp_path)
    assert loaded.total_area == pytest.approx(1.0)


def test_a_missing_file_is_a_file_error_and_an_os_error(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere.json"
    with pytest.raises(rad.FileError, match=r"nowhere\.json: reading the scene failed"):
        rad.load(missing)
    with pytest.raises(OSError, match="nowhere"):
        rad.read_image(tmp_path / "nowhere.exr")


def test_unknown_names_and_impossible_numbers_are_option_errors(
    cornell_solution: rad.Solution,
) -> None:
    furnace = rad.scenes.furnace()
    with pytest.raises(rad.OptionError, match=r'unknown solver "sor".*gauss-seidel'):
        rad.solve(furnace, quality="draft", elements=20, solver="sor")
    with pytest.raises(rad.OptionError, match=r'unknown form-factor estimator "hemicube"'):
        rad.view_factors(furnace, elements=20, estimator="hemicube")
    with pytest.raises(rad.OptionError, match=r"the element target is 0.*\(elements=N\)"):
        furnace.mesh(elements=0)
    with pytest.raises(rad.OptionError, match="tolerance"):
        rad.solve(furnace, quality="draft", elements=20, tolerance=-1.0)
    # Options are named as Python's keywords, not as the command line's flags.
    with pytest.raises(rad.OptionError, match="rays_per_pair=0 is outside"):
        rad.view_factors(furnace, elements=20, rays_per_pair=0)
    with pytest.raises(rad.OptionError, match=r'no camera named "top".*use one of: default'):
        cornell_solution.render(camera="top")
    with pytest.raises(rad.OptionError, match="0×16 pixels"):
        cornell_solution.render(width=0, height=16)
    with pytest.raises(ValueError, match="samples"):
        cornell_solution.render(samples=0)
    with pytest.raises(rad.OptionError, match="no built-in scene"):
        rad.scenes.builtin("kitchen")


def test_bad_image_arguments_are_option_errors(tmp_path: Path) -> None:
    with pytest.raises(rad.OptionError, match=r"shape \(4, 4\)"):
        rad.save_image(tmp_path / "x.png", np.zeros((4, 4)))
    with pytest.raises(rad.OptionError, match=r'unknown image extension "\.bmp"'):
        rad.save_image(tmp_path / "x.bmp", np.zeros((4, 4, 3)))
    assert not (tmp_path / "x.bmp").exists()


def test_a_mesh_too_large_for_memory_is_a_memory_limit_error() -> None:
    with pytest.raises(rad.MemoryLimitError, match="mesh and hierarchy of"):
        rad.scenes.furnace().mesh(elements=10**9)


def test_a_dense_solve_too_large_for_memory_is_a_memory_limit_error() -> None:
    # 300 000 elements fit as a mesh (about 1.2 GB for a hierarchical solve), but their
    # dense matrix (360 GB of f32) fits no machine's memory.
    mesh = rad.scenes.furnace().mesh(elements=300_000)
    with pytest.raises(rad.MemoryLimitError, match="dense form-factor matrix"):
        rad.solve(mesh, solver="jacobi")


def test_a_corrupt_image_is_an_image_error(tmp_path: Path) -> None:
    path = tmp_path / "corrupt.png"
    path.write_bytes(b"not a png")
    with pytest.raises(rad.ImageError, match="Invalid PNG signature"):
        rad.read_image(path)


def test_too_few_sweeps_is_a_convergence_error() -> None:
    with pytest.raises(
        rad.ConvergenceError, match=r"the jacobi solver did not converge.*Fix:"
    ) as raised:
        rad.solve(
            rad.scenes.furnace(),
            quality="draft",
            elements=50,
            solver="jacobi",
            tolerance=1e-12,
            max_iterations=2,
        )
    message = str(raised.value)
    assert 'raise max_iterations=, loosen tolerance=, or use solver="gauss-seidel"' in message
    assert "--" not in message


def test_a_scene_that_is_not_a_path_or_dict_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="not a int"):
        rad.load(42)  # type: ignore[arg-type]


def test_a_callback_raising_cancelled_error_stops_the_call() -> None:
    def cancel(stage: str, done: int, total: int) -> None:
        raise rad.CancelledError(f"stopped during {stage}")

    with pytest.raises(rad.CancelledError, match="stopped during form factors"):
        rad.solve(rad.scenes.cornell_box(), quality="draft", progress=cancel)
