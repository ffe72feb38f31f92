"""DEM recipes: validated, frozen descriptions of a stationary bed or a channel flow.

A recipe is read from TOML through :class:`granheat.tomlconfig.Table`, so every value is a
checked number (with optional units) or one of a fixed set of words; nothing a user writes
reaches LAMMPS as text. Defaults are Table I of the paper for the chosen particles
(``hsp-40-70`` or ``cp-40-100``) with the stiffness scaling of :class:`Stiffness`.

Layout (SI, z up): the wall-normal axis is x (walls at x = 0 and x = W), the spanwise axis y
(periodic or walled), the flow axis z (gravity along -z, a floor at z = 0).
"""

import math
from dataclasses import asdict, dataclass

from granheat import bounds
from granheat.dem.contact import TWISTING
from granheat.errors import ConfigError
from granheat.materials import MATERIAL_NAME, material
from granheat.tomlconfig import Table, load_toml

KINDS = ("bed", "channel")
SPANWISE = ("periodic", "walls")
#: How the particles are placed before they are poured (:func:`granheat.dem.deck.fill_commands`):
#: ``"random"`` (each layer of the fill lattice shifted at random across the channel, every
#: particle jittered: the settled bed keeps no trace of the lattice, the default) or
#: ``"lattice"`` (one simple cubic lattice; the settled bed remembers its spacing).
FILLS = ("random", "lattice")
#: how a channel's flow is driven (:class:`Flow`)
DRIVINGS = ("conveyor", "body-force")


@dataclass(frozen=True)
class SizeClass:
    """One class of a discrete size distribution: ``diameter`` [m], number ``fraction`` [-]."""

    diameter: float
    fraction: float


@dataclass(frozen=True)
class Particles:
    """Particle material (Table I). ``diameter`` [m] is the mean (number-weighted) diameter."""

    material: str
    diameter: float
    density: float
    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    rolling_friction: float
    size_classes: tuple[SizeClass, ...]
    twisting: str = "none"

    @property
    def max_diameter(self) -> float:
        return max(c.diameter for c in self.size_classes)

    @property
    def mean_volume(self) -> float:
        """Number-mean particle volume [m3]."""
        return sum(c.fraction * math.pi / 6 * c.diameter ** 3 for c in self.size_classes)


@dataclass(frozen=True)
class Wall:
    """Particle-wall contact: the wall's ``youngs_modulus`` [Pa] and ``poisson_ratio`` [-],
    and the contact's ``restitution``, ``friction`` and ``rolling_friction`` [-] and
    ``twisting`` model (:data:`~granheat.dem.contact.TWISTING`). The paper gives no wall
    values; the defaults are the particles' (docs/dem.md, "Wall contact")."""

    material: str
    youngs_modulus: float
    poisson_ratio: float
    restitution: float
    friction: float
    rolling_friction: float
    twisting: str = "none"


@dataclass(frozen=True)
class Geometry:
    """Channel (or holder) size in particle diameters: ``width_dp`` across the walls (x),
    ``depth_dp`` spanwise (y), ``height_dp`` the settled bed height (z)."""

    width_dp: float
    depth_dp: float
    height_dp: float
    spanwise: str


@dataclass(frozen=True)
class Stiffness:
    """Stiffness scaling: E used = ``modulus_factor`` * E of the materials [-].

    The time step is ``min(rayleigh_fraction * t_R, t_c / hertz_steps)`` with the Rayleigh
    time t_R and the Hertz contact time t_c at ``impact_speed`` [m/s], both of the scaled E.
    """

    modulus_factor: float
    rayleigh_fraction: float
    hertz_steps: int
    impact_speed: float


@dataclass(frozen=True)
class Flow:
    """Velocity control of the channel: target mean velocity ``velocity`` [m/s] of the bed;
    a conveyor layer ``outlet_dp`` D_p thick above the (removed) floor carries particles out
    (:func:`granheat.dem.deck.outlet_commands`) and a feed layer ``feed_dp`` D_p thick above
    the free surface re-inserts them (:func:`granheat.dem.deck.feed_commands`).

    ``stop``: once the flow is steady, shut the outlet (the conveyor layer is frozen in
    place, :func:`granheat.dem.deck.stop_commands`), stop the feed, let the bed come to rest
    and sample it as a stationary bed: a bed with the packing history of the flow, the
    stationary reference of the flowing cases (a bed poured from the fill lattice is looser,
    docs/dem.md).

    ``driving``: ``"conveyor"`` (the outlet and feed above) or ``"body-force"``: once the
    bed has settled, a slice of it between 3 D_p above the outlet layer and 3 D_p below the
    surface is made periodic along the flow (the rest deleted, with the floor and the
    feed) and driven by a uniform body force servo-controlled to ``velocity``
    (:func:`granheat.dem.deck.periodic_commands`, :func:`granheat.dem.deck.drive_commands`),
    its axial stress held by a barostat on the period
    (:func:`granheat.dem.deck.barostat_commands`) at ``axial_stress`` [Pa], or, without
    it, servo-controlled from the plan's Janssen estimate until the walls' friction carries
    the bed's weight (:func:`granheat.dem.deck.stress_update`): a channel
    without an outlet, to tell the outlet's kinematics from the wall's (docs/reproduce.md,
    experiment E4). ``stop`` needs the conveyor."""

    velocity: float
    outlet_dp: float
    feed_dp: float
    stop: bool = False
    driving: str = "conveyor"
    axial_stress: float | None = None


