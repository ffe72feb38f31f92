"""The lab axes: every module names an axis as 0, 1, 2 or "x", "y", "z"."""

import numpy as np

from granheat.errors import ConfigError

AXES = "xyz"


def axis_index(axis, where: str = "axis") -> int:
    """0, 1 or 2 from an int or one of 'x', 'y', 'z' (either case); ``where`` names the
    option or key in the error."""
    if isinstance(axis, str) and axis.lower() in AXES:
        return AXES.index(axis.lower())
    if isinstance(axis, (int, np.integer)) and not isinstance(axis, bool) and 0 <= int(axis) <= 2:
        return int(axis)
    raise ConfigError(f"{where}: axis {axis!r} must be 0, 1, 2 or x, y, z")


__all__ = ["AXES", "axis_index"]
