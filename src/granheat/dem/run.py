"""Running a recipe: fill, settle, drive the flow (and stop it), sample frames, checkpoint,
resume.

Phases in ``state.json``: ``settle``, ``transient`` (a channel until its flow is steady),
``stop`` (a channel with ``flow.stop``, its outlet shut, coming to rest), ``sample``, ``done``.

A run lives in a folder (:mod:`granheat.dem.folder`: its files, and its ``state.json`` as a
:class:`~granheat.dem.folder.RunState`).

A process that writes a run folder (:func:`~granheat.dem.run_recipe`,
:func:`~granheat.dem.resume_run`, :func:`fork_stopped`, :func:`prepare_run`) holds its lock
(:func:`granheat.locks.folder_lock`) meanwhile, so a second process on the same folder is
refused before it writes anything.

Crash safety: frames are buffered between checkpoints; a checkpoint writes a new restart file,
then the trajectory (copied, appended, renamed), then ``state.json`` (renamed), and only then
deletes the previous restart file. Whenever the run dies, ``state.json`` names a restart
file that exists and the number of frames that belong to it; :func:`~granheat.dem.resume_run`
drops any frames beyond that number and continues from the restart, so no frame is lost or
duplicated. An uninterrupted run also continues from each restart file it writes (a new LAMMPS
instance), so on one rank a resumed run reproduces it to the last bit.

Under ``mpirun`` every rank runs :class:`DemRun` with the same commands; decisions use only
arrays gathered on every rank, and only rank 0 writes files.
"""

import dataclasses
import logging
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from granheat import __version__
from granheat.dem import deck, flow_control
from granheat.dem.engine import EngineError, Session, library_path
from granheat.dem.folder import (
    CITATIONS,
    DECK,
    FILL,
    FRAMES,
    LOG,
    RECIPE,
    STATE,
    RunState,
    restart_name,
    run_state,
)
from granheat.dem.recipe import Recipe, load_recipe, recipe_to_data, stopped_channel
from granheat.errors import ConfigError
from granheat.locks import folder_lock
from granheat.outputs import atomic_path, file_mode, write_text
from granheat.packing import Packing, Wall
from granheat.trajectory import Frame, count_frames, transit_velocity, write_frames

log = logging.getLogger(__name__)

MAX_OVERLAP = 0.05  # largest overlap tolerated, in D_p [-]: beyond it the contacts blew up


def contacts_of(positions, radii, box, periodic):
    """Touching pairs (overlap > 0) of spheres: ids-free index pairs (i < j, sorted), overlaps
    [m] and the unit normals from the first to the second sphere.

    ``positions`` (N,3) [m], ``radii`` (N,) [m], ``box`` (2,3) [m], ``periodic`` (3,) bool.
    The pairs are those of :meth:`granheat.packing.Packing.neighbour_pairs` with a negative
    gap (minimum image on periodic axes).
    """
    packing = Packing(positions, radii, box[0], box[1], periodic)
    pairs, distances, gaps = packing.neighbour_pairs()
    touching = gaps < 0
    pairs = pairs[touching]
    normals = packing.displacement(pairs[:, 0], pairs[:, 1]) / distances[touching, None]
    return pairs, -gaps[touching], normals