@dataclass(frozen=True)
class Sampling:
    """Run control: settling until the mean kinetic energy per particle falls below
    ``settle_energy`` m g D [-]; steady flow when the mean velocity of ``window`` successive
    (at least 4, two per half of the drift test) blocks of ``block_time`` [s] stays within
    ``tolerance`` [-] of the target, and, with ``packing_tolerance`` [-] (None: not
    tested), the section's solid fraction does not drift by more than that over the window
    (:func:`granheat.dem.run.steady`); then ``frames`` frames every ``interval`` [s]; a
    checkpoint every ``checkpoint_frames``. After them, a fine-frame tail of
    ``tail_frames`` frames every ``tail_interval`` [s] (without contacts), dense enough for
    the transverse mean-square displacement at the transit time D_p/U that Eq. 6 asks for
    (:mod:`granheat.micromechanics.diffusion`)."""

    settle_energy: float
    max_settle_time: float
    block_time: float
    window: int
    tolerance: float
    max_transient_time: float
    frames: int
    interval: float
    checkpoint_frames: int
    contacts: bool
    packing_tolerance: float | None = None
    tail_frames: int = 0
    tail_interval: float = 0.002


@dataclass(frozen=True)
class Recipe:
    """A complete DEM run: what to simulate, how stiff, how to sample, and its seed.

    Parameters
    ----------
    kind : str
        "bed" (a stationary bed) or "channel" (a flowing channel), one of :data:`KINDS`.
    seed : int
        Seed of the random fill and of LAMMPS.
    particles : Particles
        The particle material (Table I).
    wall : Wall
        The particle-wall contact.
    geometry : Geometry
        The channel (or holder) size in particle diameters.
    stiffness : Stiffness
        The stiffness scaling.
    flow : Flow or None
        The velocity control of a channel; None for a bed.
    sampling : Sampling
        Settling, steady state and frames.
    name : str, optional
        The recipe's name.
    fill : str, optional
        How the particles are placed before they are poured, one of :data:`FILLS`.
    """

    kind: str
    seed: int
    particles: Particles
    wall: Wall
    geometry: Geometry
    stiffness: Stiffness
    flow: Flow | None
    sampling: Sampling
    name: str = "recipe"
    fill: str = "random"

    def to_dict(self) -> dict:
        """The recipe as plain data (SI), for metadata and ``recipe.toml`` round trips."""
        return asdict(self)


def _fraction(table: Table, key: str, default, *, allow_zero=False) -> float:
    value = table.quantity(key, "dimensionless", default, nonnegative=True)
    if not (allow_zero or value > 0) or value > 1:
        raise ConfigError(f"{table.where(key)}: expected a number in (0, 1], got {value!r}")
    return value


