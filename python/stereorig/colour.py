"""Deprecated: the module is :mod:`stereorig.color` (US spelling, as every public name). This alias, and its
``rgb_to_grey``, warn and go in the next release."""

from __future__ import annotations

import warnings
from typing import Any

from stereorig import color

_RENAMED = {"rgb_to_grey": "rgb_to_gray"}


def __getattr__(name: str) -> Any:
    new = _RENAMED.get(name, name)
    value = getattr(color, new)  # AttributeError for names neither module has
    warnings.warn(f"stereorig.colour.{name} is deprecated: use stereorig.color.{new}", DeprecationWarning, stacklevel=2)
    return value
