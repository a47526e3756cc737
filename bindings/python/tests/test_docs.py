"""Every public name has a docstring, and the stubs name what the module has."""

from __future__ import annotations

import inspect

import radiosity as rad
from radiosity import _radiosity


def public_members(obj: object) -> list[tuple[str, object]]:
    return [(n, m) for n, m in inspect.getmembers(obj) if not n.startswith("_")]


def test_every_public_name_has_a_docstring() -> None:
    missing = []
    for name in rad.__all__:
        obj = getattr(rad, name)
        if name in {"SceneLike", "Progress", "__version__"}:  # type aliases and a string
            continue
        if not (inspect.getdoc(obj) or "").strip():
            missing.append(name)
        # Image and the exceptions inherit their members from numpy and the built-ins.
        own = obj is not rad.Image and not (inspect.isclass(obj) and issubclass(obj, BaseException))
        if inspect.isclass(obj) and own:
            for member_name, member in public_members(obj):
                if not (inspect.getdoc(member) or "").strip():
                    missing.append(f"{name}.{member_name}")
    for name, function in public_members(rad.scenes):
        if inspect.isfunction(function) and not (inspect.getdoc(function) or "").strip():
            missing.append(f"scenes.{name}")
    assert missing == []


def test_the_units_are_in_the_docstrings() -> None:
    assert "W/m²" in (inspect.getdoc(rad.Solution.radiosity) or "")
    assert "W/(m²·sr)" in (inspect.getdoc(rad.Solution.render) or "")
    assert "m²" in (inspect.getdoc(rad.Mesh.areas) or "")
    assert "metres" in (inspect.getdoc(rad.Mesh.centroids) or "")
    assert "stops" in (inspect.getdoc(rad.save_image) or "")


def test_the_compiled_module_has_what_the_package_uses() -> None:
    assert set(_radiosity.__all__) >= {"Scene", "Mesh", "Solution", "SolveReport", "solve"}
    assert rad.solver_names() == [
        "jacobi",
        "gauss-seidel",
        "direct",
        "progressive",
        "hierarchical",
        "auto",
    ]
    assert rad.__version__ == _radiosity.__version__


def test_the_keyword_defaults_are_the_engines_and_unchanged() -> None:
    # The Python half reads its defaults from the engine (`_radiosity.DEFAULT_*`); these are
    # the values the keywords have always had.
    solve = inspect.signature(rad.solve).parameters
    expected = {
        "quality": "default",
        "solver": "auto",
        "tolerance": 1e-4,
        "max_iterations": 10_000,
        "estimator": "contour",
        "rays_per_pair": 4,
        "emitter_rays_per_pair": 16,
        "seed": 0,
        "link_error": 0.01,
    }
    assert {name: solve[name].default for name in expected} == expected
    view_factors = inspect.signature(rad.view_factors).parameters
    assert view_factors["elements"].default == 2000
    assert view_factors["estimator"].default == "contour"
    check = inspect.signature(rad.check).parameters
    assert check["target_error"].default == 0.005
    assert check["tolerance"].default == 1e-4
    assert inspect.signature(rad.save_image).parameters["exposure"].default == 0.0
    assert _radiosity.DEFAULT_EXPOSURE == 0.0
