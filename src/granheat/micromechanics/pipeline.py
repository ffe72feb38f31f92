"""One call from a run (granheat HDF5 or LAMMPS dump) to profiles, the first layer, L_D and
the predicted air gap: the API the ``granheat analyze`` command and the study pipeline use.

``analyze_run(path, options)`` reads the frames once, runs
:class:`~granheat.micromechanics.WallProfiles` and (when frame times are known)
:class:`~granheat.micromechanics.TransverseMSD` side by side, and returns a
:class:`~granheat.micromechanics.RunAnalysis`; :func:`~granheat.micromechanics.profiles_columns`
and :func:`~granheat.micromechanics.write_profiles_csv` give the tidy table (one row per run and
bin, every value with ``_err``).

A granheat run whose sampling ends in a fine-frame tail (``sampling.tail_frames``, frames a
few milliseconds apart, recorded in the metadata as ``sampling_tail``) is read in two
parts: the profiles over the main frames (a block time apart, so that the blocks of the
errors are independent) and the MSD over the tail, whose spacing resolves D_p/U.

L_D, the predicted D_air and the MSD diffusivity are results only where they have a
meaning: not for a bed at rest (the run's target velocity is 0, or U = 0 was given), and
not where U is not resolved from zero or the frames are too few to give its error. There
:class:`~granheat.micromechanics.RunAnalysis` holds NaN and its ``notes`` say why (the summary
CSV's ``notes`` column, and the ``granheat analyze`` output).
"""

import csv
import io
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from granheat.errors import ConfigError, DataError
from granheat.micromechanics.contacts import ContactCriterion
from granheat.micromechanics.diffusion import MSDResult, TransverseMSD
from granheat.micromechanics.kinetic_theory import (
    diffusion_length,
    diffusion_length_error,
    flowing_air_gap,
)
from granheat.micromechanics.lammps_dump import DumpUnits, count_dump_frames, dump_walls, read_dump
from granheat.micromechanics.layers import DEFAULT_LAYOUT, layer_bounds
from granheat.micromechanics.profiles import COLUMNS, ProfileResult, WallProfiles
from granheat.micromechanics.wall_frame import (
    WallGeometry,
    axis_index,
    default_flow_axis,
    geometry_from_metadata,
)
from granheat.outputs import write_csv
from granheat.results import Result, rows_of

#: Default distance [D_p] that the profiles keep from spanwise walls (walls on the lateral
#: axis): the corner particles next to them are not the x-wall's first layer (about 13 % of
#: each bin of a 15 D_p channel without it).
LATERAL_CLEARANCE_DP = 2.0


