"""The exception hierarchy of the `radiosity` package.

Every error the engine reports is a `RadiosityError`; the compiled module maps the core's
error type onto these classes in one place, keeping the core's message, which names the file,
the element at fault (surface, material, camera) and the fix.
"""

from __future__ import annotations

__all__ = [
    "CancelledError",
    "ConvergenceError",
    "FileError",
    "ImageError",
    "MemoryLimitError",
    "OptionError",
    "RadiosityError",
    "SceneError",
]


class RadiosityError(Exception):
    """Base class of every error the radiosity engine raises."""


class SceneError(RadiosityError):
    """A scene is not valid JSON, does not follow the schema, or holds an unusable value."""


class FileError(RadiosityError, OSError):
    """A file could not be read or written (a missing scene, an unwritable image)."""


class OptionError(RadiosityError, ValueError):
    """An option cannot be met: an unknown solver or camera, a zero element count, ..."""


class MemoryLimitError(RadiosityError, MemoryError):
    """The work would need more memory than it may use (half of the available memory)."""


class ImageError(RadiosityError):
    """An image could not be encoded or decoded."""


class ConvergenceError(RadiosityError):
    """An iterative solver reached `max_iterations` before the tolerance."""


class CancelledError(RadiosityError):
    """A long call was cancelled.

    A progress callback raises it (or any exception) to stop the call: the engine stops at
    its next check and the call re-raises the callback's exception. Ctrl-C raises
    `KeyboardInterrupt` instead.
    """
