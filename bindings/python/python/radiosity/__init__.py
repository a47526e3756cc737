"""Diffuse global illumination by the radiosity method, on numpy arrays.

Every stage of the engine's pipeline is a call of its own::

    import radiosity as rad

    scene = rad.load("scenes/cornell.json")   # a path, a dict of the same schema, or
                                              # rad.scenes.cornell_box()
    mesh = scene.mesh(elements=2000)          # elements of constant radiosity
    F = rad.view_factors(scene)               # surfaces × surfaces, occlusion included
    sol = rad.solve(mesh, solver="gauss-seidel", tolerance=1e-4)
    sol.radiosity                             # (n_elements, 3) float64, W/m²
    img = sol.render(camera="default", width=256, height=256)  # (256, 256, 3) float32
    rad.save_image("cornell.png", img, exposure=0.0)
    report = rad.check(sol, samples=4096)     # each surface path traced, ± a standard error

Units: lengths in metres inside the engine (a scene file says its own unit), radiosity B and
emission E in W/m², pixel values are radiance L = B/π in W/(m²·sr).

The long calls (`view_factors`, `solve`, `check`, `Solution.render`) release the GIL, stop on Ctrl-C
with `KeyboardInterrupt`, and call `progress(stage, done, total)` if given: on the calling
thread, when a stage starts, about 20 times a second while it runs, and when it ends; an
exception raised by the callback cancels the work and is re-raised.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping
from typing import Any, TypeAlias

import numpy as np
import numpy.typing as npt

from . import _radiosity, scenes
from ._check import CheckReport, CheckSummary, SurfaceCheck, WorstSurface
from ._errors import (
    CancelledError,
    ConvergenceError,
    FileError,
    ImageError,
    MemoryLimitError,
    OptionError,
    RadiosityError,
    SceneError,
)
from ._image import Image
from ._radiosity import (
    Mesh,
    Scene,
    Solution,
    SolveReport,
    __version__,
    quality_names,
    solver_names,
)
from ._radiosity import check as _check
from ._radiosity import quality_elements as _quality_elements
from ._radiosity import read_image as _read_image
from ._radiosity import solve as _solve
from ._radiosity import view_factors as _view_factors
from ._radiosity import write_image as _write_image

__all__ = [
    "CancelledError",
    "CheckReport",
    "CheckSummary",
    "ConvergenceError",
    "FileError",
    "Image",
    "ImageError",
    "MemoryLimitError",
    "Mesh",
    "OptionError",
    "Progress",
    "RadiosityError",
    "Scene",
    "SceneError",
    "SceneLike",
    "Solution",
    "SolveReport",
    "SurfaceCheck",
    "WorstSurface",
    "__version__",
    "check",
    "load",
    "quality_names",
    "read_image",
    "save_image",
    "scenes",
    "solve",
    "solver_names",
    "view_factors",
]

SceneLike: TypeAlias = "Scene | str | os.PathLike[str] | Mapping[str, Any]"
"""What every call taking a scene accepts: a `Scene`, a file path, or a dict of the JSON schema."""

Progress: TypeAlias = Callable[[str, int, int], object]
"""A progress callback: `progress(stage, done, total)`, units of work of the current stage."""


def _json_default(value: object) -> object:
    """Lets numpy arrays and scalars appear in a scene dict."""
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    raise TypeError(f"a scene dict holds a {type(value).__name__}, which JSON cannot represent")


def load(
    scene: SceneLike,
    *,
    units: str | None = None,
    name: str = "scene",
    base_dir: str | os.PathLike[str] | None = None,
    allow_outside_paths: bool = False,
) -> Scene:
    """Reads and validates a scene.

    Args:
        scene: a path to a JSON scene (docs/scene-format.md) or to an `.obj`, `.gltf` or
            `.glb` file; or a dict with the same schema as the JSON format; or a `Scene`
            (returned as it is).
        units: the length unit of a mesh file given as the scene ("mm", "cm", "m", "in",
            "ft"); OBJ has none, glTF is in metres.
        name: the short name of a dict scene (a file's name is its stem).
        base_dir: the folder that the mesh includes (``"meshes"``) of a dict scene are
            relative to; without it a dict scene may not include mesh files.
        allow_outside_paths: let the scene name files outside its folder (a file's, or
            `base_dir` for a dict) and its subfolders: absolute paths, ``../`` and symbolic
            links that lead out. By default every file a scene names (mesh includes,
            ``mtllib``, texture maps, glTF buffers and images, photometric files) must lie
            there, so that a scene from elsewhere cannot read other files. Only for scenes
            you trust.

    Raises:
        SceneError: the scene is not valid (the message names the element and the fix).
        FileError: the file cannot be read.
    """
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, Mapping):
        text = json.dumps(dict(scene), indent=1, default=_json_default)
        folder = None if base_dir is None else os.fspath(base_dir)
        return _radiosity.parse_scene(
            text, name, f"<dict scene {name!r}>", folder, allow_outside_paths
        )
    if isinstance(scene, str | os.PathLike):
        return _radiosity.load_scene(os.fspath(scene), units, allow_outside_paths)
    raise TypeError(f"a scene is a path, a dict or a radiosity.Scene, not a {type(scene).__name__}")


def _mesh(
    scene: SceneLike | Mesh,
    elements: int,
    max_element_area: float | None,
    allow_outside_paths: bool = False,
) -> Mesh:
    if isinstance(scene, Mesh):
        return scene
    return load(scene, allow_outside_paths=allow_outside_paths).mesh(
        elements=elements, max_element_area=max_element_area
    )


def view_factors(
    scene: SceneLike | Mesh,
    *,
    elements: int = _radiosity.DEFAULT_ELEMENTS,
    max_element_area: float | None = None,
    estimator: str = _radiosity.DEFAULT_ESTIMATOR,
    rays_per_pair: int = _radiosity.DEFAULT_RAYS_PER_PAIR,
    emitter_rays_per_pair: int = _radiosity.DEFAULT_EMITTER_RAYS_PER_PAIR,
    seed: int = 0,
    progress: Progress | None = None,
    allow_outside_paths: bool = False,
) -> npt.NDArray[np.float64]:
    """The surface-to-surface view-factor matrix, occlusion included.

    ``F[i, j]`` is the fraction of the power leaving surface i (in `Scene.surfaces` order)
    that reaches surface j, dimensionless; rows of a closed scene sum to 1. It is computed
    from element form factors, F_IJ = (1/A_I) Σ_{i∈I} A_i Σ_{j∈J} F_ij.

    Args:
        scene: a `Mesh`, or a scene (path, dict, `Scene`) to mesh with `elements` and
            `max_element_area` (m²); both are ignored for a `Mesh`.
        estimator: "contour" (Lambert's exact contour formula times sampled visibility) or
            "monte-carlo" (stratified area-to-area sampling).
        rays_per_pair: the most visibility rays an element pair gets (Monte Carlo: samples).
        emitter_rays_per_pair: visibility rays for pairs with an emitter.
        seed: seed of all random sampling; the same seed gives the same bits on any number
            of threads.
        progress: optional callback `progress(stage, done, total)`.
        allow_outside_paths: let a scene read from a path name files outside its folder
            (see `load`).

    Returns:
        A (n_surfaces, n_surfaces) float64 array.
    """
    return _view_factors(
        _mesh(scene, elements, max_element_area, allow_outside_paths),
        estimator=estimator,
        rays_per_pair=rays_per_pair,
        emitter_rays_per_pair=emitter_rays_per_pair,
        seed=seed,
        progress=progress,
    )


def solve(
    scene: SceneLike | Mesh,
    *,
    quality: str = _radiosity.DEFAULT_QUALITY,
    solver: str = _radiosity.DEFAULT_SOLVER,
    tolerance: float = _radiosity.DEFAULT_TOLERANCE,
    max_iterations: int = _radiosity.DEFAULT_MAX_ITERATIONS,
    elements: int | None = None,
    max_element_area: float | None = None,
    estimator: str = _radiosity.DEFAULT_ESTIMATOR,
    rays_per_pair: int = _radiosity.DEFAULT_RAYS_PER_PAIR,
    emitter_rays_per_pair: int = _radiosity.DEFAULT_EMITTER_RAYS_PER_PAIR,
    seed: int = 0,
    link_error: float = _radiosity.DEFAULT_LINK_ERROR,
    shots: int | None = None,
    progress: Progress | None = None,
    allow_outside_paths: bool = False,
) -> Solution:
    """Computes the form factors and solves B = E + ρ F B for every element, per channel.

    Args:
        scene: a `Mesh`, solved as it is; or a scene (path, dict, `Scene`) to mesh with
            `quality`, `elements` and `max_element_area` (m²), which are ignored for a `Mesh`.
        quality: the solution preset, one of `quality_names()`, as `radiosity solve
            --quality`: "draft" (a uniform mesh of 2 000 elements), "default" (1 000
            elements refined adaptively at shadows, contacts and fast changes of the solved
            light) or "high" (the same from 2 000). The refinement stops before the dense
            limit and does not apply to the hierarchical solver.
        elements: the base mesh's target element count, overriding the preset's (as
            `--elements` does); None takes the preset's.
        solver: one of `solver_names()`: "jacobi", "gauss-seidel", "direct" (LU, small
            meshes only), "progressive" (progressive refinement), "hierarchical"
            (hierarchical radiosity with clustering: no dense matrix, for big meshes) or
            "auto", the default (gauss-seidel up to 10 000 elements, hierarchical beyond;
            `report.solver` says which ran).
        tolerance: stop when the relative residual ‖E − M·B‖₂ / ‖E‖₂ of every channel is at
            most this.
        max_iterations: give up after this many sweeps, raising `ConvergenceError`.
        estimator, rays_per_pair, emitter_rays_per_pair, seed: as for `view_factors`.
        link_error: hierarchical solver only: a link is refined while the uncertain part of
            what it carries exceeds this fraction of its receiver's irradiance (smaller: more
            accurate, more links).
        shots: "progressive" only: stop after this many shots (at least 1), or sooner at the
            tolerance, without raising: an intermediate state (`Solution.is_intermediate`)
            whose `render()` shows `display_radiosity`, B_i + ρ_i · `ambient`, the light not
            yet shot spread as Cohen et al.'s (1988) ambient term.
        progress: optional callback `progress(stage, done, total)`.
        allow_outside_paths: let a scene read from a path name files outside its folder
            (see `load`).

    Returns:
        The `Solution`: `radiosity` in W/m², the `report`, and `render()`.

    Raises:
        SceneError: no surface emits light.
        OptionError: an unknown quality, solver or estimator, a non-positive tolerance,
            `shots` below 1 or with a solver other than "progressive".
        ConvergenceError: the tolerance was not reached within `max_iterations`.
    """
    # The preset's element count comes from the engine, as the command line's does; the
    # name is checked even for a `Mesh`.
    base = _quality_elements(quality)
    meshed = isinstance(scene, Mesh)
    return _solve(
        _mesh(scene, base if elements is None else elements, max_element_area, allow_outside_paths),
        quality=None if meshed else quality,
        solver=solver,
        tolerance=tolerance,
        max_iterations=max_iterations,
        estimator=estimator,
        rays_per_pair=rays_per_pair,
        emitter_rays_per_pair=emitter_rays_per_pair,
        seed=seed,
        link_error=link_error,
        shots=shots,
        progress=progress,
    )


def check(
    scene: SceneLike | Mesh | Solution,
    *,
    samples: int | None = None,
    target_error: float = _radiosity.DEFAULT_TARGET_ERROR,
    seed: int = 0,
    quality: str = _radiosity.DEFAULT_QUALITY,
    elements: int | None = None,
    max_element_area: float | None = None,
    solver: str = _radiosity.DEFAULT_SOLVER,
    tolerance: float = _radiosity.DEFAULT_TOLERANCE,
    progress: Progress | None = None,
    allow_outside_paths: bool = False,
) -> CheckReport:
    """Error bars on every surface: an independent path-traced estimate against the solution.

    The solution's residual says how well the discrete equations are solved, not how close
    they are to the light of the scene. A path tracer (Kajiya 1986) of the same meshed
    geometry and materials, which reads nothing of the solution, estimates each surface's
    area-averaged radiosity with a standard error (32 independent batches); a z-score beyond
    about 3 means the solve disagrees by more than the estimate's noise.

    Args:
        scene: a `Solution` to check; or a `Mesh` or scene (path, dict, `Scene`) to solve
            first with `quality`, `elements`, `max_element_area` (m²), `solver`, `tolerance`
            and `seed`, as `solve` does (ignored for a `Solution`).
        samples: path-traced points per surface (at least 64, rounded up to a multiple of
            32); None sizes each surface's sample by a pilot run for `target_error`.
        target_error: the relative standard error each surface is sized for (0.005: 0.5 %).
        seed: seed of the check's (and a solve's) random draws; the same seed gives the same
            report on any number of threads.
        progress: optional callback `progress(stage, done, total)`; the check's stage is
            "check".
        allow_outside_paths: let a scene read from a path name files outside its folder
            (see `load`).

    Returns:
        A `CheckReport` dict, the JSON of `radiosity check --json`: per surface its area
        (m²), ``solved`` and ``estimate`` (W/m², RGB), ``standard_error``, their channel sums,
        ``relative_difference`` and ``z``; and a ``summary`` (area-weighted mean absolute
        relative difference, the worst surfaces, the count beyond 3 standard errors, samples,
        seconds).

    Raises:
        OptionError: `samples` below 64 or `target_error` outside (0, 1).
        SceneError: no surface emits light.
    """
    if not isinstance(scene, Solution):
        scene = solve(
            scene,
            quality=quality,
            solver=solver,
            tolerance=tolerance,
            elements=elements,
            max_element_area=max_element_area,
            seed=seed,
            progress=progress,
            allow_outside_paths=allow_outside_paths,
        )
    text = _check(scene, samples=samples, target_error=target_error, seed=seed, progress=progress)
    report: CheckReport = json.loads(text)
    return report


def save_image(
    path: str | os.PathLike[str],
    image: npt.ArrayLike,
    exposure: float = _radiosity.DEFAULT_EXPOSURE,
) -> None:
    """Writes an image of radiance, by extension, atomically.

    Args:
        path: ``.png`` (tone-mapped 8-bit sRGB), ``.exr`` or ``.pfm`` (linear float32).
        image: an array of shape (height, width, 3): radiance in W/(m²·sr), row 0 at the top.
        exposure: scales a PNG by 2**exposure (stops) before tone mapping; float formats are
            written as they are.

    Raises:
        OptionError: an unknown extension or an array that is not (height, width, 3).
        FileError: the file cannot be written.
    """
    pixels = np.ascontiguousarray(image, dtype=np.float32)
    if pixels.ndim != 3 or pixels.shape[2] != 3:
        raise OptionError(
            f"an image of shape {pixels.shape} was given. Fix: give an array of shape "
            "(height, width, 3), radiance in W/(m²·sr)"
        )
    _write_image(os.fspath(path), pixels.view(np.ndarray), exposure)


def read_image(path: str | os.PathLike[str]) -> Image:
    """Reads an image (EXR, PFM, HDR, PNG) as linear radiance, shape (height, width, 3)."""
    return _read_image(os.fspath(path)).view(Image)