@dataclass(frozen=True)
class AnalysisOptions:
    """Everything :func:`analyze_run` needs besides the path (SI units).

    Parameters
    ----------
    wall_axis : int or str, optional
        Wall-normal axis (0-2 or "x"/"y"/"z"); None takes the run metadata's or the dump's
        single ``ff`` axis.
    flow_axis : int or str, optional
        Flow axis; None as for ``wall_axis``.
    walls : tuple of (float, int), optional
        ((position [m], normal), ...) overriding the run's walls.
    fold : bool, optional
        Fold both walls onto one profile.
    bin_width : float, optional
        Bin width [m]; None takes D_p/20.
    y_max : float, optional
        The last bin edge [m].
    diameter : float, optional
        D_p [m]; None takes the mean diameter.
    density : float, optional
        Particle density [kg/m3].
    restitution : float, optional
        Coefficient of restitution e_p [-].
    temperature : str, optional
        "transverse" or "isotropic" reading of T.
    contacts : ContactCriterion, optional
        The contact criterion; None skips the coordination numbers.
    window : dict, optional
        {axis: (lo, hi) [m]}; None takes the measurement section that a granheat DEM run
        records in its metadata (clear of outlet, feed and surface) and ``lateral_clearance``
        clear of spanwise walls; ``{}`` takes every particle.
    n_blocks : int, optional
        Number of blocks for the standard errors.
    start, stop, step : int, optional
        Select frames by index, as a slice does.
    msd_max_lag : int, optional
        The longest MSD lag [frames]; 0 turns the MSD off (every frame is a time origin).
    lateral_clearance : float, optional
        Clearance of spanwise walls [D_p]; None takes
        :data:`~granheat.micromechanics.pipeline.LATERAL_CLEARANCE_DP`.
    units : DumpUnits, optional
        Units of a LAMMPS dump.
    dt : float, optional
        DEM time step of a dump [s].
    radius : float, optional
        Constant particle radius of a dump without a size column [m].
    velocity : float, optional
        Bed velocity U for L_D and D_air [m/s]; None takes the measured mean flow speed.
    d_air_stationary : float, optional
        D_air(0) of the stationary bed [m]; None gives no predicted D_air.
    d_air_stationary_err : float, optional
        Its standard error [m].
    """

    wall_axis: object = None
    flow_axis: object = None
    walls: tuple | None = None
    fold: bool = True
    bin_width: float | None = None
    y_max: float | None = None
    diameter: float | None = None
    density: float = 3480.0
    restitution: float = 0.5
    temperature: str = "transverse"
    contacts: ContactCriterion | None = field(default_factory=ContactCriterion)
    window: dict | None = None
    n_blocks: int = 5
    start: int = 0
    stop: int | None = None
    step: int = 1
    msd_max_lag: int = 200
    lateral_clearance: float | None = None
    units: DumpUnits = field(default_factory=DumpUnits)
    dt: float | None = None
    radius: float | None = None
    velocity: float | None = None
    d_air_stationary: float | None = None
    d_air_stationary_err: float = 0.0


@dataclass(frozen=True)
class Trajectory:
    """An opened run: ``label``, ``path``, ``geometry``, frame count and a frame reader;
    ``tail_from`` the index among the selected frames of the first fine-frame tail frame
    (None: no tail), ``target_velocity`` [m/s] from the run metadata (None if unknown)."""

    label: str
    path: Path
    kind: str
    geometry: WallGeometry
    n_frames: int
    options: AnalysisOptions
    tail_from: int | None = None
    target_velocity: float | None = None

    def frames(self):
        """Iterate the selected frames (SI :class:`~granheat.trajectory.Frame` objects)."""
        o = self.options
        if self.kind == "hdf5":
            from granheat.trajectory import read_frames

            return read_frames(self.path, o.start, o.stop, o.step)
        return read_dump(self.path, o.units, dt=o.dt, radius=o.radius, start=o.start,
                         stop=o.stop, step=o.step)


def open_trajectory(path, options: AnalysisOptions = AnalysisOptions()) -> Trajectory:
    """Open a granheat HDF5 run (file or run folder holding ``frames.h5``) or a LAMMPS dump
    and resolve its wall geometry.

    Parameters
    ----------
    path : str or path-like
        The run or dump.
    options : AnalysisOptions, optional
        Geometry, bins, physics, averaging and frame selection.

    Returns
    -------
    Trajectory
        The opened run: its label, geometry and a frame reader.
    """
    import h5py

    path = Path(path)
    if path.is_dir():
        path = path / "frames.h5"
    if not path.is_file():
        raise DataError(f"{path}: no such file")
    o = options
    if h5py.is_hdf5(path):
        from granheat.trajectory import count_frames, read_metadata

        meta = read_metadata(path)
        if o.walls is not None:
            axis = axis_index(o.wall_axis if o.wall_axis is not None else meta.get("wall_axis"),
                              "wall axis")
            flow = o.flow_axis if o.flow_axis is not None else meta.get("flow_axis")
            geometry = WallGeometry(axis, tuple(o.walls), default_flow_axis(axis)
                                    if flow is None else axis_index(flow, "flow axis"), o.fold)
        else:
            geometry = geometry_from_metadata(meta, wall_axis=o.wall_axis,
                                              flow_axis=o.flow_axis, fold=o.fold,
                                              source=str(path))
        section = meta.get("measurement_section")
        if o.window is None:
            window = {}
            if section and int(section["axis"]) != geometry.axis:
                window[int(section["axis"])] = tuple(section["limits"])
            window.update(_lateral_window(path, meta, geometry, o.lateral_clearance))
            o = replace(o, window=window or None)
        total = count_frames(path)
        kind = "hdf5"
        tail = meta.get("sampling_tail")
        target = meta.get("target_velocity")
    else:
        if o.walls is not None:
            if o.wall_axis is None:
                raise ConfigError("explicit walls need the wall-normal axis")
            axis, walls = axis_index(o.wall_axis, "wall axis"), tuple(o.walls)
        else:
            axis, walls = dump_walls(path, o.units, None if o.wall_axis is None
                                     else axis_index(o.wall_axis, "wall axis"))
        flow = (default_flow_axis(axis) if o.flow_axis is None
                else axis_index(o.flow_axis, "flow axis"))
        geometry = WallGeometry(axis, walls, flow, o.fold)
        total = count_dump_frames(path)
        kind = "dump"
        tail = target = None
    selected = range(total)[o.start:o.stop:o.step]
    if len(selected) == 0:
        raise DataError(f"{path}: no frames selected (file has {total})")
    tail_from = None
    if tail:
        tail_from = next((k for k, i in enumerate(selected) if i >= int(tail["first_frame"])),
                         len(selected))
    return Trajectory(path.parent.name if path.name == "frames.h5" else path.stem, path, kind,
                      geometry, len(selected), o, tail_from,
                      None if target is None else float(target))


