"""The wall frame: distance y from the wall(s) and velocity components in the paper's axes.

The paper's y is the wall-normal distance (Fig. 3a). :class:`WallGeometry` holds the
wall-normal axis of the simulation, its plane walls (position [m], normal +1 or -1 pointing
into the bed, as in :mod:`granheat.trajectory`) and the flow axis. Components are reported in
the *wall frame*: ``x`` = the remaining lab axis (parallel to the wall, across the flow),
``y`` = wall-normal, positive away from the wall into the bed, ``z`` = the flow axis (lab
sign kept). With two walls and ``fold=True`` each particle belongs to its nearer wall, so both
halves of the channel fold onto one profile.
"""

from dataclasses import dataclass

import numpy as np

from granheat.axes import AXES, axis_index
from granheat.errors import ConfigError, DataError
from granheat.packing import Wall
from granheat.trajectory import walls_of


@dataclass(frozen=True)
class WallGeometry:
    """The walls of a run and the axes of the wall frame.

    Parameters
    ----------
    axis : int
        Wall-normal axis (0-2).
    walls : tuple of (float, int)
        Each wall as (position [m], normal +1 or -1) on that axis.
    flow_axis : int
        Flow axis (0-2, not the wall axis).
    fold : bool, optional
        Fold both walls onto one profile.

    Raises
    ------
    ConfigError
        If the axes or walls are invalid.
    """

    axis: int
    walls: tuple[tuple[float, int], ...]
    flow_axis: int
    fold: bool = True

    def __post_init__(self):
        if self.axis not in (0, 1, 2) or self.flow_axis not in (0, 1, 2):
            raise ConfigError("wall geometry: axes must be 0, 1 or 2")
        if self.flow_axis == self.axis:
            raise ConfigError(f"wall geometry: flow axis {AXES[self.flow_axis]} is the "
                              "wall-normal axis")
        walls = tuple((float(p), int(n)) for p, n in self.walls)
        if not 1 <= len(walls) <= 2 or any(n not in (-1, 1) for _, n in walls):
            raise ConfigError("wall geometry: need one or two walls with normal +1 or -1")
        if len(walls) == 2:
            (p0, n0), (p1, n1) = sorted(walls)
            if not (n0 == 1 and n1 == -1 and p1 > p0):
                raise ConfigError("wall geometry: two walls must face each other "
                                  "(lower normal +1, upper normal -1)")
            walls = ((p0, n0), (p1, n1))
        object.__setattr__(self, "walls", walls)

    @property
    def lateral_axis(self) -> int:
        """The lab axis that is neither wall-normal nor flow [0-2]."""
        return 3 - self.axis - self.flow_axis

    @property
    def lab_axes(self) -> tuple[int, int, int]:
        """Lab axes of the wall-frame components (x, y, z) = (lateral, normal, flow)."""
        return (self.lateral_axis, self.axis, self.flow_axis)

    @property
    def plane_walls(self) -> tuple[Wall, ...]:
        """The walls as :class:`granheat.packing.Wall` (axis, position [m], normal)."""
        return tuple(Wall(self.axis, p, n) for p, n in self.walls)

    @property
    def gap(self) -> float:
        """Distance between two walls [m] (inf with one wall)."""
        if len(self.walls) == 2:
            return self.walls[1][0] - self.walls[0][0]
        return float("inf")

    @property
    def default_y_max(self) -> float:
        """Extent of the profile [m]: half the gap when folding two walls, else the gap."""
        return self.gap / 2.0 if (self.fold and len(self.walls) == 2) else self.gap

    def assign(self, positions):
        """The wall each centre belongs to; unfolded, all belong to the first (lower) wall.

        Parameters
        ----------
        positions : array_like
            Centres, shape (N, 3) [m].

        Returns
        -------
        distance : numpy.ndarray
            Distance y from its wall, shape (N,) [m].
        normal : numpy.ndarray
            That wall's normal, shape (N,), +1 or -1.
        """
        s = np.asarray(positions, float)[:, self.axis]
        p0, n0 = self.walls[0]
        y = n0 * (s - p0)
        normal = np.full(len(s), n0)
        if self.fold and len(self.walls) == 2:
            p1, n1 = self.walls[1]
            y1 = n1 * (s - p1)
            second = y1 < y
            y = np.where(second, y1, y)
            normal = np.where(second, n1, normal)
        return y, normal

    def to_wall_frame(self, vectors, normal):
        """Lab vectors in wall-frame components: x lateral, y along ``normal``, z flow.

        Parameters
        ----------
        vectors : array_like
            Lab vectors, shape (N, 3), in any unit.
        normal : array_like
            The normal of each vector's wall, shape (N,), +1 or -1.

        Returns
        -------
        numpy.ndarray
            Wall-frame components, shape (N, 3), in the unit of the input.
        """
        v = np.asarray(vectors, float)
        out = v[:, list(self.lab_axes)].copy()
        out[:, 1] *= normal
        return out

    def to_wall_frame_axial(self, vectors, normal):
        """Lab axial vectors, e.g. angular velocities, in wall-frame components.

        An axial vector changes sign under an improper map: the wall frame is the lab's axes
        permuted and, for a wall with normal -1, y reflected, so the components are those of
        :meth:`to_wall_frame` times det = (permutation parity) * normal. A particle rolling down
        either of two facing walls then has the same wall-frame spin, and its bin's mean spin is
        not cancelled by the fold.

        Parameters
        ----------
        vectors : array_like
            Lab axial vectors, shape (N, 3), in any unit.
        normal : array_like
            The normal of each vector's wall, shape (N,), +1 or -1.

        Returns
        -------
        numpy.ndarray
            Wall-frame components, shape (N, 3), in the unit of the input.
        """
        parity = round(np.linalg.det(np.eye(3)[list(self.lab_axes)]))
        return self.to_wall_frame(vectors, normal) * (parity * np.asarray(normal))[:, None]

    def wall_distances(self, positions):
        """Signed distances from every wall along its normal.

        Parameters
        ----------
        positions : array_like
            Centres, shape (N, 3) [m].

        Returns
        -------
        list of numpy.ndarray
            One array of shape (N,) per wall [m].
        """
        s = np.asarray(positions, float)[:, self.axis]
        return [n * (s - p) for p, n in self.walls]