def _particles(table: Table) -> Particles:
    name = table.string("material", "hsp-40-70")
    if not MATERIAL_NAME.fullmatch(name):
        raise ConfigError(f"{table.where('material')}: expected a material name (letters, "
                          f"digits, '-', '_', '.'), got {name!r}")
    try:  # a built-in material or one in a folder of GRANHEAT_MATERIALS (docs/materials.md)
        mat = material(name)
    except ConfigError as exc:
        raise ConfigError(f"{table.where('material')}: {exc}") from None
    diameter = table.quantity("diameter", "m", mat.value("particle_diameter"), positive=True,
                              bound=bounds.PARTICLE_DIAMETER)
    classes = []
    if table.has("size_class"):
        rows = table.tables("size_class")
        if not 1 <= len(rows) <= 8:
            raise ConfigError(f"{table.where('size_class')}: expected 1 to 8 size classes "
                              f"[[particles.size_class]], got {len(rows)}")
        for row in rows:
            classes.append(SizeClass(row.quantity("diameter", "m", positive=True,
                                                  bound=bounds.PARTICLE_DIAMETER),
                                     row.quantity("fraction", "dimensionless", positive=True)))
            row.finish()
        total = sum(c.fraction for c in classes)
        classes = [SizeClass(c.diameter, c.fraction / total) for c in classes]
        diameter = sum(c.diameter * c.fraction for c in classes)
    else:
        classes = [SizeClass(diameter, 1.0)]
    particles = Particles(
        material=name, diameter=diameter,
        density=table.quantity("density", "kg/m3", mat.value("particle_density"), positive=True,
                               bound=bounds.PARTICLE_DENSITY),
        youngs_modulus=table.quantity("youngs_modulus", "Pa", mat.value("youngs_modulus"),
                                      positive=True, bound=bounds.MODULUS),
        poisson_ratio=table.quantity("poisson_ratio", "dimensionless",
                                     mat.value("poisson_ratio"), positive=True, maximum=0.5),
        restitution=_fraction(table, "restitution", mat.value("restitution")),
        friction=table.quantity("friction", "dimensionless", mat.value("friction"),
                                nonnegative=True, maximum=10),
        rolling_friction=table.quantity("rolling_friction", "dimensionless",
                                        mat.value("rolling_friction"), nonnegative=True,
                                        maximum=10),
        size_classes=tuple(classes),
        twisting=table.choice("twisting", TWISTING, "none"))
    table.finish()
    return particles


def _wall(table: Table, particles: Particles) -> Wall:
    name = table.choice("material", ("inconel-625",), "inconel-625")
    mat = material(name)
    wall = Wall(
        material=name,
        youngs_modulus=table.quantity("youngs_modulus", "Pa", mat.value("youngs_modulus"),
                                      positive=True, bound=bounds.MODULUS),
        poisson_ratio=table.quantity("poisson_ratio", "dimensionless",
                                     mat.value("poisson_ratio"), positive=True, maximum=0.5),
        restitution=_fraction(table, "restitution", particles.restitution),
        friction=table.quantity("friction", "dimensionless", particles.friction,
                                nonnegative=True, maximum=10),
        rolling_friction=table.quantity("rolling_friction", "dimensionless",
                                        particles.rolling_friction, nonnegative=True,
                                        maximum=10),
        twisting=table.choice("twisting", TWISTING, particles.twisting))
    table.finish()
    return wall