def _lateral_window(path, meta, geometry: WallGeometry, clearance) -> dict:
    """{lateral axis: (lo, hi) [m]} ``clearance`` D_p (default
    :data:`~granheat.micromechanics.pipeline.LATERAL_CLEARANCE_DP`) inside the spanwise walls of
    a run's metadata, or {} without such walls, with a clearance of 0, or where the walls are
    too close to keep any of the cross-section."""
    from granheat.trajectory import read_frames, walls_of

    c = LATERAL_CLEARANCE_DP if clearance is None else float(clearance)
    side = [w for w in walls_of(meta, str(path)) if w.axis == geometry.lateral_axis]
    if c <= 0 or len(side) != 2:
        return {}
    first = next(iter(read_frames(path, 0, 1)))
    d = float(np.mean(2 * first.radii))
    lo, hi = sorted(w.position for w in side)
    if hi - lo <= 2 * c * d + d:
        return {}
    return {geometry.lateral_axis: (lo + c * d, hi - c * d)}


#: The first-layer quantities of a run's summary (``first_layer_NAME`` and its ``_err``),
#: beside the MSD's ``first_layer_D_yy_msd``.
FIRST_LAYER_QUANTITIES = ("D_yy", "D_yy_transverse", "D_yy_isotropic", "v_fluct_x",
                          "v_fluct_y", "v_fluct_z", "solid_fraction", "P_center", "E_trans",
                          "E_rot", "E_trans_fluct_xy", "E_rot_fluct", "coordination")