def geometry_from_metadata(metadata: dict, *, wall_axis=None, flow_axis=None,
                           fold: bool = True, source: str = "run") -> WallGeometry:
    """Wall geometry from a granheat run's metadata (``walls``, ``wall_axis``, ``flow_axis``;
    see :mod:`granheat.trajectory`); explicit arguments override it.

    Parameters
    ----------
    metadata : dict
        The run's metadata.
    wall_axis : int or str, optional
        Wall-normal axis (0-2 or "x"/"y"/"z"); None reads the metadata's.
    flow_axis : int or str, optional
        Flow axis; None reads the metadata's.
    fold : bool, optional
        Fold both walls onto one profile.
    source : str, optional
        What an error message names.

    Returns
    -------
    WallGeometry
        The geometry.

    Raises
    ------
    DataError
        If the metadata give no wall axis or no wall on it.
    """
    if wall_axis is None:
        wall_axis = metadata.get("wall_axis")
    if wall_axis is None:
        raise DataError(f"{source}: metadata has no wall_axis; give the wall-normal axis")
    axis = axis_index(wall_axis, "wall axis")
    walls = [(w.position, w.normal) for w in walls_of(metadata, source) if w.axis == axis]
    if not walls:
        raise DataError(f"{source}: metadata lists no wall on axis {AXES[axis]}")
    if flow_axis is None:
        flow_axis = metadata.get("flow_axis")
    flow = default_flow_axis(axis) if flow_axis is None else axis_index(flow_axis, "flow axis")
    return WallGeometry(axis, tuple(walls), flow, fold)


def default_flow_axis(wall_axis: int) -> int:
    """z, or x when the wall-normal axis is z (used when nothing names the flow axis)."""
    return 0 if wall_axis == 2 else 2


def checked_window(window, geometry: WallGeometry) -> dict:
    """A copy of ``window`` {lab axis: (lo, hi) [m]} (None: no limits), refused unless every
    axis is a lab axis other than the wall-normal one and hi > lo."""
    out = {} if window is None else dict(window)
    for axis, (lo, hi) in out.items():
        if axis == geometry.axis or axis not in (0, 1, 2) or not hi > lo:
            raise ConfigError(f"window on axis {axis!r}: must be a lab axis other than "
                              f"the wall-normal one, with hi > lo")
    return out


def in_window(positions, window: dict) -> np.ndarray:
    """Mask of the centres ``positions`` (N,3) [m] with lo <= x_axis < hi on every axis of
    ``window``."""
    pos = np.asarray(positions, float)
    keep = np.ones(len(pos), bool)
    for axis, (lo, hi) in window.items():
        keep &= (pos[:, axis] >= lo) & (pos[:, axis] < hi)
    return keep
