"""Recipes rendered to LAMMPS command strings: pure functions, numbers only.

:func:`plan` derives every number of a run (SI) from a :class:`~granheat.dem.recipe.Recipe`:
the scaled moduli, the contact laws (:mod:`granheat.dem.contact`), the time step, the box and
the lattice the particles start on. The ``*_commands`` functions turn a plan into lists of
LAMMPS commands. Every value is formatted from a float or an int (:func:`num`), and the only
paths are files granheat names itself (checked by :func:`safe_path`), so no recipe text can
reach LAMMPS.
"""

import functools
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granheat.dem import contact
from granheat.dem.recipe import Recipe
from granheat.errors import ConfigError
from granheat.packing import Wall

PACKING_GUESS = 0.6  # solid fraction of a poured frictional bed [-], for sizing only
LATTICE_SPACING = 1.1  # fill-lattice spacing in largest diameters [-]
JANSSEN_K = 0.4  # lateral stress ratio for the typical-overlap estimate [-]


def num(value) -> str:
    """A finite int or float as LAMMPS text; anything else is refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ConfigError(f"internal: refusing to pass {value!r} to LAMMPS (not a number)")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if not math.isfinite(value):
        raise ConfigError(f"refusing to pass the non-finite number {value!r} to LAMMPS")
    return f"{float(value):.12g}"


_SAFE_PATH = re.compile(r"^[A-Za-z0-9_./+=,:@%-]+$")


def safe_path(path) -> str:
    """An absolute path as LAMMPS text; paths with spaces or shell/LAMMPS syntax are refused."""
    text = str(Path(path).resolve())
    if not _SAFE_PATH.match(text):
        raise ConfigError(f"{text}: a run folder path may contain only letters, digits and "
                          "_ . / + = , : @ % - (LAMMPS reads paths as words)")
    return text


@dataclass(frozen=True)
class Plan:
    """Every derived number of a run, SI."""

    diameter: float  # mean diameter D_p [m]
    max_diameter: float  # [m]
    width: float  # wall-to-wall distance along x [m]
    depth: float  # spanwise size along y [m]
    bed_height: float  # target settled bed height [m]
    box_top: float  # [m]
    youngs_modulus: float  # scaled particle E [Pa]
    wall_modulus: float  # scaled wall E [Pa]
    pair_law: contact.ContactLaw
    wall_law: contact.ContactLaw
    typical_overlap: float  # [m]
    rayleigh_time: float  # [s]
    hertz_time: float  # [s]
    timestep: float  # [s]
    lattice: float  # spacing of the fill lattice [m]
    n_particles: int  # particles created
    outlet_top: float  # top of the removal layer [m]
    particle_mass: float  # mass of a particle of the mean volume [kg]
    bed_pressure: float  # Janssen estimate of the stress in the bed [Pa]

    @property
    def cross_section(self) -> float:
        return self.width * self.depth

    @property
    def box_bottom(self) -> float:
        """Bottom of the box [m], below the floor: room for the outlet conveyor to empty."""
        return -3.0 * self.diameter


@functools.lru_cache(maxsize=64)
def plan(recipe: Recipe) -> Plan:
    """Derive the numbers of a run from ``recipe`` (pure, so cached: the random fill of the
    paper's channel takes about 1.4 s, and estimates and status call this repeatedly)."""
    p, g, s = recipe.particles, recipe.geometry, recipe.stiffness
    d, dmax = p.diameter, p.max_diameter
    width, depth, height = g.width_dp * d, g.depth_dp * d, g.height_dp * d
    e_p = s.modulus_factor * p.youngs_modulus
    e_w = s.modulus_factor * recipe.wall.youngs_modulus
    estar = float(contact.effective_modulus(e_p, p.poisson_ratio))
    r_eff = d / 4.0
    if g.spanwise == "periodic":
        hydraulic = 2.0 * width
    else:
        hydraulic = 2.0 * width * depth / (width + depth)
    rho_bed = PACKING_GUESS * p.density
    mu_w = max(recipe.wall.friction, 0.05)
    x = 4.0 * mu_w * JANSSEN_K * height / hydraulic
    pressure = contact.janssen_pressure(rho_bed, hydraulic, mu_w, JANSSEN_K) * -math.expm1(-x)
    overlap = float(contact.typical_overlap(pressure, d, r_eff, estar))
    pair_law = contact.contact_law(e_p, p.poisson_ratio, p.restitution, p.friction,
                                   p.rolling_friction, overlap, r_eff, twisting=p.twisting)
    estar_w = float(contact.effective_modulus(e_p, p.poisson_ratio, e_w,
                                              recipe.wall.poisson_ratio))
    overlap_w = float(contact.typical_overlap(pressure, d, d / 2, estar_w))
    wall_law = contact.contact_law(e_p, p.poisson_ratio, recipe.wall.restitution,
                                   recipe.wall.friction, recipe.wall.rolling_friction,
                                   overlap_w, d / 2, e_w, recipe.wall.poisson_ratio,
                                   twisting=recipe.wall.twisting)
    rmin = min(c.diameter for c in p.size_classes) / 2
    t_r = float(contact.rayleigh_time(rmin, p.density, e_p, p.poisson_ratio))
    m_min = p.density * math.pi / 6 * (2 * rmin) ** 3
    t_c = float(contact.hertz_contact_time(m_min / 2, rmin / 2, estar, s.impact_speed))
    dt = min(s.rayleigh_fraction * t_r, t_c / s.hertz_steps)
    a = LATTICE_SPACING * dmax
    n_target = PACKING_GUESS * width * depth * height / p.mean_volume
    fill = fill_positions(recipe, width, depth, a, n_target)
    fill_top = float(fill[:, 2].max()) + a
    outlet_top = recipe.flow.outlet_dp * d if recipe.flow else 0.0
    feed_top = height / PACKING_GUESS * 0.7 + (recipe.flow.feed_dp + 3) * d if recipe.flow \
        else 0.0
    box_top = max(fill_top, feed_top) + 2.0 * d
    return Plan(diameter=d, max_diameter=dmax, width=width, depth=depth, bed_height=height,
                box_top=box_top, youngs_modulus=e_p, wall_modulus=e_w, pair_law=pair_law,
                wall_law=wall_law, typical_overlap=overlap, rayleigh_time=t_r, hertz_time=t_c,
                timestep=dt, lattice=a, n_particles=len(fill),
                outlet_top=outlet_top,
                particle_mass=p.density * p.mean_volume, bed_pressure=pressure)


def walls(recipe: Recipe, pl: Plan) -> tuple[Wall, ...]:
    """The plane side walls (normals into the material)."""
    out = (Wall(0, 0.0, 1), Wall(0, pl.width, -1))
    if recipe.geometry.spanwise == "walls":
        out += (Wall(1, 0.0, 1), Wall(1, pl.depth, -1))
    return out


def box_commands(recipe: Recipe, pl: Plan) -> list[str]:
    """Units, atom style, box and neighbour settings (a new run).

    ``newton on``: with ``newton off`` LAMMPS (2025-07-22) does not restore the rolling and
    twisting contact histories exactly from a restart file (a resumed run drifts from the
    uninterrupted one by 1e-6 m in 300 steps); with ``newton on`` it does, to the last bit
    (docs/dem.md, "Checkpoints, resume, MPI"). The setting is stored in the restart file.
    """
    ntypes = len(recipe.particles.size_classes)
    y = "p" if recipe.geometry.spanwise == "periodic" else "f"
    return ["units si", "atom_style sphere", "atom_modify map yes", f"boundary f {y} f",
            "newton on", "comm_modify vel yes",
            f"region box block 0 {num(pl.width)} 0 {num(pl.depth)} {num(pl.box_bottom)} "
            f"{num(pl.box_top)} "
            "units box",
            f"create_box {num(ntypes)} box"]


def interaction_commands(recipe: Recipe, pl: Plan, floor: bool = True) -> list[str]:
    """Contacts, walls, gravity, integrator and time step (new run and restart alike);
    ``floor`` False after a restart of a flow-periodic channel (no wall across a periodic
    axis)."""
    law_w = pl.wall_law.lammps_args()
    cmds = [f"neighbor {num(0.5 * pl.diameter)} bin", "neigh_modify delay 0",
            "pair_style granular", f"pair_coeff * * {pl.pair_law.lammps_args()}",
            f"fix side all wall/gran granular {law_w} xplane 0 {num(pl.width)}",
            f"fix gravity all gravity {num(contact.GRAVITY)} vector 0 0 -1",
            "fix integrate all nve/sphere", f"timestep {num(pl.timestep)}",
            "compute kinetic all ke", "compute rotational all erotate/sphere",
            "thermo_style custom step atoms c_kinetic", "thermo 0"]
    if floor:
        cmds.insert(5, f"fix floor all wall/gran granular {law_w} zplane 0 NULL")
    if recipe.kind == "channel":
        # evaporate/deposit change the atom count; run.DemRun checks the count itself
        cmds.append("thermo_modify lost ignore")
    if recipe.geometry.spanwise == "walls":
        cmds.insert(5, f"fix span all wall/gran granular {law_w} yplane 0 {num(pl.depth)}")
    return cmds


#: random fill: the solid fraction of the loose fill, counted with the largest diameter [-];
#: random sequential addition jams near 0.38, so 0.3 takes few rejected draws, and the fill
#: stands about as tall as the lattice's (0.39)
FILL_FRACTION = 0.3


def _axis_sites(length: float, periodic: bool, spacing: float, margin: float) -> np.ndarray:
    """Sites [m] of one row of the fill lattice along an axis of ``length`` [m]: on a
    periodic axis ``floor(length / spacing)`` sites from 0, so that the gap across the
    boundary is at least one spacing; between walls the sites from ``margin`` to at most
    ``length - margin`` [m]."""
    if periodic:
        return spacing * np.arange(int(math.floor(length / spacing)))
    return margin + spacing * np.arange(
        max(0, int(math.floor((length - 2.0 * margin) / spacing)) + 1))


def _lattice_fill(recipe: Recipe, width: float, depth: float, spacing: float,
                  n_target: float) -> np.ndarray:
    """Simple cubic layers ``spacing`` [m] apart from z = ``spacing``, as many as it takes
    to hold ``n_target`` particles -> (N, 3) [m]."""
    dmax = recipe.particles.max_diameter
    margin = 0.55 * dmax
    xs = _axis_sites(width, False, spacing, margin)
    ys = _axis_sites(depth, recipe.geometry.spanwise == "periodic", spacing, margin)
    if len(xs) == 0 or len(ys) == 0:
        raise ConfigError("geometry: the channel is too narrow for one particle per layer")
    layer = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    n_layers = int(math.ceil(n_target / len(layer)))
    z = np.repeat(spacing * np.arange(1, n_layers + 1), len(layer))
    return np.column_stack([np.tile(layer, (n_layers, 1)), z])


def _random_fill(recipe: Recipe, width: float, depth: float, spacing: float,
                 n_target: float) -> np.ndarray:
    """``ceil(n_target)`` centres (N, 3) [m] by random sequential addition: uniform draws in
    a box above z = ``spacing`` [m] tall enough for a solid fraction :data:`FILL_FRACTION`,
    each kept if it is at least the largest diameter from every centre kept before
    (across the periodic y boundary too) and clear of the walls. Draws come in batches of
    at least N/2 (seeded by the recipe); within a batch the later of two clashing draws is
    dropped, and the first N kept are the fill."""
    from scipy.spatial import cKDTree

    dmax = recipe.particles.max_diameter
    periodic = recipe.geometry.spanwise == "periodic"
    margin = 0.55 * dmax
    lo = np.array([margin, 0.0 if periodic else margin, spacing])
    hi = np.array([width - margin, depth if periodic else depth - margin, 0.0])
    if np.any(hi[:2] <= lo[:2]):
        raise ConfigError("geometry: the channel is too narrow for one particle")
    n = int(math.ceil(n_target))
    area = (hi[0] - lo[0]) * (hi[1] - lo[1])
    hi[2] = spacing + n * math.pi / 6 * dmax ** 3 / (FILL_FRACTION * area)
    rng = np.random.default_rng([recipe.seed, 1])
    shifts = [0.0, depth, -depth] if periodic else [0.0]

    def images(xyz):
        return np.concatenate([xyz + [0.0, dy, 0.0] for dy in shifts])

    kept = np.empty((0, 3))
    while len(kept) < n:
        draw = rng.uniform(lo, hi, (max(2 * (n - len(kept)), n // 2) + 16, 3))
        if len(kept):
            clear = np.isinf(cKDTree(images(kept)).query(draw, distance_upper_bound=dmax)[0])
            draw = draw[clear]
        pairs = cKDTree(images(draw)).query_pairs(dmax, output_type="ndarray") % len(draw)
        clash = np.zeros(len(draw), bool)
        clash[np.max(pairs[pairs[:, 0] != pairs[:, 1]], axis=1)] = True
        kept = np.concatenate([kept, draw[~clash]])
    kept = kept[:n]
    return kept[np.argsort(kept[:, 2], kind="stable")]


def fill_positions(recipe: Recipe, width: float, depth: float, spacing: float,
                   n_target: float) -> np.ndarray:
    """Centres (N, 3) [m] of the particles before they are poured: with ``fill =
    "lattice"`` simple cubic layers ``spacing`` [m] apart (``_lattice_fill``), with
    ``"random"`` a random loose fill (``_random_fill``), which leaves the settled bed
    no period to remember (tests/test_dem_fill.py). Every pair is at least the largest
    diameter apart and every sphere clear of the walls and the floor."""
    fill = _random_fill if recipe.fill == "random" else _lattice_fill
    return fill(recipe, width, depth, spacing, n_target)


def fill_data_text(recipe: Recipe, pl: Plan) -> str:
    """The fill (:func:`fill_positions`) as a LAMMPS data file (atom style sphere: id, type,
    diameter [m], density [kg/m3], x, y, z [m]) with the box of :func:`box_commands`; each
    particle's size class drawn by its number fraction (seeded). Numbers only."""
    p = recipe.particles
    n_target = PACKING_GUESS * pl.width * pl.depth * pl.bed_height / p.mean_volume
    xyz = fill_positions(recipe, pl.width, pl.depth, pl.lattice, n_target)
    rng = np.random.default_rng([recipe.seed, 3])
    fractions = np.array([c.fraction for c in p.size_classes])
    types = rng.choice(len(fractions), size=len(xyz), p=fractions / fractions.sum())
    diameters = np.array([c.diameter for c in p.size_classes])[types]
    lines = ["granheat fill", "", f"{num(len(xyz))} atoms",
             f"{num(len(p.size_classes))} atom types", "",
             f"0 {num(pl.width)} xlo xhi", f"0 {num(pl.depth)} ylo yhi",
             f"{num(pl.box_bottom)} {num(pl.box_top)} zlo zhi", "", "Atoms # sphere", ""]
    lines += [f"{k + 1} {t + 1} {num(float(dk))} {num(p.density)} {num(float(x))} "
              f"{num(float(y))} {num(float(z))}"
              for k, (t, dk, (x, y, z)) in enumerate(zip(types, diameters, xyz, strict=True))]
    return "\n".join(lines) + "\n"


def fill_commands(recipe: Recipe, pl: Plan, data_file) -> list[str]:
    """Read the fill written by :func:`fill_data_text` to ``data_file`` (a path granheat
    names) into the box, and give the particles small random speeds across the channel."""
    seed = recipe.seed
    speed = 0.05 * math.sqrt(contact.GRAVITY * pl.diameter)
    return [f"read_data {safe_path(data_file)} add append",
            f"variable vx atom {num(speed)}*normal(0,1,{num(seed)})",
            f"variable vy atom {num(speed)}*normal(0,1,{num(seed + 101)})",
            "velocity all set v_vx v_vy 0", "variable vx delete", "variable vy delete"]


def molecule_text(size_class_index: int, diameter: float, density: float) -> str:
    """A one-atom LAMMPS molecule template of the given type, diameter [m], density [kg/m3]."""
    mass = density * math.pi / 6 * diameter ** 3
    return (f"# granheat grain template\n\n1 atoms\n\nCoords\n\n1 0 0 0\n\nTypes\n\n"
            f"1 {num(size_class_index)}\n\nDiameters\n\n1 {num(diameter)}\n\n"
            f"Masses\n\n1 {num(mass)}\n")


def flow_interval(rate: float, timestep: float) -> int:
    """Steps between single insertions for ``FEED_EXCESS`` times ``rate`` particles per second
    [1/s] at ``timestep`` [s]; the feed must need less than one particle every two steps."""
    per_step = FEED_EXCESS * rate * timestep
    if not per_step < 0.5:
        raise ConfigError(f"flow.velocity: {rate:.4g} particles/s is more than one removal "
                          "every two steps; lower the velocity or the time step")
    return max(2, int(round(1.0 / per_step)))


def molecule_commands(molecule_files) -> list[str]:
    """Define the grain templates (one file per size class) that the feed inserts."""
    return [f"molecule grains {' '.join(safe_path(f) for f in molecule_files)}"]


FEED_EXCESS = 1.15  # feed rate over the estimated outflow [-]; the near test caps the level
CONVEYOR_STEPS = 2  # relaxation time of the outlet conveyor in time steps [-]


def outlet_commands(recipe: Recipe, pl: Plan, seed: int, speed: float) -> list[str]:
    """The velocity-controlled outlet: a conveyor layer that moves the bed out.

    The floor is removed; in the layer ``z < outlet_top`` every particle is relaxed towards
    the velocity (0, 0, -``speed``) [m/s] with time constant ``CONVEYOR_STEPS`` dt by a drag
    force that also carries its weight (``fix addforce`` with atom-style variables, applied
    to a dynamic group of the layer so that LAMMPS evaluates the variables only there: the
    same forces as on group ``all``, 10-12 % less run time for the paper's channel, see
    docs/performance.md); particles that leave the layer through ``z < -D_p`` are deleted
    (``fix evaporate``). The
    column above rests on the conveyor as a bed rests on a slide gate or a screw feeder; the
    conveyor speed is set by :func:`conveyor_command`, stepped by
    :func:`~granheat.dem.flow_control.conveyor_update` so that the bed above moves at U.
    """
    tau = CONVEYOR_STEPS * pl.timestep
    g = contact.GRAVITY
    return ["unfix floor", conveyor_command(speed),
            f"region outlet block INF INF INF INF INF {num(pl.outlet_top)} units box",
            f"region sink block INF INF INF INF INF {num(-pl.diameter)} units box",
            f"variable conveyor_x atom -mass*vx/{num(tau)}",
            f"variable conveyor_y atom -mass*vy/{num(tau)}",
            f"variable conveyor_z atom mass*{num(g)}-mass*(vz+v_conveyor_speed)/{num(tau)}",
            "group conveyor dynamic all region outlet every 1",
            "fix conveyor conveyor addforce v_conveyor_x v_conveyor_y v_conveyor_z "
            "region outlet",
            f"fix outflow all evaporate 10 100000 sink {num(seed)}"]


def conveyor_command(speed: float) -> str:
    """Set the conveyor speed [m/s] (an equal-style variable the drag force reads)."""
    return f"variable conveyor_speed equal {num(float(speed))}"


def feed_commands(recipe: Recipe, pl: Plan, interval: int, seed: int,
                  surface: float) -> list[str]:
    """Re-insertion of particles in the feed layer, one every ``interval`` steps.

    The feed layer starts 2 D_p above the settled ``surface`` [m]; a particle is put at a
    random free place (``fix deposit`` with a ``near`` test, 200 attempts) moving down at U.
    The interval gives ``FEED_EXCESS`` times the outflow, so the surface rises to the feed
    layer, where the near test refuses particles that do not fit: the level regulates itself.
    """
    u = recipe.flow.velocity
    feed_bottom = surface + 2.0 * pl.diameter
    feed_top = feed_bottom + recipe.flow.feed_dp * pl.diameter
    if feed_top + pl.max_diameter > pl.box_top:
        raise ConfigError(f"flow.feed_dp: the feed layer (top {feed_top:.4g} m) does not fit "
                          f"below the top of the box ({pl.box_top:.4g} m)")
    fractions = " ".join(num(c.fraction) for c in recipe.particles.size_classes)
    margin = 0.55 * pl.max_diameter
    y_lo, y_hi = (0.0, pl.depth) if recipe.geometry.spanwise == "periodic" else (
        margin, pl.depth - margin)
    return [f"region feed block {num(margin)} {num(pl.width - margin)} {num(y_lo)} "
            f"{num(y_hi)} {num(feed_bottom)} {num(feed_top)} units box",
            f"fix inflow all deposit 1000000000 0 {num(interval)} {num(seed)} region feed "
            f"near {num(pl.max_diameter)} attempt 200 mol grains molfrac {fractions} "
            f"vz {num(-u)} {num(-u)} units box"]


def unfeed_commands() -> list[str]:
    return ["unfix inflow", "region feed delete"]


def stop_commands() -> list[str]:
    """Shut the outlet of a flowing channel (``flow.stop``): the conveyor and the outflow
    are removed, the feed stops, and the particles then in the conveyor layer (group
    ``frozen``) are brought to rest and held there (``fix freeze`` zeroes their forces and
    torques), a rough floor like a closed slide gate with particles lodged in it. Group
    membership is stored in restart files; :func:`stopped_commands` re-issues the rest."""
    return ["unfix conveyor", "unfix outflow", *unfeed_commands(),
            "group frozen region outlet", "velocity frozen set 0 0 0",
            "set group frozen omega 0 0 0", "fix freeze frozen freeze"]


def stopped_commands() -> list[str]:
    """After a restart of a stopped channel (following :func:`interaction_commands`): no
    floor plane (particles lie below it) and the frozen layer held again."""
    return ["unfix floor", "fix freeze frozen freeze"]


#: time constant of the body-force servo in passage times D_p/U [-]: it holds the bed's
#: mean velocity (one degree of freedom) as firmly as the conveyor holds its layer, so
#: that the frictional plug cannot stick and slip (with 0.1 D_p/U a 6 x 5 D_p channel
#: jammed and broke free in turn, its block velocities 0-60 mm/s around 20 mm/s); K dt is
#: about 0.1 at the studies' stiffness, well inside the integrator's stability
SERVO_TIME = 1e-3
BAROSTAT_STEPS = 200  # damping time of the period's barostat in time steps [-]


def seam_overlaps(positions, radii, period: float, allowed: float) -> np.ndarray:
    """Indices of particles to delete so that no pair overlaps by more than ``allowed``
    [m] across the seam of a slice made periodic along z with ``period`` [m] (positions
    (N, 3) [m] inside the slice, z from its bottom; ``radii`` [m]). Only pairs that touch
    through the seam are considered (those inside the slice keep their contacts); of each
    such pair the upper particle goes, pairs taken deepest first, so that no particle is
    deleted for a pair whose partner is already gone."""
    from scipy.spatial import cKDTree

    x = np.asarray(positions, float)
    r = np.asarray(radii, float)
    reach = 2.0 * float(r.max())
    low = np.flatnonzero(x[:, 2] < reach)
    high = np.flatnonzero(x[:, 2] > period - reach)
    if len(low) == 0 or len(high) == 0:
        return np.empty(0, np.int64)
    shifted = x[high] - [0.0, 0.0, period]
    pairs = cKDTree(x[low]).query_ball_point(shifted, reach)
    found = []
    for k, near in enumerate(pairs):
        for j in near:
            a, b = high[k], low[j]
            depth = r[a] + r[b] - float(np.linalg.norm(shifted[k] - x[b]))
            if depth > allowed:
                found.append((depth, a, b))
    gone: set[int] = set()
    for _, a, b in sorted(found, reverse=True):
        if a not in gone and b not in gone:
            gone.add(int(a))
    return np.array(sorted(gone), np.int64)


def periodic_commands(recipe: Recipe, pl: Plan, bottom: float, top: float,
                      seam_ids) -> list[str]:
    """Make the settled bed of a ``driving = "body-force"`` channel flow-periodic: remove
    the floor, delete the particles outside ``bottom`` < z < ``top`` [m] and those with
    ids ``seam_ids`` (:func:`seam_overlaps`), and make the box that slice, periodic along
    z (ids are kept, so that trajectories stay matched)."""
    y = "p" if recipe.geometry.spanwise == "periodic" else "f"
    cmds = ["unfix floor",
            f"region outside block INF INF INF INF {num(bottom)} {num(top)} side out "
            "units box",
            "delete_atoms region outside compress no", "region outside delete"]
    ids = [num(int(i)) for i in seam_ids]
    if ids:
        cmds += [f"group seam id {' '.join(ids)}", "delete_atoms group seam compress no",
                 "group seam delete"]
    return cmds + [f"change_box all z final {num(bottom)} {num(top)} boundary f {y} p "
                   "units box"]


def servo_gain(recipe: Recipe, pl: Plan) -> float:
    """Proportional gain K [1/s] of the body-force servo: 1 / (SERVO_TIME D_p / U)."""
    return recipe.flow.velocity / (SERVO_TIME * pl.diameter)


def drive_commands(recipe: Recipe, pl: Plan, base: float) -> list[str]:
    """The body force of a flow-periodic channel, servo-controlled to U.

    Per unit mass the downward acceleration is g_eff = ``base`` - K (v_down - U), where
    v_down = -vcm(all, z) is the bed's mean downward velocity [m/s] at the step and K
    :func:`servo_gain`; ``fix addforce`` adds m (g - g_eff) upwards to the weight m g that
    ``fix gravity`` applies, so the bed feels g_eff. ``base`` [m/s2] is the integral part,
    set by :func:`~granheat.dem.flow_control.drive_update` from each control window: in
    steady flow the walls' friction carries m g_eff.
    """
    k, u, g = servo_gain(recipe, pl), recipe.flow.velocity, contact.GRAVITY
    return [drive_command(base),
            f"variable drive_a equal {num(g)}-v_drive_base+{num(k)}*(-vcm(all,z)-{num(u)})",
            "variable drive_z atom mass*v_drive_a",
            "fix drive all addforce 0.0 0.0 v_drive_z"]


def drive_command(base: float) -> str:
    """Set the integral part of the drive [m/s2] (an equal-style variable)."""
    return f"variable drive_base equal {num(float(base))}"


def barostat_commands(pl: Plan, target: float) -> list[str]:
    """Hold the axial stress sigma_zz of a flow-periodic channel at ``target`` [Pa]: a
    Berendsen barostat on the periodic z (``fix press/berendsen``, the particles dilated
    with the box every step; its pressure is the virial of the contacts plus the kinetic
    part, the walls and the body forces excluded). Damping time BAROSTAT_STEPS time steps;
    the bulk modulus is the Hertz bed's, dp/d(strain) = (3/2) p / (delta / D_p), at the
    plan's bed pressure and typical overlap delta."""
    modulus = 1.5 * pl.bed_pressure / (pl.typical_overlap / pl.diameter)
    return ["fix period all press/berendsen z "
            f"{num(float(target))} {num(float(target))} {num(BAROSTAT_STEPS * pl.timestep)} "
            f"modulus {num(modulus)} dilate all"]


def balance_commands() -> list[str]:
    """Dynamic load balancing for runs on more than one MPI rank.

    LAMMPS cuts the box into equal sub-domains, but a settled channel fills only the lower
    70 % of its box (room is left for the fill lattice and the feed), so on 2 ranks one held
    74 % of the paper channel's particles and the run went at the pace of that rank. Every
    1000 steps the cuts are shifted to even out the particle counts once the busiest rank
    has 5 % more than the mean (``fix balance ... shift``); on the paper channel this made
    2 ranks 1.44 times faster (docs/performance.md). The physics is unchanged.
    """
    return ["fix balance all balance 1000 1.05 shift xyz 10 1.05"]


def restart_commands(path) -> list[str]:
    """Read a checkpoint written by ``write_restart`` (then issue interaction_commands)."""
    return [f"read_restart {safe_path(path)}", "comm_modify vel yes"]