@dataclass(frozen=True)
class RunAnalysis(Result):
    """Results of one run; NaN where a value has no meaning (see the module docstring), and the
    notes then say why.

    The result face of :mod:`granheat.results` (figures in :mod:`granheat.micromechanics.plots`);
    :func:`analyze_run` makes it.

    Parameters
    ----------
    label : str
        The run's label.
    path : pathlib.Path
        The run's file or folder.
    geometry : WallGeometry
        Its wall geometry.
    profiles : ProfileResult
        The profiles across the wall.
    msd : MSDResult or None
        The wall-normal MSD, or None when it is off.
    velocity : float
        Bed velocity U [m/s].
    velocity_err : float
        Its standard error [m/s].
    first_layer : dict
        {quantity: (value, error)} of the ``"paper"`` layer at y = 0.5 D_p.
    diffusion_length : float
        L_D [m] (Eq. 6).
    diffusion_length_err : float
        Its standard error [m].
    air_gap : float
        The predicted D_air [m] (Fig. 4d).
    air_gap_err : float
        Its standard error [m].
    notes : tuple of str, optional
        What was skipped or assumed, and why.
    first_layer_msd : tuple of float, optional
        (value, error) of the first layer's D_yy at the lag D_p/U from its MSD [m2/s]
        (beyond the paper).
    diffusion_length_msd : tuple of float, optional
        (value, error) of the L_D that Eq. 6 gives with it [m].
    passage_time : float, optional
        The lag D_p/U [s].
    """

    label: str
    path: Path
    geometry: WallGeometry
    profiles: ProfileResult
    msd: MSDResult | None
    velocity: float
    velocity_err: float
    first_layer: dict[str, tuple[float, float]]
    diffusion_length: float
    diffusion_length_err: float
    air_gap: float
    air_gap_err: float
    notes: tuple[str, ...] = ()
    first_layer_msd: tuple[float, float] = (math.nan, math.nan)
    diffusion_length_msd: tuple[float, float] = (math.nan, math.nan)
    passage_time: float = math.nan

    def table(self) -> list[dict]:
        """:meth:`columns` as rows, one per bin."""
        return rows_of(self.columns())

    def columns(self) -> dict:
        """Tidy columns for this run (see
        :data:`~granheat.micromechanics.pipeline.TABLE_COLUMNS`); ``D_yy_msd`` is the MSD's D_yy
        at the lag D_p/U per starting bin (NaN where it cannot be read)."""
        t = self.profiles.columns()
        n = len(t["y_m"])
        out = {"run": np.array([self.label] * n, dtype=object),
               "U_m_s": np.full(n, self.velocity)}
        out.update(t)
        d = e = np.full(n, np.nan)
        if self.msd is not None and math.isfinite(self.passage_time):
            d, e = self.msd.diffusivity_at(self.passage_time, self.profiles.n_blocks)
        out["D_yy_msd"], out["D_yy_msd_err"] = d, e
        return out

    def summary(self) -> dict:
        """Scalars per run: U, the first layer's
        :data:`~granheat.micromechanics.pipeline.FIRST_LAYER_QUANTITIES` (D_yy in both T
        readings among them) and D_yy of the MSD, L_D, D_air, mean coordination number, each
        with its error (SI), and the ``notes``."""
        fl = self.first_layer
        z, z_err = self.profiles.mean_coordination()
        out = {"run": self.label, "U_m_s": self.velocity, "U_m_s_err": self.velocity_err,
               "D_p_m": self.profiles.diameter, "tau_s": self.passage_time}
        for name in FIRST_LAYER_QUANTITIES:
            out[f"first_layer_{name}"], out[f"first_layer_{name}_err"] = fl[name]
        out["first_layer_D_yy_msd"], out["first_layer_D_yy_msd_err"] = self.first_layer_msd
        out["L_D_m"], out["L_D_m_err"] = self.diffusion_length, self.diffusion_length_err
        out["L_D_msd_m"], out["L_D_msd_m_err"] = self.diffusion_length_msd
        out["D_air_m"], out["D_air_m_err"] = self.air_gap, self.air_gap_err
        out["coordination"], out["coordination_err"] = z, z_err
        out["notes"] = "; ".join(self.notes)
        return out


#: Columns of the tidy table, with units; each value column has an ``_err`` column.
TABLE_COLUMNS = {"run": "label", "U_m_s": "m/s", "y_m": "m", "y_Dp": "-", **COLUMNS,
                 "D_yy_msd": "m2/s"}


