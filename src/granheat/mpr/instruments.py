"""Sweeps from binary instrument files: NI TDMS (npTDMS) and Zurich Instruments LabOne HDF5.

Both give the columns of a sweep table (:class:`~granheat.mpr.sweep_data.Column`), which
:func:`granheat.mpr.read_sweep` identifies and converts to SI like the columns
of a text file:

* **TDMS** (NI LabVIEW): a file holds groups of channels; each channel is a column named
  by the channel (``group/channel`` when two groups have a channel of that name), with the
  unit of its standard ``unit_string`` property, or of a unit in the name
  (``Amplitude (mK)``).
* **LabOne HDF5** (Zurich Instruments, File > Save as HDF5 of the Sweeper): the sweep is a
  group holding the datasets ``frequency`` [Hz], ``r`` [V rms], ``phase`` [rad],
  optionally ``rstddev``, ``phasestddev``, ``x``, ``y``, under
  ``/000/devNNNN/demods/0/sample``; the file must hold one such group.
"""

from pathlib import Path

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.inputs import readable_file
from granheat.mpr.sweep_data import Column


def tdms_columns(path) -> list[Column]:
    """The channels of a TDMS file as sweep columns (see the module docstring)."""
    try:
        from nptdms import TdmsFile
    except ImportError as exc:
        raise ConfigError("reading TDMS files needs npTDMS: pip install "
                          "'granheat[mpr]' (or npTDMS)") from exc
    path = readable_file(Path(path))
    with path.open("rb") as handle:
        if handle.read(4) != b"TDSm":  # the lead-in tag of every TDMS segment
            raise DataError(f"{path}: not a TDMS file (no 'TDSm' lead-in)")
    try:
        tdms = TdmsFile.read(path)
    except Exception as exc:  # npTDMS raises ValueError, KeyError, struct.error...
        raise DataError(f"{path}: not a readable TDMS file ({exc})") from exc
    channels = [(g.name, c) for g in tdms.groups() for c in g.channels()]
    names = [c.name for _, c in channels]
    columns = []
    for group, channel in channels:
        header = channel.name if names.count(channel.name) == 1 else f"{group}/{channel.name}"
        unit = str(channel.properties.get("unit_string", "")).strip() or None
        columns.append(Column(header, unit, np.asarray(channel[:]).ravel(),
                              lambda i, h=header: f"channel {h!r} value {i + 1}"))
    if not columns:
        raise DataError(f"{path}: the TDMS file has no channels")
    return columns


def labone_h5_columns(path) -> list[Column]:
    """The datasets of the one sweep group of a LabOne HDF5 file as sweep columns, named by
    their dataset names (``frequency``, ``r``, ``phase``...)."""
    import h5py

    path = readable_file(Path(path))
    try:
        handle = h5py.File(path, "r")
    except OSError as exc:
        raise DataError(f"{path}: not an HDF5 file ({exc})") from exc
    with handle:
        groups = []

        def visit(name, obj):
            if isinstance(obj, h5py.Group) and "frequency" in obj and ("r" in obj or "x" in obj):
                groups.append(name)

        handle.visititems(visit)
        if not groups:
            raise DataError(f"{path}: no group with the datasets 'frequency' and 'r' (or 'x' "
                            "and 'y'): not a LabOne sweep")
        if len(groups) > 1:
            raise DataError(f"{path}: {len(groups)} sweeps ({', '.join(groups[:3])}...); "
                            "save one demodulator per file")
        group = handle[groups[0]]
        columns = []
        for name, obj in group.items():
            if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiu":
                columns.append(Column(name, None, np.asarray(obj[()], float).ravel(),
                                      lambda i, n=f"/{groups[0]}/{name}":
                                      f"dataset {n!r} value {i + 1}"))
    return columns
