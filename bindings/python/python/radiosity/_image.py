"""Images: numpy arrays of radiance that display themselves in Jupyter."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _radiosity

__all__ = ["Image"]


class Image(np.ndarray[Any, np.dtype[np.float32]]):
    """A rendered image: a numpy array of shape (height, width, 3), float32.

    Each value is linear radiance L = B/π in W/(m²·sr), RGB, row 0 at the top. It is a plain
    `numpy.ndarray` in every other respect; in Jupyter it shows itself as a PNG, tone-mapped
    as `save_image(..., exposure=0.0)` writes it.
    """

    def _repr_png_(self) -> bytes | None:
        """PNG bytes for IPython's display (sRGB, exposure 0); None unless (h, w, 3)."""
        if self.ndim != 3 or self.shape[2] != 3 or self.shape[0] == 0 or self.shape[1] == 0:
            return None
        pixels = np.ascontiguousarray(self, dtype=np.float32).view(np.ndarray)
        return _radiosity.encode_png(pixels, _radiosity.DEFAULT_EXPOSURE)