def analyze_run(path, options: AnalysisOptions = AnalysisOptions(), *,
                progress: bool = False) -> RunAnalysis:
    """Analyse one run (see module docstring).

    Parameters
    ----------
    path : str or path-like
        A granheat run (its folder or ``frames.h5``) or a LAMMPS dump.
    options : AnalysisOptions, optional
        Geometry, bins, physics, averaging and frame selection.
    progress : bool, optional
        Show its progress (:mod:`granheat.progress`).

    Returns
    -------
    RunAnalysis
        Profiles, MSD, U, the first layer, L_D and the predicted D_air.
    """
    from granheat.progress import progress as display

    traj = open_trajectory(path, options)
    o = traj.options
    n_profile = traj.n_frames if traj.tail_from is None else traj.tail_from
    n_msd = traj.n_frames - (traj.tail_from or 0)
    if n_profile < 1:
        raise DataError(f"{traj.path}: no frames before the fine-frame tail")
    profiles = WallProfiles(traj.geometry, bin_width=o.bin_width, y_max=o.y_max,
                            diameter=o.diameter, density=o.density,
                            restitution=o.restitution, temperature=o.temperature,
                            contacts=o.contacts, window=o.window, n_blocks=o.n_blocks).begin()
    notes = []
    frames = iter(traj.frames())
    first = next(frames)
    msd = None
    if o.msd_max_lag > 0 and n_msd >= 2 and math.isfinite(first.time):
        msd = TransverseMSD(traj.geometry, profiles.resolve_edges(first),
                            max_lag=min(o.msd_max_lag, n_msd - 1), window=o.window).begin()
    elif o.msd_max_lag > 0:
        notes.append("MSD not measured: frame times unknown (give dt)"
                     if not math.isfinite(first.time)
                     else f"MSD not measured: {n_msd} frame(s)")

    def feed(k, frame):
        if k < n_profile:
            profiles.step(frame)
        if msd is not None and k >= traj.n_frames - n_msd:
            msd.step(frame)

    feed(0, first)
    with display(enabled=progress, transient=True) as bar:
        task = bar.add_task(f"analysing {traj.label}", total=traj.n_frames, completed=1)
        for k, frame in enumerate(frames, start=1):
            feed(k, frame)
            bar.advance(task)
    result = profiles.finish().result
    msd_result = msd.finish().result if msd is not None else None
    if o.velocity is not None:
        u, u_err = abs(float(o.velocity)), 0.0
    else:
        u, u_err = result.bed_velocity()
    layer = result.first_layer()
    why = _no_passage(traj, o, u, u_err, n_profile)
    if why:
        notes.append(f"no L_D, predicted D_air or MSD diffusivity: {why}")
        tau = math.nan
    else:
        tau = result.diameter / u
    L, L_err = _eq6_length(*layer["D_yy"], result.diameter, u, u_err)
    if o.d_air_stationary is not None and math.isfinite(L):
        gap, gap_err = flowing_air_gap(o.d_air_stationary, L, o.d_air_stationary_err, L_err)
        gap, gap_err = float(gap), float(gap_err)
    else:
        gap = gap_err = math.nan
    d_msd = l_msd = (math.nan, math.nan)
    if msd_result is not None and math.isfinite(tau):
        reason = msd_result.reach(tau)
        if reason:
            notes.append(f"MSD diffusivity at D_p/U not measured: {reason}")
        else:
            lo, hi = layer_bounds(DEFAULT_LAYOUT, 0.5)
            d_msd = msd_result.layer_diffusivity_at(tau, lo * result.diameter,
                                                    hi * result.diameter, o.n_blocks)
            l_msd = _eq6_length(*d_msd, result.diameter, u, u_err)
    if not math.isfinite(tau):
        L = L_err = math.nan
    return RunAnalysis(traj.label, traj.path, traj.geometry, result, msd_result, u, u_err,
                       layer, L, L_err, gap, gap_err, tuple(notes), d_msd, l_msd, tau)


def _no_passage(traj: Trajectory, o: AnalysisOptions, u: float, u_err: float,
                n_frames: int) -> str | None:
    """Why a run has no passage time D_p/U (and so no L_D), or None: a bed at rest (its
    metadata's target velocity 0, or U = 0 given), U not measured, not resolved from zero
    (U <= 3 standard errors) or from too few frames to give its error."""
    if o.velocity is not None:
        return "U = 0 given: a bed at rest has no passage time D_p/U" if u == 0 else None
    if traj.target_velocity == 0.0:
        return "bed at rest (the run's target velocity is 0): no passage time D_p/U"
    if not math.isfinite(u):
        return "no velocities in the frames"
    if not math.isfinite(u_err):
        return f"U not resolved: {n_frames} frame(s) give no error of U"
    if u <= 3.0 * u_err:
        return f"U not resolved from zero (U = {u:.2g} +- {u_err:.1g} m/s)"
    return None


