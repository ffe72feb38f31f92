"""Export of granheat trajectories to the tools of the field, SI units throughout.

* :func:`write_lammps_dump`: a LAMMPS text dump (``dump custom`` with ``dump_modify time
  yes``) that OVITO, VMD and granheat's own reader (:func:`granheat.micromechanics.read_dump`)
  open: ``ITEM: TIME``, ``ITEM: TIMESTEP``, the box with the run's boundary flags (``ff`` on
  the wall-normal axis, ``pp`` on periodic axes, ``fm`` on the other bounded axes: the box
  of the flow axis is no wall) and the columns ``id type x y z vx vy vz omegax omegay omegaz
  radius``.
* :func:`write_contacts_dump`: the contacts of each frame in the layout of LAMMPS's ``dump
  local`` with ``dump_modify label BONDS`` (OVITO's "Load trajectory" modifier reads it as
  the bonds of the particles): ``ParticleIdentifiers.A ParticleIdentifiers.B`` (atom ids),
  ``Overlap`` [m] and ``Force.X Force.Y Force.Z`` [N], the contact force on particle A.
* :func:`write_vtk`: one VTK unstructured grid (``.vtu``, through meshio) per frame and a
  ParaView collection (``.pvd``) that lists them with their times.
"""

from pathlib import Path

import numpy as np

from granheat.micromechanics.lammps_dump import write_dump
from granheat.outputs import atomic_path, transaction
from granheat.trajectory import count_frames, read_frames, read_metadata, walls_of

#: Column names of the contacts file (OVITO maps the first two onto the bond topology).
CONTACT_COLUMNS = ("ParticleIdentifiers.A", "ParticleIdentifiers.B", "Overlap", "Force.X",
                   "Force.Y", "Force.Z")


def _wall_axis(trajectory) -> int | None:
    """The wall-normal axis of a run that has walls on it (metadata), else None."""
    meta = read_metadata(trajectory)
    axis = meta.get("wall_axis")
    walls = {w.axis for w in walls_of(meta, str(trajectory))}
    return int(axis) if axis is not None and int(axis) in walls else None


def _flags(frame, wall_axis) -> list[str]:
    return ["pp" if p else ("ff" if k == wall_axis else "fm")
            for k, p in enumerate(frame.periodic)]


def write_lammps_dump(trajectory, target, start: int = 0, stop: int | None = None) -> Path:
    """Write frames ``start`` to ``stop`` of ``trajectory`` (frames.h5) as one LAMMPS text
    dump ``target`` (SI: m, s, m/s, rad/s); see the module docstring for the layout. OVITO
    maps ``radius`` to the particle size."""
    write_dump(target, read_frames(trajectory, start, stop),
               walls_axis=_wall_axis(trajectory))
    return Path(target)


def write_contacts_dump(trajectory, target, start: int = 0, stop: int | None = None) -> Path:
    """Write the contacts of frames ``start`` to ``stop`` of ``trajectory`` as a LAMMPS
    ``dump local`` text file ``target`` (one block per frame, the frame's box and boundary
    flags as in :func:`write_lammps_dump`; a frame without stored contacts, such as one of
    the fine-frame tail, has no entries). Columns :data:`CONTACT_COLUMNS`: the two atom ids,
    the overlap [m] and the force on the first particle [N] (NaN where the run stored no
    forces)."""
    axis = _wall_axis(trajectory)
    with atomic_path(target) as tmp, tmp.open("w") as out:
        for frame in read_frames(trajectory, start, stop):
            pairs = (np.zeros((0, 2), np.int64) if frame.contact_pairs is None
                     else np.asarray(frame.contact_pairs, np.int64).reshape(-1, 2))
            m = len(pairs)
            overlap = (np.full(m, np.nan) if frame.contact_overlap is None
                       else np.asarray(frame.contact_overlap, float))
            force = (np.full((m, 3), np.nan) if frame.contact_force is None
                     else np.asarray(frame.contact_force, float).reshape(-1, 3))
            out.write(f"ITEM: TIME\n{float(frame.time)!r}\nITEM: TIMESTEP\n{int(frame.step)}\n"
                      f"ITEM: NUMBER OF BONDS\n{m}\n"
                      f"ITEM: BOX BOUNDS {' '.join(_flags(frame, axis))}\n")
            box = np.asarray(frame.box, float)
            for k in range(3):
                out.write(f"{float(box[0, k])!r} {float(box[1, k])!r}\n")
            out.write("ITEM: BONDS " + " ".join(CONTACT_COLUMNS) + "\n")
            if m:
                np.savetxt(out, np.column_stack([pairs, overlap, force]),
                           fmt=["%d", "%d"] + ["%.17g"] * 4)
    return Path(target)


def vtk_paths(target, n_frames: int) -> list[Path]:
    """The ``.vtu`` files of a ``.pvd`` collection ``target``: ``NAME/NAME_<k>.vtu`` beside
    it, k the frame's index in the export."""
    target = Path(target)
    folder = target.with_suffix("")
    return [folder / f"{folder.name}_{k:06d}.vtu" for k in range(n_frames)]


def write_vtk(trajectory, target, start: int = 0, stop: int | None = None) -> list[Path]:
    """Write frames ``start`` to ``stop`` of ``trajectory`` as VTK unstructured grids of
    vertices (one ``.vtu`` per frame, :func:`vtk_paths`) and the ParaView collection
    ``target`` (``.pvd``) listing them at their times [s]. Point data: ``id``, ``type``,
    ``radius`` [m], ``velocity`` [m/s], ``omega`` [rad/s] (the last two where stored); the
    times are in the ``.pvd`` (meshio writes no field data to ``.vtu``, so the box is not in
    these files). Returns the files written, the ``.pvd`` first; all of them appear together
    or none (a transaction)."""
    import meshio

    target = Path(target)
    total = len(range(count_frames(trajectory))[start:stop])
    paths = vtk_paths(target, total)
    entries = []
    with transaction(files=[target, *paths]):
        for path, frame in zip(paths, read_frames(trajectory, start, stop), strict=True):
            data = {"id": np.asarray(frame.ids, np.int64),
                    "type": np.asarray(frame.types, np.int32),
                    "radius": np.asarray(frame.radii, float)}
            if frame.velocities is not None:
                data["velocity"] = np.asarray(frame.velocities, float)
            if frame.angular_velocities is not None:
                data["omega"] = np.asarray(frame.angular_velocities, float)
            mesh = meshio.Mesh(np.asarray(frame.positions, float),
                               [("vertex", np.arange(frame.n).reshape(-1, 1))],
                               point_data=data)
            with atomic_path(path) as tmp:
                meshio.write(tmp, mesh, file_format="vtu")
            entries.append(f'    <DataSet timestep="{float(frame.time)!r}" part="0" '
                           f'file="{path.parent.name}/{path.name}"/>')
        with atomic_path(target) as tmp:
            tmp.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
                           'byte_order="LittleEndian">\n  <Collection>\n' +
                           "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return [target, *paths]
