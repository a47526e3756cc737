"""Type stubs of the compiled module `radiosity._radiosity` (checked by mypy's stubtest).

Defaults written `...` are the core's (`DEFAULT_*` below, and the core's option types), not
repeated here.
"""

from collections.abc import Callable, Mapping, Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt

from ._image import Image

__all__ = [
    "DEFAULT_ELEMENTS",
    "DEFAULT_EMITTER_RAYS_PER_PAIR",
    "DEFAULT_ESTIMATOR",
    "DEFAULT_EXPOSURE",
    "DEFAULT_LINK_ERROR",
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_QUALITY",
    "DEFAULT_RAYS_PER_PAIR",
    "DEFAULT_SOLVER",
    "DEFAULT_TARGET_ERROR",
    "DEFAULT_TOLERANCE",
    "Mesh",
    "Scene",
    "Solution",
    "SolveReport",
    "__version__",
    "builtin_scene",
    "builtin_scenes",
    "check",
    "encode_png",
    "load_scene",
    "parse_scene",
    "quality_elements",
    "quality_names",
    "read_image",
    "solve",
    "solver_names",
    "view_factors",
    "write_image",
]

__version__: str

# The core's defaults, which the Python half's keyword defaults are.
DEFAULT_QUALITY: str
DEFAULT_SOLVER: str
DEFAULT_TOLERANCE: float
DEFAULT_MAX_ITERATIONS: int
DEFAULT_ESTIMATOR: str
DEFAULT_RAYS_PER_PAIR: int
DEFAULT_EMITTER_RAYS_PER_PAIR: int
DEFAULT_LINK_ERROR: float
DEFAULT_ELEMENTS: int
DEFAULT_TARGET_ERROR: float
DEFAULT_EXPOSURE: float

_Progress = Callable[[str, int, int], object]

@final
class Scene:
    """A validated scene: planar polygons with diffuse materials, and cameras, in metres."""

    @property
    def name(self) -> str:
        """Short name: the file stem, or the built-in scene's name."""
    @property
    def source(self) -> str:
        """Where the scene came from, as error messages name it."""
    @property
    def surfaces(self) -> list[str]:
        """Surface names in scene order: the rows and columns of `view_factors`."""
    @property
    def surface_areas(self) -> npt.NDArray[np.float64]:
        """Area of each surface (one side) in m², in scene order."""
    @property
    def materials(self) -> list[str]:
        """Material names in scene order."""
    @property
    def cameras(self) -> list[str]:
        """Camera names, sorted."""
    @property
    def warnings(self) -> list[str]:
        """What was dropped or clamped while loading."""
    @property
    def total_area(self) -> float:
        """Total area of all surfaces in m² (each surface once)."""
    @property
    def metres_per_unit(self) -> float:
        """Metres per unit of the scene description (0.001 for a scene in mm)."""
    def mesh(self, elements: int = ..., max_element_area: float | None = None) -> Mesh:
        """Subdivides every surface into about `elements` elements (each at most
        `max_element_area` m²)."""

@final
class Mesh:
    """A meshed scene: every surface subdivided into elements of constant radiosity."""

    @property
    def scene(self) -> Scene:
        """The scene this mesh subdivides."""
    @property
    def n_elements(self) -> int:
        """Number of elements."""
    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
    def __len__(self) -> int: ...
    @property
    def areas(self) -> npt.NDArray[np.float64]:
        """Element areas in m², shape (n_elements,)."""
    @property
    def centroids(self) -> npt.NDArray[np.float64]:
        """Element centroids in metres, shape (n_elements, 3)."""
    @property
    def normals(self) -> npt.NDArray[np.float64]:
        """Unit normals of each element's live side, shape (n_elements, 3)."""
    @property
    def surface_index(self) -> npt.NDArray[np.int64]:
        """Index into `Scene.surfaces` of each element's surface, shape (n_elements,)."""
    @property
    def is_back(self) -> npt.NDArray[np.bool_]:
        """True for elements on the back of a two-sided surface, shape (n_elements,)."""
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """Vertex positions in metres, shape (n_vertices, 3)."""

@final
class SolveReport:
    """What the solve did: solver, sweeps, residuals, time."""

    @property
    def solver(self) -> str:
        """The solver's name."""
    @property
    def iterations(self) -> int:
        """Sweeps performed (0 for the direct solver; shots for progressive refinement)."""
    @property
    def residual(self) -> float:
        """Final relative residual ‖E − M·B‖₂ / ‖E‖₂, the largest over the channels."""
    @property
    def residuals(self) -> npt.NDArray[np.float64]:
        """Relative residual before the first sweep and after each sweep."""
    @property
    def tolerance(self) -> float:
        """The tolerance the solve stopped at (relative residual)."""
    @property
    def seconds(self) -> float:
        """Wall time of the solve in seconds."""
    @property
    def capped_senders(self) -> int:
        """Senders a dense solve scaled down so that no bounce gains power (0 if sound)."""