def _eq6_length(d, d_err, diameter, u, u_err) -> tuple[float, float]:
    """L_D of Eq. 6 and its error [m] for a first-layer D_yy ``d`` +- ``d_err`` [m2/s], D_p
    [m] and U +- ``u_err`` [m/s]: NaN without a positive velocity or without a
    non-negative D_yy."""
    if not (math.isfinite(u) and u > 0 and d >= 0):
        return math.nan, math.nan
    return (float(diffusion_length(d, diameter, u)),
            float(diffusion_length_error(d, d_err, diameter, u,
                                         0.0 if not np.isfinite(u_err) else u_err)))


def profiles_columns(analyses) -> dict:
    """The tidy columns (equal-length arrays) of several runs, one after another.

    Repeated run labels get a suffix ``#2``, ``#3``, ... so rows stay distinguishable.

    Parameters
    ----------
    analyses : iterable of RunAnalysis
        The runs.

    Returns
    -------
    dict
        {column: array} (see :data:`~granheat.micromechanics.pipeline.TABLE_COLUMNS`).
    """
    tables = [a.columns() for a in analyses]
    seen: dict = {}
    for t in tables:
        label = t["run"][0] if len(t["run"]) else ""
        seen[label] = seen.get(label, 0) + 1
        if seen[label] > 1:
            t["run"] = np.array([f"{label}#{seen[label]}"] * len(t["run"]), dtype=object)
    if not tables:
        raise ConfigError("no runs to tabulate")
    return {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}


def _csv_text(columns: dict) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    names = list(columns)
    writer.writerow(names)
    n = len(columns[names[0]])
    for i in range(n):
        row = []
        for k in names:
            v = columns[k][i]
            row.append(v if isinstance(v, str) else ("" if not np.isfinite(v) else f"{v:.10g}"))
        writer.writerow(row)
    return buf.getvalue()


def _analysis_metadata(analyses) -> dict:
    """The sidecar metadata of the profile and summary CSVs: units, the contact criterion
    and the D_yy reading (of the first run; the runs of one call share their options)."""
    p = analyses[0].profiles
    return {"units": "SI", "docs": "docs/micromechanics.md",
            "contacts": p.contacts.describe() if p.contacts else "off",
            "D_yy": {"model": "Savage & Dai (1993)", "temperature": p.temperature,
                     "restitution": p.restitution}}


def write_profiles_csv(path, analyses) -> Path:
    """Write the tidy table of several runs and its sidecar ``NAME.csv.json``
    (the units, the contact criterion and the D_yy reading of the first run, and each
    column's unit), atomically; an empty cell is no
    value.

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    analyses : iterable of RunAnalysis
        The runs.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    table = profiles_columns(analyses)
    units = {k: TABLE_COLUMNS[k.removesuffix("_err")] for k in table}
    return write_csv(path, _csv_text(table), "granheat-micromechanics-profiles",
                     {**_analysis_metadata(analyses), "columns": units})


def write_summary_csv(path, analyses) -> Path:
    """Write one row of :meth:`RunAnalysis.summary` per run and its sidecar ``NAME.csv.json``
    (the units, the contact criterion and the D_yy reading of the first run), atomically.

    Parameters
    ----------
    path : str or path-like
        The CSV file.
    analyses : iterable of RunAnalysis
        The runs.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    rows = [a.summary() for a in analyses]
    columns = {k: np.array([r[k] for r in rows], dtype=object if k in ("run", "notes") else float)
               for k in rows[0]}
    return write_csv(path, _csv_text(columns), "granheat-micromechanics-summary",
                     _analysis_metadata(analyses))


