"""Files a scene names must lie in its folder unless `allow_outside_paths=True` (issue 16)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import radiosity as rad

TRIANGLE_OBJ = "v 0 0 0\nv 0 0 1\nv 1 0 1\nf 1 2 3\n"


def lit_scene(mesh: str) -> dict[str, object]:
    return {
        "materials": {"lamp": {"reflectance": 0, "emission": 5}},
        "surfaces": [
            {
                "name": "lamp",
                "material": "lamp",
                "polygon": [[0, 1, 0], [1, 1, 0], [1, 1, 1], [0, 1, 1]],
            }
        ],
        "meshes": [{"mesh": mesh}],
    }


@pytest.fixture
def outside(tmp_path: Path) -> Path:
    """`tmp_path/scene/` holds the scene; `tmp_path/out.obj` lies outside it."""
    (tmp_path / "scene" / "sub").mkdir(parents=True)
    (tmp_path / "out.obj").write_text(TRIANGLE_OBJ)
    (tmp_path / "scene" / "sub" / "in.obj").write_text(TRIANGLE_OBJ)
    (tmp_path / "scene" / "link.obj").symlink_to(tmp_path / "out.obj")
    return tmp_path


@pytest.mark.parametrize("mesh", ["../out.obj", "link.obj", "ABSOLUTE"])
def test_a_file_outside_is_refused_unless_allowed(outside: Path, mesh: str) -> None:
    if mesh == "ABSOLUTE":
        mesh = str(outside / "out.obj")
    path = outside / "scene" / "scene.json"
    path.write_text(json.dumps(lit_scene(mesh)))
    with pytest.raises(rad.FileError, match="outside the folder of the scene") as caught:
        rad.load(path)
    assert "allow_outside_paths=True" in str(caught.value)
    assert len(rad.load(path, allow_outside_paths=True).surfaces) == 2
    solution = rad.solve(path, elements=20, allow_outside_paths=True)
    assert len(solution.radiosity) > 0
    with pytest.raises(rad.FileError, match="outside the folder"):
        rad.solve(path, elements=20)
    # A dict scene is confined to its base_dir.
    with pytest.raises(rad.FileError, match="outside the folder"):
        rad.load(lit_scene(mesh), base_dir=outside / "scene")
    scene = rad.load(lit_scene(mesh), base_dir=outside / "scene", allow_outside_paths=True)
    assert len(scene.surfaces) == 2


def test_a_subfolder_is_inside(outside: Path) -> None:
    path = outside / "scene" / "scene.json"
    path.write_text(json.dumps(lit_scene("sub/in.obj")))
    assert len(rad.load(path).surfaces) == 2