class DemRun:
    """One run folder being simulated: ``DemRun(folder).run()`` goes on until it is done.

    Parameters
    ----------
    folder : str or path-like
        The run folder, holding its recipe.
    progress : bool, optional
        Show its progress (rank 0, :mod:`granheat.progress`).
    stop_after_frames : int, optional
        Stop the run by raising KeyboardInterrupt after that many frames of this session
        (used to test resume).
    """

    def __init__(self, folder, *, progress: bool = True, stop_after_frames: int | None = None):
        self.folder = Path(folder)
        self.recipe: Recipe = load_recipe(self.folder / RECIPE)
        self.plan = deck.plan(self.recipe)
        self.progress = progress
        self.stop_after_frames = stop_after_frames
        self.state: RunState = run_state(self.folder)
        self.buffer: list[Frame] = []
        self.session: Session | None = None
        self.rank = 0
        self._session_frames = 0
        self._molecules = False
        self._reload = False
        self._fixes_changed = False
        self._clock: tuple[float, int] | None = None  # (wall time, step) of the last count

    # ---- helpers -------------------------------------------------------------------------
    @property
    def dt(self) -> float:
        return self.plan.timestep

    @property
    def _period(self) -> tuple[float, float] | None:
        """Bottom and top [m] of the box of a flow-periodic channel once its bed is cut
        (``driving = "body-force"``), else None."""
        span = self.state.period
        return tuple(span) if span else None

    @property
    def _axial_stress(self) -> float:
        """The axial stress [Pa] a flow-periodic channel starts at: ``flow.axial_stress``
        (then held there), else the plan's Janssen estimate of the bed's stress (then
        servo-controlled until the walls carry the weight)."""
        return self.recipe.flow.axial_stress or self.plan.bed_pressure

    @property
    def _body_force(self) -> bool:
        return self.recipe.flow is not None and self.recipe.flow.driving == "body-force"

    @property
    def _flowing(self) -> bool:
        """A channel whose outlet is open (not yet stopped)."""
        return self.recipe.kind == "channel" and self.state.stopped_step is None

    def _steps(self, seconds: float) -> int:
        return max(1, int(round(seconds / self.dt)))

    def _advance(self, steps: int) -> None:
        if self._reload:
            self._restart_session()
        # a fix defined since the last setup (a new feed) needs one: without it LAMMPS does
        # not schedule the re-neighbouring at the feed's insertion steps, and the feed stalls
        pre = "yes" if self._fixes_changed else "no"
        self._fixes_changed = False
        self.session.command(f"run {deck.num(int(steps))} pre {pre} post no")
        self.state.step = self.session.step
        if self._period:  # the barostat moves the period's ends
            lo, hi = self.session.lmp.extract_box()[:2]
            self.state.period = [float(lo[2]), float(hi[2])]
        n = self.session.natoms
        expected = self.state.particles or self.plan.n_particles
        if n < 0.9 * expected:
            raise EngineError(f"step {self.state.step}: {n} particles left of "
                              f"{expected} (atoms lost through the box or the "
                              "outflow outran the feed)")

    def _gather(self):
        g = self.session.gather(("id", "type", "x", "v", "omega", "radius"))
        self._gather_check(g)
        return g

    def _gather_check(self, g) -> None:
        if not (np.all(np.isfinite(g["x"])) and np.all(np.isfinite(g["v"]))):
            raise EngineError(f"step {self.session.step}: non-finite positions or velocities "
                              "(the integration blew up; lower stiffness.rayleigh_fraction)")

    def _section_limits(self) -> tuple[float, float]:
        """Bottom and top [m] of the measurement section along the flow axis: 3 D_p above
        the outlet layer (the floor of a bed) and 3 D_p below the settled surface, clear of
        the conveyor, the feed and the free surface; the whole box of a flow-periodic
        channel."""
        if self._period:
            return self._period
        d = self.plan.diameter
        top = (self.state.surface or self.plan.bed_height) - 3 * d
        return self.plan.outlet_top + 3 * d, top

    def _section_record(self) -> dict | None:
        """The measurement section for the metadata (flow axis and limits [m]); None where it
        is shorter than 2 D_p (a shallow bed), so that an analysis uses every particle."""
        bottom, top = self._section_limits()
        if top - bottom < 2 * self.plan.diameter:
            return None
        return {"axis": 2, "limits": [bottom, top]}

    def _section(self, g):
        """Mask of particles in the measurement section and its height [m] (every
        particle of a flow-periodic channel, whose positions LAMMPS wraps only when it
        re-neighbours)."""
        z = g["x"][:, 2]
        bottom, top = self._section_limits()
        if self._period:
            return np.ones(len(z), bool), top - bottom
        return (z > bottom) & (z < top), max(top - bottom, self.plan.diameter)

    def _transit(self, start, end, steps: int) -> float:
        """Time-averaged section velocity [m/s] between the gathers ``start`` and ``end``,
        ``steps`` apart, positive downwards: the
        :func:`~granheat.trajectory.transit_velocity` of the particles in the
        measurement section at the start, a time average that the elastic ringing of the
        soft column does not bias (docs/dem.md, "Stationarity")."""
        mask, _ = self._section(start)
        span = self._period
        return -transit_velocity(start["id"][mask], start["x"][mask, 2], end["id"],
                                 end["x"][:, 2], steps * self.dt,
                                 length=span[1] - span[0] if span else None)

    def _section_stats(self, g):
        """Mean velocity along the flow (+ downwards) [m/s] and solid fraction [-] of the
        measurement section (volume of the centres inside over the section volume)."""
        mask, height = self._section(g)
        volume = 4.0 / 3.0 * math.pi * np.sum(g["radius"][mask] ** 3)
        phi = volume / (self.plan.cross_section * height)
        u = float(-np.mean(g["v"][mask, 2])) if mask.any() else float("nan")
        return u, float(phi)

    def _metadata(self) -> dict:
        r, pl = self.recipe, self.plan
        return {"recipe": recipe_to_data(r), "walls": [w._asdict() for w in deck.walls(r, pl)],
                "floor": None if self._period else Wall(2, 0.0, 1)._asdict(),
                "driving": r.flow.driving if r.flow else None,
                "flow_axis": 2, "wall_axis": 0, "gravity": [0.0, 0.0, -9.81],
                "engine": "LAMMPS", "lammps_version": self.session.version,
                "granheat_version": __version__,
                "seed": r.seed, "timestep": pl.timestep, "mpi_ranks": self.session.size,
                "youngs_modulus_used": pl.youngs_modulus,
                "wall_modulus_used": pl.wall_modulus,
                "typical_overlap": pl.typical_overlap,
                "contact_law": {"pair": pl.pair_law.lammps_args(),
                                "wall": pl.wall_law.lammps_args()},
                "target_velocity": r.flow.velocity if self._flowing else 0.0,
                "stopped_from_velocity": r.flow.velocity if r.flow and r.flow.stop else None,
                "solid_fraction_at_rest": self.state.solid_fraction,
                "bed_surface": self.state.surface,
                "measurement_section": self._section_record(),
                "sampling_tail": ({"first_frame": r.sampling.frames,
                                   "frames": r.sampling.tail_frames,
                                   "interval": r.sampling.tail_interval}
                                  if r.sampling.tail_frames else None),
                "contact_force": "elastic Hertz normal force 4/3 E* sqrt(R*) delta^1.5 "
                                 "from the overlap (no damping, no tangential part)"}

    def _frame(self, g, contacts: bool) -> Frame:
        bottom, top = self._period or (self.plan.box_bottom, self.plan.box_top)
        box = np.array([[0.0, 0.0, bottom], [self.plan.width, self.plan.depth, top]])
        periodic = np.array([False, self.recipe.geometry.spanwise == "periodic",
                             self._period is not None])
        extra = {}
        if contacts:
            pairs, overlap, normal = contacts_of(g["x"], g["radius"], box, periodic)
            r1, r2 = g["radius"][pairs[:, 0]], g["radius"][pairs[:, 1]]
            from granheat.dem.contact import effective_modulus, hertz_force

            estar = effective_modulus(self.plan.youngs_modulus,
                                      self.recipe.particles.poisson_ratio)
            force = hertz_force(overlap, r1 * r2 / (r1 + r2), estar)
            extra = {"contact_pairs": np.column_stack([g["id"][pairs[:, 0]],
                                                       g["id"][pairs[:, 1]]]).astype(np.int64),
                     "contact_overlap": overlap,
                     "contact_force": -force[:, None] * normal}
            if len(overlap) and overlap.max() > MAX_OVERLAP * self.plan.diameter:
                raise EngineError(f"step {self.session.step}: overlap {overlap.max():.3g} m "
                                  f"exceeds {MAX_OVERLAP} D_p; the contacts blew up")
        positions = g["x"]
        if self._period:  # LAMMPS wraps only when it re-neighbours: into the period here,
            positions = positions.copy()  # so that the whole bed is the section
            positions[:, 2] = bottom + np.mod(positions[:, 2] - bottom, top - bottom)
        return Frame(time=self.session.step * self.dt, step=self.session.step,
                     ids=g["id"].astype(np.int64), types=g["type"].astype(np.int32),
                     positions=positions, velocities=g["v"], radii=g["radius"], box=box,
                     periodic=periodic, angular_velocities=g["omega"], **extra)

    # ---- checkpoints ---------------------------------------------------------------------
    def _count_wall_time(self) -> None:
        """Add the wall time and steps since the last count to ``wall_seconds`` and
        ``wall_steps`` in the state, and keep their ratio as ``recent_steps_per_second``
        (what ``granheat dem status`` reports: the rate of this session's ranks and load)."""
        now, step = time.monotonic(), self.session.step
        if self._clock is not None and now > self._clock[0]:
            seconds, steps = now - self._clock[0], step - self._clock[1]
            self.state.wall_seconds += seconds
            self.state.wall_steps += steps
            self.state.recent_steps_per_second = steps / seconds
        self._clock = (now, step)

    def _checkpoint(self) -> None:
        step = self.session.step
        self._count_wall_time()
        name = restart_name(step)
        target = self.folder / name
        tmp = self.folder / f".{name}.tmp"
        old = self.state.restart
        committed = False
        try:
            self.session.command(f"write_restart {deck.safe_path(tmp)}")
            if self.rank == 0:
                os.replace(tmp, target)
                self.session.note(f"granheat: shell mv {tmp.name} {name}")
                frames_path = self.folder / FRAMES
                if self.buffer:
                    with atomic_path(frames_path) as tmp_frames:
                        if frames_path.exists():
                            shutil.copyfile(frames_path, tmp_frames)
                        write_frames(tmp_frames, self.buffer, self._metadata(),
                                     append=frames_path.exists())
                if self.session.size > 1:
                    self.state.load_imbalance = self._imbalance()
                dataclasses.replace(self.state, frames=self.state.frames + len(self.buffer),
                                    restart=name, step=step).write(self.folder / STATE)
                committed = True
                log.debug("%s: checkpoint at step %d, %d frames, %.0f steps/s", self.folder,
                          step, self.state.frames + len(self.buffer),
                          self.state.recent_steps_per_second or 0.0)
        finally:
            # a checkpoint that failed (a full disk) leaves neither its temporary nor its
            # restart file: state.json still names the previous one
            if self.rank == 0 and not committed:
                tmp.unlink(missing_ok=True)
                if name != old:
                    target.unlink(missing_ok=True)
        self.state.frames += len(self.buffer)
        self.state.restart = name
        if self.rank == 0:
            self.state.step = step
            if old and old != name:
                (self.folder / old).unlink(missing_ok=True)
        self.buffer = []
        self._reload = True

    def _imbalance(self) -> dict:
        """Particles on the busiest rank over the mean, at the last check of the deck's
        ``fix balance`` (``after`` its rebalancing) and ``before`` that rebalancing."""
        lmp = self.session.lmp
        return {"step": self.session.step, "after": float(lmp.extract_fix("balance", 0, 0)),
                "before": float(lmp.extract_fix("balance", 0, 1, 2))}

    def _restart_session(self) -> None:
        """Continue from the checkpoint just written, exactly as a resume would: a new LAMMPS
        instance reads the restart file and re-issues the interactions and the flow fixes
        (re-seeded from the step). An uninterrupted run therefore follows the same trajectory
        as one killed at any moment and resumed (1 rank; see docs/dem.md)."""
        self._close_session()
        self._open_session()
        self._molecules = False
        self._reload = False
        self._start()

    def _open_session(self) -> None:
        """A new LAMMPS instance that appends to the run's log and input deck. It starts
        with ``clear``, a no-op in a new instance that every MPI rank issues alike, so that
        the deck reads as one input script in which each ``clear`` marks where an instance
        began (rank 0 notes from which restart file, where the deck already held
        commands)."""
        deck_path = self.folder / DECK
        continued = deck_path.exists() and deck_path.stat().st_size > 0
        self.session = Session(deck=deck_path, cite=self.folder / f".{CITATIONS}.tmp")
        if continued:
            self.session.note(f"granheat: a new LAMMPS instance, from "
                              f"{self.state.restart or 'the start'}")
        elif self.state.forked_from:
            source = self.state.forked_from
            self.session.note(f"granheat: forked from {source['run']} at step "
                              f"{source['step']} (its in.lammps has the commands before)")
        self.session.command("clear")
        self.session.command(f"log {deck.safe_path(self.folder / LOG)} append")

    def _close_session(self, finalize_mpi: bool = False) -> None:
        """Close the LAMMPS instance; rank 0 moves the citations it wrote into place."""
        self.session.close(finalize_mpi)
        self.session = None
        cite = self.folder / f".{CITATIONS}.tmp"
        if self.rank == 0 and cite.exists():
            os.chmod(cite, file_mode())
            os.replace(cite, self.folder / CITATIONS)

    def _drop_after_checkpoint(self) -> None:
        """Drop what was written after the checkpoint named in state.json (rank 0): frames
        beyond its count, and the temporaries and restart files of a checkpoint that was
        interrupted before state.json named it."""
        if self.rank != 0:
            return
        patterns = (".checkpoint-*", f".{FRAMES}.*", f".{STATE}.*", "checkpoint-*.restart")
        for left in (p for pattern in patterns for p in self.folder.glob(pattern)):
            if left.is_file() and left.name != self.state.restart:
                left.unlink()
        path = self.folder / FRAMES
        if not path.exists():
            return
        keep = self.state.frames
        if count_frames(path) > keep:  # (on a copy, renamed: a kill here loses nothing)
            import h5py

            with atomic_path(path) as tmp:
                shutil.copyfile(path, tmp)
                with h5py.File(tmp, "a") as h5:
                    for name in sorted(h5["frames"])[keep:]:
                        del h5["frames"][name]

    # ---- phases --------------------------------------------------------------------------
    def _start(self) -> None:
        r, pl = self.recipe, self.plan
        s = self.session
        if self.state.restart:
            s.run(deck.restart_commands(self.folder / self.state.restart))
            s.run(deck.interaction_commands(r, pl, floor=self._period is None))
            if self._period and self.state.phase in ("transient", "sample"):
                s.run(deck.drive_commands(r, pl, self.state.drive_base)
                      + deck.barostat_commands(pl, self.state.stress_target))
            elif self.state.interval and self.state.phase in ("transient", "stop", "sample"):
                self._flow_on(self.state.interval)
            if self.state.stopped_step is not None:
                s.run(deck.stopped_commands())
        else:
            fill = self.folder / FILL
            if self.rank == 0:
                write_text(fill, deck.fill_data_text(r, pl))
            self._wait_for([fill])
            s.run(deck.box_commands(r, pl) + deck.interaction_commands(r, pl) +
                  deck.fill_commands(r, pl, fill))
        if s.size > 1:
            s.run(deck.balance_commands())
        s.command("run 0 post no")
        self._fixes_changed = False

    def _flow_on(self, interval: int, outlet: bool = True) -> None:
        """Start the conveyor outlet (unless ``outlet`` is False) and the feed."""
        files = []
        for k, size in enumerate(self.recipe.particles.size_classes, start=1):
            path = self.folder / f"grain-{k}.mol"
            if self.rank == 0:
                write_text(path, deck.molecule_text(k, size.diameter,
                                                    self.recipe.particles.density))
            files.append(path)
        if not self._molecules:
            self._wait_for(files)
            self.session.run(deck.molecule_commands(files))
            self._molecules = True
        seed = (self.recipe.seed + 7919 * (self.session.step // 1000 + 1)) % (2 ** 31 - 2) + 1
        if outlet:
            if self.state.conveyor_speed is None:
                self.state.conveyor_speed = self.recipe.flow.velocity
            speed = self.state.conveyor_speed
            self.session.run(deck.outlet_commands(self.recipe, self.plan, seed, speed))
        self.session.run(deck.feed_commands(self.recipe, self.plan, interval, seed + 1,
                                            self.state.surface))
        self.state.interval = interval
        self._fixes_changed = True

    @staticmethod
    def _wait_for(files) -> None:
        for _ in range(200):
            if all(Path(f).exists() for f in files):
                return
            time.sleep(0.05)
        raise EngineError(f"files not visible to every MPI rank: {files}")

    def _interval_for(self, phi: float) -> int:
        u = self.state.conveyor_speed
        if u is None:
            u = self.recipe.flow.velocity
        rate = phi * u * self.plan.cross_section / self.recipe.particles.mean_volume
        return deck.flow_interval(rate, self.dt)

    def _control(self, u: float, phi: float) -> None:
        """Adjust the conveyor speed to the measured bed velocity ``u`` [m/s] of the last
        window, and the feed to the new outflow; in a flow-periodic channel the drive's
        integral part (:func:`~granheat.dem.flow_control.drive_update`)."""
        if self._period:
            k, target_u = deck.servo_gain(self.recipe, self.plan), self.recipe.flow.velocity
            carried = flow_control.carried(self.state.drive_base, k, target_u, u)
            self.state.carried = carried
            base = flow_control.drive_update(self.state.drive_base, k, target_u, u)
            self.state.drive_base = base
            self.session.command(deck.drive_command(base))
            if self.recipe.flow.axial_stress is not None:  # held where the recipe says
                return
            target = flow_control.stress_update(self.state.stress_target, carried,
                                                moving=u > 0.5 * target_u)
            if target != self.state.stress_target:
                self.state.stress_target = target
                self.session.run(["unfix period", *deck.barostat_commands(self.plan, target)])
            return
        speed = flow_control.conveyor_update(self.state.conveyor_speed,
                                             self.recipe.flow.velocity, u)
        self.state.conveyor_speed = speed
        self.session.command(deck.conveyor_command(speed))
        interval = self._interval_for(phi)
        if abs(interval / self.state.interval - 1) > 0.01:
            self.session.run(deck.unfeed_commands())
            self._flow_on(interval, outlet=False)

    def _come_to_rest(self, bar, name: str) -> None:
        """Run until the mean kinetic energy per particle falls below ``settle_energy``
        m g D (at least two chunks of 5 ms), within ``max_settle_time``."""
        r, pl = self.recipe, self.plan
        chunk = self._steps(0.005)
        limit = self._steps(r.sampling.max_settle_time)
        scale = pl.particle_mass * 9.81 * pl.diameter
        task = bar.add(name, limit)
        start = self.session.step
        while True:
            self._advance(chunk)
            energy = self.session.lmp.extract_compute("kinetic", 0, 0) / self.session.natoms
            bar.update(task, self.session.step - start, f"E_k/(m g D) = {energy / scale:.2e}")
            if energy / scale < r.sampling.settle_energy and self.session.step - start > chunk:
                return
            if self.session.step - start >= limit:
                raise EngineError(f"the bed did not come to rest within "
                                  f"{r.sampling.max_settle_time} s (E_k/(m g D) = "
                                  f"{energy / scale:.2e}); raise sampling.max_settle_time")

    def _settle(self, bar) -> None:
        r, pl = self.recipe, self.plan
        self._come_to_rest(bar, "settling")
        g = self._gather()
        self.state.surface = float(np.percentile(g["x"][:, 2] + g["radius"], 99))
        _, phi = self._section_stats(g)
        self.state.solid_fraction = phi
        if r.kind == "channel":
            if self.state.surface < pl.outlet_top + 8 * pl.diameter:
                raise ConfigError("geometry.height_dp: the settled bed is too short for a "
                                  "measurement section between outlet and surface")
            if self._body_force:
                self._cut_periodic(g)
            else:
                self._flow_on(self._interval_for(phi))
            self.state.flow_start_step = self.session.step
            self.state.phase = "transient"
        else:
            self.state.phase = "sample"
        self._checkpoint()

    def _cut_periodic(self, g) -> None:
        """Make the settled bed (gathered ``g``) a flow-periodic channel: keep the
        measurement section, delete the particles that would overlap through the new seam
        by more than twice the typical overlap (:func:`~granheat.dem.deck.seam_overlaps`),
        start the servo-controlled body force from base = g (the weight alone) and hold
        the axial stress (:func:`~granheat.dem.deck.barostat_commands`)."""
        bottom, top = self._section_limits()
        inside = (g["x"][:, 2] > bottom) & (g["x"][:, 2] < top)
        xyz = g["x"][inside] - [0.0, 0.0, bottom]
        seam = deck.seam_overlaps(xyz, g["radius"][inside], top - bottom,
                                  2.0 * self.plan.typical_overlap)
        self.session.run(deck.periodic_commands(self.recipe, self.plan, bottom, top,
                                                g["id"][inside][seam]))
        self.state.period = [bottom, top]
        self.state.particles = int(self.session.natoms)
        self.state.drive_base = deck.contact.GRAVITY
        self.state.seam_deleted = int(len(seam))
        self.state.stress_target = self._axial_stress
        self.session.run(deck.drive_commands(self.recipe, self.plan, self.state.drive_base)
                         + deck.barostat_commands(self.plan, self.state.stress_target))
        self._fixes_changed = True

    def _transient(self, bar) -> None:
        r = self.recipe
        s = r.sampling
        block = self._steps(s.block_time)
        sub = max(1, block // 10)
        limit = self._steps(s.max_transient_time)
        task = bar.add("reaching steady flow", limit)
        while True:
            start = self._gather()
            first = self.session.step
            snapshots, fractions, moved = [], [], []
            for _ in range(max(1, block // sub)):
                self._advance(sub)
                end = self._gather()
                u, phi = self._section_stats(end)
                snapshots.append(u)
                fractions.append(phi)
                if self._period:  # sub-block by sub-block: a block's travel may exceed
                    moved.append(self._transit(start, end, sub))  # half the period
                    start = end
            u = (float(np.mean(moved)) if self._period
                 else self._transit(start, end, self.session.step - first))
            phi = float(np.mean(fractions))
            carried = math.nan if self.state.carried is None else self.state.carried
            self.state.blocks.append({"step": self.session.step, "velocity": u,
                                      "snapshot_velocity": float(np.mean(snapshots)),
                                      "solid_fraction": phi,
                                      **({"drive_base": self.state.drive_base,
                                          "carried": carried,
                                          "stress_target": self.state.stress_target,
                                          "period": self.state.period}
                                         if self._period else {})})
            elapsed = self.session.step - self.state.flow_start_step
            bar.update(task, elapsed, f"U = {u * 1e3:.2f} mm/s")
            recent = self.state.blocks[-s.window:]
            if (len(self.state.blocks) >= 2 * s.window and
                    flow_control.steady(recent, r.flow.velocity, s.tolerance,
                           s.packing_tolerance) and self._weight_carried(recent)):
                self.state.phase = "stop" if r.flow.stop else "sample"
                self.state.steady_step = self.session.step
                self._checkpoint()
                return
            self._control(u, phi)
            self._checkpoint()
            if elapsed >= limit:
                raise EngineError(f"the flow did not become steady within "
                                  f"{s.max_transient_time} s: last block velocities "
                                  f"{[round(b['velocity'] * 1e3, 2) for b in recent]} mm/s "
                                  f"vs target {r.flow.velocity * 1e3:.2f} mm/s")

    def _weight_carried(self, blocks) -> bool:
        """True unless the channel is flow-periodic without a set ``flow.axial_stress``
        and the acceleration the walls' friction carried over the ``blocks``
        (:func:`~granheat.dem.flow_control.carried`) is not yet steady at g by the
        velocity's test (:func:`~granheat.dem.flow_control.steady`: the window mean within
        ``sampling.tolerance`` of g, its halves not drifting apart): the axial stress servo
        (:func:`~granheat.dem.flow_control.stress_update`) has not converged."""
        if not self._period or self.recipe.flow.axial_stress is not None:
            return True
        return flow_control.steady([{"velocity": b["carried"]} for b in blocks],
                                   deck.contact.GRAVITY, self.recipe.sampling.tolerance, None)

    def _stop(self, bar) -> None:
        """A stopped channel (``flow.stop``): shut the outlet of the steady flow (once), let
        the bed come to rest, then sample it."""
        if self.state.stopped_step is None:
            if self._reload:  # continue from the steady checkpoint first, as a resume would
                self._restart_session()
            self.session.run(deck.stop_commands())
            self._fixes_changed = True  # the next run needs a setup without those fixes
            self.state.stopped_step = self.session.step
            self.state.interval = None
        self._come_to_rest(bar, "coming to rest")
        self.state.phase = "sample"
        self._checkpoint()

    def _sample(self, bar) -> None:
        """Write the recipe's frames every ``interval``, then its fine-frame tail every
        ``tail_interval`` (no contacts, the conveyor held at its speed: a tail block is too
        short to measure the bed velocity), checkpointing as often in simulated time."""
        s = self.recipe.sampling
        total = s.frames + s.tail_frames
        main, tail = self._steps(s.interval), self._steps(s.tail_interval)
        every = {False: s.checkpoint_frames,
                 True: s.checkpoint_frames * max(1, round(s.interval / s.tail_interval))}

        def steps_to(k: int) -> int:
            return min(k, s.frames) * main + max(0, k - s.frames) * tail

        task = bar.add("sampling frames", steps_to(total))
        bar.update(task, steps_to(self.state.frames), "")
        previous = self._gather()
        while self.state.frames + len(self.buffer) < total:
            in_tail = self.state.frames + len(self.buffer) >= s.frames
            steps = tail if in_tail else main
            self._advance(steps)
            g = self._gather()
            self.buffer.append(self._frame(g, contacts=s.contacts and not in_tail))
            u = self._transit(previous, g, steps)
            _, phi = self._section_stats(g)
            previous = g
            self.state.frame_velocity.append([self.session.step, u, phi])
            done = self.state.frames + len(self.buffer)
            bar.update(task, steps_to(done), f"U = {u * 1e3:.2f} mm/s, frame {done}/{total}")
            self._session_frames += 1
            recent = self.state.frame_velocity[-s.window:]
            if (self._flowing and not in_tail
                    and len(self.state.frame_velocity) % s.window == 0):
                self._control(float(np.mean([f[1] for f in recent])),
                              float(np.mean([f[2] for f in recent])))
            if len(self.buffer) >= every[in_tail] or done in (s.frames, total):
                self._checkpoint()
            if self.stop_after_frames and self._session_frames >= self.stop_after_frames:
                raise KeyboardInterrupt("stop_after_frames reached")
        self.state.phase = "done"
        if self.rank == 0:
            self.state.write(self.folder / STATE)

    def run(self, finalize_mpi: bool = False) -> "DemRun":
        """Simulate until the recipe's frames are written; resumes where state.json says.

        Parameters
        ----------
        finalize_mpi : bool, optional
            End MPI at the end (:meth:`~granheat.dem.engine.Session.close`): the entry point of
            an ``mpirun`` rank needs it, or rank 0 is killed while it writes the last checkpoint.

        Returns
        -------
        DemRun
            self.
        """
        if self.state.phase == "done":
            return self
        self._open_session()
        try:
            self.rank = self.session.rank
            self._drop_after_checkpoint()
            self._start()
            self._count_wall_time()
            with _Progress(self.progress and self.rank == 0, self.dt) as bar:
                if self.state.phase == "settle":
                    self._settle(bar)
                if self.state.phase == "transient":
                    self._transient(bar)
                if self.state.phase == "stop":
                    self._stop(bar)
                if self.state.phase == "sample":
                    self._sample(bar)
        finally:
            self._close_session(finalize_mpi)
        return self


class _Progress:
    """The run's progress over steps (:func:`granheat.progress.progress`) showing simulated
    time, steps/s and a status text."""

    def __init__(self, enabled: bool, dt: float):
        self.enabled = enabled
        self.dt = dt
        self.progress = None

    def __enter__(self):
        if self.enabled:
            from granheat.progress import progress

            self.progress = progress("t = {task.fields[simtime]} s", "{task.fields[rate]}",
                                     "{task.fields[status]}")
            self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        if self.progress is not None:
            self.progress.__exit__(*exc)
        return False

    def add(self, name: str, total: int):
        if self.progress is None:
            return None
        self._t0 = time.perf_counter()
        self._s0 = None
        return self.progress.add_task(name, total=total, simtime="0", rate="", status="")

    def update(self, task, completed: int, status: str) -> None:
        if self.progress is None or task is None:
            return
        if self._s0 is None:
            self._s0 = completed
            self._t0 = time.perf_counter()
        elapsed = time.perf_counter() - self._t0
        rate = (completed - self._s0) / elapsed if elapsed > 0 else 0.0
        self.progress.update(task, completed=completed, simtime=f"{completed * self.dt:.4f}",
                             rate=f"{rate:.0f} steps/s", status=status)


def prepare_run(recipe: Recipe, out) -> Path:
    """Create run folder ``out`` holding ``recipe`` (refuses a folder holding another run)."""
    import tomli_w

    out = Path(out)
    deck.safe_path(out)
    with folder_lock(out):
        if (out / STATE).exists() or (out / RECIPE).exists():
            raise ConfigError(f"{out}: already holds a run; use 'granheat dem resume {out}' "
                              "or choose a new folder")
        write_text(out / RECIPE, tomli_w.dumps(recipe_to_data(recipe)))
    return out


def mpirun_path() -> Path:
    """The MPI launcher: the mpich wheel's ``mpirun`` beside this Python (the one the
    ``lammps[mpi]`` wheel is built against), else the first ``mpirun`` on PATH. A system
    MPI found first on PATH may be another implementation (OpenMPI refuses to run as
    root, and cannot start mpich ranks)."""
    wheel = Path(sys.executable).parent / "mpirun"
    if wheel.exists():
        return wheel
    found = shutil.which("mpirun")
    if found is None:
        raise EngineError("mpirun not found (it comes with the mpich wheel of lammps[mpi])")
    return Path(found)


def _mpirun(folder: Path, np_ranks: int, progress: bool) -> None:
    """Run the ranks under mpirun. Their stderr (rank 0's progress lines) passes on to ours
    line by line; the last line of a failed run is its error, in the EngineError."""
    from granheat.progress import shown

    mpirun = str(mpirun_path())
    env = dict(os.environ, LD_LIBRARY_PATH=library_path())
    # (-W: runpy warns that granheat.dem imported granheat.dem.run before running it)
    cmd = [mpirun, "-np", str(int(np_ranks)), sys.executable, "-W",
           "ignore::RuntimeWarning:runpy", "-m", "granheat.dem.run", str(folder)] \
        + ([] if shown(progress) else ["--quiet"])
    log.debug("running %s", " ".join(cmd))
    tail = ""  # the last line, held back until the exit status says what it is
    with subprocess.Popen(cmd, env=env, stderr=subprocess.PIPE, text=True) as proc:
        for line in proc.stderr:
            if line.strip():
                if tail:
                    print(tail, file=sys.stderr, flush=True)
                tail = line.strip()
    if proc.returncode != 0:
        raise EngineError(f"the {np_ranks}-rank run failed: "
                          f"{tail or f'exit code {proc.returncode}'}")
    if tail:
        print(tail, file=sys.stderr)


def fork_stopped(source, out, sampling: dict | None = None) -> Path:
    """A stopped channel started from the last checkpoint of the steady flow in run folder
    ``source`` (phase ``sample`` or ``done``): the new run folder ``out`` holds the source's
    recipe with ``flow.stop = true``, a copy of that checkpoint and the source's state up to
    it, in phase ``stop``; :func:`~granheat.dem.resume_run` then shuts the outlet, lets the bed
    come to rest and samples it. This saves the settling and transient of a new channel (hours for
    the paper's), and the stopped bed has exactly the packing history of the flowing one.
    ``sampling`` may set how the stopped bed is sampled (the keys of
    :data:`~granheat.dem.recipe.FORK_SAMPLING`, SI values); everything else is the
    source's (:func:`~granheat.dem.recipe.stopped_channel`).
    """
    source = Path(source)
    recipe = load_recipe(source / RECIPE)
    state = run_state(source)
    if recipe.kind != "channel" or recipe.flow.stop:
        raise ConfigError(f"{source}: not a flowing channel run (a stopped channel is forked "
                          "from the flowing run it stops)")
    if state.phase not in ("sample", "done"):
        raise ConfigError(f"{source}: its flow is not steady yet (phase {state.phase!r}); "
                          "fork once it samples or is done")
    stopped = stopped_channel(recipe, sampling or {}, name=f"{source.name}-stopped")
    with folder_lock(out):
        folder = prepare_run(stopped, out)
        try:
            shutil.copyfile(source / state.restart, folder / state.restart)
        except FileNotFoundError:
            (folder / RECIPE).unlink()
            raise ConfigError(f"{source}: its checkpoint {state.restart} was replaced "
                              "while it was copied (the run is going on); try again") from None
        _write_fork_state(folder, source, state)
    return folder


def _write_fork_state(folder: Path, source: Path, state: RunState) -> None:
    """The state of a run forked at the checkpoint of ``state`` (``source``'s)."""
    dataclasses.replace(state, phase="stop", frames=0, frame_velocity=[], stopped_step=None,
                        forked_from={"run": str(source.resolve()), "step": state.step},
                        wall_seconds=0.0, wall_steps=0,
                        recent_steps_per_second=None).write(folder / STATE)


#: What LAMMPS's documentation asks every publication that uses it to cite.
LAMMPS_CITATION = ("A. P. Thompson et al., LAMMPS - a flexible simulation tool for "
                   "particle-based materials modeling at the atomic, meso, and continuum "
                   "scales, Comput. Phys. Commun. 271 (2022) 108171")


def citation_reminder(folder) -> str:
    """The citation reminder of the run in ``folder``: the LAMMPS paper, and the code
    contributions LAMMPS listed in its ``citations.lammps`` (BibTeX entries after its
    first line) where there are any."""
    path = Path(folder) / CITATIONS
    text = path.read_text() if path.is_file() else ""
    entries = text.count("@")
    listed = (f"; LAMMPS lists {entries} code contribution(s) this run used in {path}"
              if entries else f"; LAMMPS names no other contribution for the styles used "
                              f"({path})")
    return f"LAMMPS: please cite {LAMMPS_CITATION}{listed}"


def run_recipe(recipe, out, *, np: int = 1, progress: bool = True) -> Path:
    """Run a recipe in a new folder.

    Parameters
    ----------
    recipe : Recipe or str or path-like
        A :class:`Recipe` or the path of a recipe TOML file.
    out : str or path-like
        The new run folder.
    np : int, optional
        MPI ranks; more than 1 runs the same recipe under ``mpirun -np np``.
    progress : bool, optional
        Show its progress.

    Returns
    -------
    pathlib.Path
        The run folder.
    """
    if not isinstance(recipe, Recipe):
        recipe = load_recipe(recipe)
    with folder_lock(out):
        folder = prepare_run(recipe, out)
        return resume_run(folder, np=np, progress=progress)


def resume_run(out, *, np: int = 1, progress: bool = True) -> Path:
    """Continue the run in folder ``out`` from its last checkpoint.

    Parameters
    ----------
    out : str or path-like
        The run folder.
    np : int, optional
        MPI ranks; more than 1 runs under ``mpirun -np np``.
    progress : bool, optional
        Show its progress.

    Returns
    -------
    pathlib.Path
        The run folder.

    Raises
    ------
    ConfigError
        If ``out`` is not a granheat DEM run folder or ``np`` is below 1.
    """
    folder = Path(out)
    if not (folder / RECIPE).exists():
        raise ConfigError(f"{folder}: not a granheat DEM run folder (no {RECIPE})")
    if np < 1:
        raise ConfigError(f"--np: expected at least 1 rank, got {np}")
    with folder_lock(folder):
        if np == 1:
            DemRun(folder, progress=progress).run()
        else:
            _mpirun(folder, np, progress)
    return folder


def _main(argv) -> None:
    """Entry point of one MPI rank: ``python -m granheat.dem.run RUN [--quiet]``."""
    from granheat.errors import GranheatError

    try:
        DemRun(argv[0], progress="--quiet" not in argv).run(finalize_mpi=True)
    except GranheatError as exc:
        print(f"granheat: error: {exc}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    _main(sys.argv[1:])
