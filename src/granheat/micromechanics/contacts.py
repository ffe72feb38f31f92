"""Particle-particle contacts and the coordination number (Fig. 3e).

The coordination number of a particle is the number of *other particles* it touches (wall
contacts are not counted), as defined in the paper's Fig. 3e. The contact criterion is
explicit (:class:`ContactCriterion`): either the contact list the DEM wrote with the frame
(``source="run"``), or geometry (``source="geometry"``): particles i and j touch when their
surface gap h = |x_j - x_i| - R_i - R_j is at most ``gap_tolerance`` [m] (0: overlap or
exact touching; a small positive value also counts near-contacts, useful for packings that
were relaxed to zero overlap). Neighbours come from ``scipy.spatial.cKDTree`` with minimum
images on periodic axes (through :meth:`granheat.packing.Packing.neighbour_pairs`).
"""

from dataclasses import dataclass

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.packing import Packing

SOURCES = ("geometry", "run")


@dataclass(frozen=True)
class ContactCriterion:
    """How contacts are found (module docstring).

    Parameters
    ----------
    source : str, optional
        "geometry" (surface gap <= ``gap_tolerance``) or "run" (the frame's
        ``contact_pairs``, as written by the DEM).
    gap_tolerance : float, optional
        Largest surface gap that counts as a contact [m].

    Raises
    ------
    ConfigError
        If ``source`` is unknown or ``gap_tolerance`` not finite.
    """

    source: str = "geometry"
    gap_tolerance: float = 0.0

    def __post_init__(self):
        if self.source not in SOURCES:
            raise ConfigError(f"contact source {self.source!r}: expected one of "
                              f"{', '.join(SOURCES)}")
        if not np.isfinite(self.gap_tolerance):
            raise ConfigError("contact gap tolerance must be finite")

    def describe(self) -> str:
        """One line for reports and table headers."""
        if self.source == "run":
            return "contacts as written by the DEM (frame contact_pairs)"
        return f"geometric contact: surface gap <= {self.gap_tolerance:g} m"


#: The default criterion: geometric contact at overlap or exact touching (gap <= 0).
OVERLAP = ContactCriterion()


def frame_packing(frame) -> Packing:
    """The spheres of a :class:`granheat.trajectory.Frame` as a :class:`Packing` (no walls)."""
    box = np.asarray(frame.box, float)
    return Packing(frame.positions, frame.radii, box[0], box[1], frame.periodic)


def contact_pairs(frame, criterion: ContactCriterion = OVERLAP) -> np.ndarray:
    """Particle pairs in contact in a frame.

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    criterion : ContactCriterion, optional
        How contacts are found.

    Returns
    -------
    numpy.ndarray
        Row indices of the pairs, shape (M, 2).
    """
    if criterion.source == "run":
        if frame.contact_pairs is None:
            raise DataError(f"frame at step {frame.step}: no contact_pairs in the run; use "
                            "geometric contacts")
        ids = np.asarray(frame.ids)
        order = np.argsort(ids, kind="stable")
        pairs = np.asarray(frame.contact_pairs, np.int64).reshape(-1, 2)
        pos = np.searchsorted(ids[order], pairs)
        pos = np.minimum(pos, len(ids) - 1)
        known = np.all(ids[order][pos] == pairs, axis=1)  # wall contacts carry no particle id
        rows = order[pos[known]]
        return rows[rows[:, 0] != rows[:, 1]]
    pairs, _, _ = frame_packing(frame).neighbour_pairs(criterion.gap_tolerance)
    return pairs


def coordination_numbers(frame, criterion: ContactCriterion = OVERLAP) -> np.ndarray:
    """Number of particles each particle of a frame touches (Fig. 3e; walls are not counted).

    Parameters
    ----------
    frame : Frame
        A frame of a run (:class:`granheat.trajectory.Frame`), SI.
    criterion : ContactCriterion, optional
        How contacts are found.

    Returns
    -------
    numpy.ndarray
        Coordination numbers, shape (N,), int.
    """
    pairs = contact_pairs(frame, criterion)
    return np.bincount(pairs.ravel(), minlength=frame.n)