@final
class Solution:
    """A solved scene: radiosity per element and per vertex, ready to render."""

    @property
    def radiosity(self) -> npt.NDArray[np.float64]:
        """Radiosity B of each element in W/m², shape (n_elements, 3) RGB."""
    @property
    def is_intermediate(self) -> bool:
        """True when progressive refinement stopped at `shots` before the tolerance."""
    @property
    def display_radiosity(self) -> npt.NDArray[np.float64]:
        """What images show of each element in W/m², shape (n_elements, 3)."""
    @property
    def ambient(self) -> npt.NDArray[np.float64] | None:
        """The ambient term in W/m², shape (3,), of a solve with `shots`; else None."""
    @property
    def vertex_radiosity(self) -> npt.NDArray[np.float64]:
        """Radiosity at each mesh vertex in W/m², shape (n_vertices, 3)."""
    @property
    def surface_radiosity(self) -> npt.NDArray[np.float64]:
        """Area-averaged radiosity of the front of each surface in W/m², (n_surfaces, 3)."""
    @property
    def groups(self) -> list[str]:
        """The scene's light groups by name: the emitters dimmed together."""
    @property
    def group_radiosity(self) -> npt.NDArray[np.float64]:
        """Each group's own radiosity in W/m², shape (n_groups, n_elements, 3)."""
    def mix(
        self,
        weights: Sequence[float | Sequence[float]] | Mapping[str, float | Sequence[float]],
    ) -> npt.NDArray[np.float64]:
        """Radiosity per element with group g's emission scaled by weights[g]: Σ w_g B_g."""
    @property
    def report(self) -> SolveReport:
        """The solve report."""
    @property
    def mesh(self) -> Mesh:
        """The mesh that was solved."""
    @property
    def times(self) -> dict[str, float]:
        """Wall time of each stage in seconds: mesh, bvh, form_factors, solve, direct_light."""
    def render(
        self,
        camera: str | None = None,
        *,
        width: int = ...,
        height: int = ...,
        samples: int = ...,
        flat: bool = False,
        seed: int = ...,
        progress: _Progress | None = None,
    ) -> Image:
        """Renders radiance L = B/π in W/(m²·sr), shape (height, width, 3), float32."""
    def export(self, path: str) -> None:
        """Writes the meshed, solved scene: `.glb`, `.gltf` or `.ply`, by extension."""
    def to_json(self, *, photometric: bool = False) -> str:
        """The solution document as JSON, as `radiosity solve -o` writes it; with
        `photometric`, each surface's luminance (cd/m²) and illuminance (lux) too."""
    def irradiance(
        self,
        points: Sequence[Sequence[float]],
        *,
        normal: Sequence[float] = ...,
        rays: int = ...,
        shadow_rays: int = ...,
        seed: int = 0,
        progress: _Progress | None = None,
    ) -> npt.NDArray[np.float64]:
        """Irradiance in W/m², shape (n, 3), at points (scene units) facing `normal`."""
    def illuminance(
        self,
        points: Sequence[Sequence[float]],
        *,
        normal: Sequence[float] = ...,
        rays: int = ...,
        shadow_rays: int = ...,
        seed: int = 0,
        progress: _Progress | None = None,
    ) -> npt.NDArray[np.float64]:
        """Illuminance in lux, shape (n,), at points (scene units) facing `normal`."""
    @property
    def lights(self) -> list[dict[str, Any]]:
        """The scene's lights that are not surfaces: name, type, group, flux_lm, stated_flux_lm."""

def load_scene(path: str, units: str | None = None, allow_outside_paths: bool = False) -> Scene:
    """Reads and validates a scene file."""

def parse_scene(
    json: str,
    name: str,
    source: str,
    base_dir: str | None = None,
    allow_outside_paths: bool = False,
) -> Scene:
    """Parses and validates scene JSON."""

def builtin_scene(name: str) -> Scene | None:
    """The built-in scene called `name`, or None."""

def builtin_scenes() -> list[tuple[str, str]]:
    """(name, description) of every built-in scene."""

def check(
    solution: Solution,
    *,
    samples: int | None = None,
    target_error: float = ...,
    seed: int = ...,
    progress: _Progress | None = None,
) -> str:
    """The check report of the solution (see `radiosity.check`) as a JSON string."""

def solver_names() -> list[str]:
    """The names `solve(solver=...)` accepts."""

def quality_names() -> list[str]:
    """The names `solve(quality=...)` accepts: the command line's `--quality` values."""

def quality_elements(quality: str) -> int:
    """The base element count of a solution preset (`solve` without `elements`)."""

def view_factors(
    mesh: Mesh,
    *,
    estimator: str = ...,
    rays_per_pair: int = ...,
    emitter_rays_per_pair: int = ...,
    seed: int = ...,
    progress: _Progress | None = None,
) -> npt.NDArray[np.float64]:
    """Surface-to-surface view factors F[I, J] of the mesh's scene, occlusion included."""

def solve(
    mesh: Mesh,
    *,
    quality: str | None = None,
    solver: str = ...,
    tolerance: float = ...,
    max_iterations: int = ...,
    estimator: str = ...,
    rays_per_pair: int = ...,
    emitter_rays_per_pair: int = ...,
    seed: int = ...,
    link_error: float = ...,
    shots: int | None = None,
    progress: _Progress | None = None,
) -> Solution:
    """Solves the radiosity equation B = E + ρ F B on the mesh."""

def write_image(path: str, image: npt.NDArray[np.float32], exposure: float = ...) -> None:
    """Writes an image by extension (.png tone-mapped, .exr / .pfm linear)."""

def read_image(path: str) -> npt.NDArray[np.float32]:
    """Reads an image as linear radiance, shape (height, width, 3)."""

def encode_png(image: npt.NDArray[np.float32], exposure: float = ...) -> bytes:
    """PNG bytes of the image, tone-mapped as `write_image` does."""
