"""Rotation helpers beyond the compiled ones."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from stereorig._core import matrix_to_rodrigues, rodrigues_to_matrix


def rodrigues(x: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Like ``cv2.Rodrigues`` without the Jacobian: a 3-vector gives its 3x3 matrix, a 3x3 matrix its vector."""
    a = np.asarray(x, dtype=np.float64)
    if a.shape == (3, 3):
        return matrix_to_rodrigues(a)
    if a.size == 3:
        return rodrigues_to_matrix(a.reshape(3))
    raise ValueError(f"x: expected a rotation vector (3,) or a 3x3 rotation matrix, got shape {a.shape}")
