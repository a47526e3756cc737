"""The scenes built into the engine, needing no files."""

from __future__ import annotations

from . import _radiosity
from ._errors import OptionError
from ._radiosity import Scene

__all__ = ["builtin", "cornell_box", "furnace", "names"]


def names() -> dict[str, str]:
    """The built-in scenes: name -> description."""
    return dict(_radiosity.builtin_scenes())


def builtin(name: str) -> Scene:
    """The built-in scene called `name` (see `names()`)."""
    scene = _radiosity.builtin_scene(name)
    if scene is None:
        known = ", ".join(names())
        raise OptionError(f'there is no built-in scene "{name}". Fix: use one of: {known}')
    return scene


def cornell_box() -> Scene:
    """The Cornell box as measured (mm), RGB reflectances, a light of radiance (17, 12, 4)."""
    return builtin("cornell")


def furnace() -> Scene:
    """A closed 1 m cube, reflectance 0.5 and emission 1 W/m² on every face: B = 2 W/m²."""
    return builtin("furnace")