def sample_frame(path, options: AnalysisOptions = AnalysisOptions(), frame: int = -1):
    """(the opened :class:`Trajectory`, its frame number ``frame`` among the selected frames,
    -1 the last), reading only that frame."""
    traj = open_trajectory(path, options)
    index = frame if frame >= 0 else traj.n_frames + frame
    if not 0 <= index < traj.n_frames:
        raise ConfigError(f"frame {frame} out of range: {traj.n_frames} frames selected")
    if traj.kind == "hdf5":
        from granheat.trajectory import count_frames

        total = count_frames(traj.path)
    else:
        total = count_dump_frames(traj.path)
    o = traj.options
    absolute = range(total)[o.start:o.stop:o.step][index]
    one = replace(traj, options=replace(o, start=absolute, stop=absolute + 1, step=1))
    return traj, next(iter(one.frames()))


#: The files (and keys) of the samples that the command line cuts, by kind
#: (:data:`~granheat.micromechanics.samples.SAMPLE_KINDS`)
SAMPLE_FILES = {"near_wall": "near_wall_slab", "bulk": "bulk_cube",
                "wall_to_wall": "wall_to_wall_slab"}


def frame_samples(frame, traj: Trajectory, *, wall: int = 0, slab_dp=None, cube_dp=None):
    """The samples of ``frame`` (of ``traj``) that the command line cuts, as the study's
    first position of a frame with one position: the
    :func:`~granheat.micromechanics.sample_plan` of one position of the near-wall
    slab against wall number ``wall``, the bulk cube and, with two walls, the wall-to-wall
    slab, with the contact pairs under ``traj.options.contacts``.

    Parameters
    ----------
    frame : Frame
        A frame of ``traj`` (:func:`sample_frame`), SI.
    traj : Trajectory
        The opened run: its geometry, measurement section (``window``), diameter and
        contact criterion.
    wall : int, optional
        The wall the near-wall slab lies against.
    slab_dp : tuple of float, optional
        (flow, lateral, wall-normal) size of the slab [D_p]; None: the paper's, reduced to
        what fits.
    cube_dp : float, optional
        Edge of the cube [D_p], likewise.

    Returns
    -------
    tuple
        ({name: Packing} by the names of :data:`SAMPLE_FILES`, the
        :class:`~granheat.micromechanics.samples.SampleSizes`).
    """
    from granheat.micromechanics.samples import sample_plan

    g, o = traj.geometry, traj.options
    plan = sample_plan(frame, g, slab_dp=slab_dp, cube_dp=cube_dp, diameter=o.diameter,
                       window=o.window, walls=(wall,), kinds=tuple(SAMPLE_FILES))
    return ({SAMPLE_FILES[p.kind]: p.cut(frame, g, diameter=o.diameter, contacts=o.contacts)
             for p in plan.samples}, plan.sizes)


def cut_samples(path, options: AnalysisOptions = AnalysisOptions(), *, frame: int = -1,
                wall: int = 0, slab_dp=None, cube_dp=None):
    """The near-wall slab and bulk cube of Fig. 3a from one frame of a run and, in a channel
    with two walls, the wall-to-wall slab of the wall resistance (beyond the paper), sized
    and placed as the study places its first sample of a frame with one position
    (:func:`~granheat.micromechanics.sample_plan`).

    Parameters
    ----------
    path : str or path-like
        The run or dump.
    options : AnalysisOptions, optional
        Geometry, bins, physics, averaging and frame selection; contacts are found under
        ``options.contacts``.
    frame : int, optional
        Number of the frame among the selected frames; -1 is the last.
    wall : int, optional
        The wall the near-wall slab lies against.
    slab_dp : tuple of float, optional
        (flow, lateral, wall-normal) size of the slab [D_p], as in
        :func:`~granheat.micromechanics.sample_plan`; None takes the paper's,
        reduced to what fits the run.
    cube_dp : float, optional
        Edge of the cube [D_p], likewise.

    Returns
    -------
    dict
        {"near_wall_slab": Packing, "bulk_cube": Packing, "wall_to_wall_slab": Packing},
        the last only with two walls.
    """
    traj, chosen = sample_frame(path, options, frame)
    return frame_samples(chosen, traj, wall=wall, slab_dp=slab_dp, cube_dp=cube_dp)[0]