def recipe_from_table(table: Table, name: str = "recipe") -> Recipe:
    """Read and validate a recipe from a :class:`Table` (all keys checked)."""
    kind = table.choice("kind", KINDS)
    seed = table.integer("seed", 20250722, minimum=1, maximum=2 ** 31 - 1)
    fill = table.choice("fill", FILLS, "random")
    particles = _particles(table.table("particles", {}))
    wall = _wall(table.table("wall", {}), particles)
    g = table.table("geometry", {})
    geometry = Geometry(
        width_dp=g.quantity("width_dp", "dimensionless", 15.0, positive=True, maximum=1000),
        depth_dp=g.quantity("depth_dp", "dimensionless", 15.0, positive=True, maximum=1000),
        height_dp=g.quantity("height_dp", "dimensionless", 40.0, positive=True,
                             maximum=10000),
        spanwise=g.choice("spanwise", SPANWISE, "periodic"))
    g.finish()
    if min(geometry.width_dp, geometry.depth_dp) < 3 or geometry.height_dp < 3:
        raise ConfigError(f"{table.source}: geometry: the channel must be at least 3 D_p in "
                          "every direction")
    s = table.table("stiffness", {})
    stiffness = Stiffness(
        modulus_factor=s.quantity("modulus_factor", "dimensionless", 1e-4, positive=True,
                                  maximum=1.0),
        rayleigh_fraction=s.quantity("rayleigh_fraction", "dimensionless", 0.2, positive=True,
                                     maximum=0.5),
        hertz_steps=s.integer("hertz_steps", 20, minimum=10, maximum=10000),
        impact_speed=s.quantity("impact_speed", "m/s", 0.2, positive=True, maximum=100))
    s.finish()
    flow = None
    if kind == "channel":
        f = table.table("flow", {})
        flow = Flow(velocity=f.quantity("velocity", "m/s", 0.01, positive=True, maximum=1.0),
                    outlet_dp=f.quantity("outlet_dp", "dimensionless", 3.0, positive=True,
                                         maximum=100),
                    feed_dp=f.quantity("feed_dp", "dimensionless", 4.0, positive=True,
                                       maximum=100),
                    stop=f.boolean("stop", False),
                    driving=f.choice("driving", DRIVINGS, "conveyor"),
                    axial_stress=f.quantity("axial_stress", "Pa", None, positive=True,
                                            bound=bounds.BED_STRESS))
        f.finish()
        if flow.axial_stress is not None and flow.driving != "body-force":
            raise ConfigError(f"{f.where('axial_stress')}: only a flow-periodic channel "
                              '(driving = "body-force") is held at an axial stress')
        if flow.stop and flow.driving != "conveyor":
            raise ConfigError(f"{f.where('stop')}: a channel stops by shutting its outlet; "
                              'only driving = "conveyor" has one')
    elif table.has("flow"):
        raise ConfigError(f"{table.where('flow')}: only a channel recipe has a flow table")
    r = table.table("sampling", {})
    sampling = Sampling(
        settle_energy=r.quantity("settle_energy", "dimensionless", 1e-4, positive=True),
        max_settle_time=r.quantity("max_settle_time", "s", 2.0, positive=True,
                                   bound=bounds.DEM_TIME),
        block_time=r.quantity("block_time", "s", 0.05, positive=True, bound=bounds.DEM_TIME),
        window=r.integer("window", 4, minimum=4, maximum=100),
        tolerance=r.quantity("tolerance", "dimensionless", 0.05, positive=True, maximum=1),
        max_transient_time=r.quantity("max_transient_time", "s", 5.0, positive=True,
                                      bound=bounds.DEM_TIME),
        frames=r.integer("frames", 20, minimum=1, maximum=10 ** 6),
        interval=r.quantity("interval", "s", 0.01, positive=True, bound=bounds.DEM_TIME),
        checkpoint_frames=r.integer("checkpoint_frames", 5, minimum=1, maximum=10 ** 6),
        contacts=r.boolean("contacts", True),
        packing_tolerance=r.quantity("packing_tolerance", "dimensionless", None,
                                     positive=True, maximum=1),
        tail_frames=r.integer("tail_frames", 0, minimum=0, maximum=10 ** 5),
        tail_interval=r.quantity("tail_interval", "s", 0.002, positive=True,
                                  bound=bounds.DEM_TIME))
    r.finish()
    table.finish()
    return Recipe(kind=kind, seed=seed, particles=particles, wall=wall, geometry=geometry,
                  stiffness=stiffness, flow=flow, sampling=sampling, name=name, fill=fill)


def load_recipe(path) -> Recipe:
    """Read a recipe TOML file (see :func:`recipe_from_table`).

    Parameters
    ----------
    path : str or path-like
        The recipe file.

    Returns
    -------
    Recipe
        The validated recipe.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid, naming the file and key.
    """
    from pathlib import Path

    path = Path(path)
    return recipe_from_table(Table(load_toml(path), str(path)), name=path.stem)


def recipe_from_dict(data: dict, name: str = "recipe") -> Recipe:
    """Read a recipe from plain data with the TOML layout (used by the presets).

    Parameters
    ----------
    data : dict
        The recipe's tables and keys, as a TOML file holds them.
    name : str, optional
        The recipe's name, which error messages give.

    Returns
    -------
    Recipe
        The validated recipe.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid.
    """
    return recipe_from_table(Table(data, f"<{name}>"), name=name)


def recipe_to_data(recipe: Recipe) -> dict:
    """The recipe in the TOML layout (SI numbers), so that ``recipe_from_dict`` reads it back."""
    p, w, g, s, r = (recipe.particles, recipe.wall, recipe.geometry, recipe.stiffness,
                     recipe.sampling)
    data = {"kind": recipe.kind, "seed": recipe.seed, "fill": recipe.fill,
            "particles": {"material": p.material, "density": p.density,
                          "youngs_modulus": p.youngs_modulus, "poisson_ratio": p.poisson_ratio,
                          "restitution": p.restitution, "friction": p.friction,
                          "rolling_friction": p.rolling_friction, "twisting": p.twisting,
                          "size_class": [{"diameter": c.diameter, "fraction": c.fraction}
                                         for c in p.size_classes]},
            "wall": {"material": w.material, "youngs_modulus": w.youngs_modulus,
                     "poisson_ratio": w.poisson_ratio, "restitution": w.restitution,
                     "friction": w.friction, "rolling_friction": w.rolling_friction,
                     "twisting": w.twisting},
            "geometry": asdict(g), "stiffness": asdict(s),
            "sampling": {k: v for k, v in asdict(r).items() if v is not None}}  # (TOML: no None)
    if recipe.flow is not None:
        data["flow"] = {k: v for k, v in asdict(recipe.flow).items() if v is not None}
    return data
