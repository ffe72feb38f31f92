"""DEM recipes: validated, frozen descriptions of a stationary bed or a channel flow.

A recipe is read from TOML through :class:`granheat.tomlconfig.Table`, so every value is a
checked number (with optional units) or one of a fixed set of words; nothing a user writes
reaches LAMMPS as text. Each part of a recipe checks its own values when it is made, with
the reader's messages, so a recipe made in Python or changed with
:func:`dataclasses.replace` is checked as a file's is. Defaults are Table I of the paper
for the chosen particles (``hsp-40-70`` or ``cp-40-100``) with the stiffness scaling of
:class:`Stiffness`.

Layout (SI, z up): the wall-normal axis is x (walls at x = 0 and x = W), the spanwise axis y
(periodic or walled), the flow axis z (gravity along -z, a floor at z = 0).
"""

import math
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from typing import ClassVar

from granheat import bounds
from granheat.dem.contact import TWISTING
from granheat.errors import ConfigError
from granheat.materials import MATERIAL_NAME, material
from granheat.tomlconfig import (
    Table,
    check_boolean,
    check_choice,
    check_integer,
    check_quantity,
    load_toml,
)

#: The kinds of run: a stationary bed or a flowing channel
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
class _Quantity:
    """A field's rule: a number in ``unit`` (SI) with a sign rule, a ``maximum`` and a bound
    (:func:`granheat.tomlconfig.check_quantity`); None passes where ``optional``; with
    ``fraction``, in (0, 1]."""

    unit: str
    positive: bool = False
    nonnegative: bool = False
    maximum: float | None = None
    bound: bounds.Bound | None = None
    optional: bool = False
    fraction: bool = False

    def read(self, table: Table, key: str) -> float:
        """The value at ``key`` of ``table``, checked as written (its error shows it)."""
        value = table.quantity(key, self.unit, positive=self.positive,
                               nonnegative=self.nonnegative, maximum=self.maximum,
                               bound=self.bound)
        self.check(value, table.where(key))
        return value

    def check(self, value, where: str) -> None:
        if value is None and self.optional:
            return
        check_quantity(value, self.unit, where, positive=self.positive,
                       nonnegative=self.nonnegative, maximum=self.maximum, bound=self.bound)
        if self.fraction and not 0 < value <= 1:
            raise ConfigError(f"{where}: expected a number in (0, 1], got {value!r}")


@dataclass(frozen=True)
class _Integer:
    """A field's rule: an integer in [``minimum``, ``maximum``]."""

    minimum: int
    maximum: int

    def read(self, table: Table, key: str) -> int:
        return table.integer(key)

    def check(self, value, where: str) -> None:
        check_integer(value, where, minimum=self.minimum, maximum=self.maximum)


@dataclass(frozen=True)
class _Choice:
    """A field's rule: one of ``choices``."""

    choices: tuple[str, ...]

    def read(self, table: Table, key: str) -> str:
        return table.string(key)

    def check(self, value, where: str) -> None:
        check_choice(value, self.choices, where)


class _Boolean:
    """A field's rule: true or false."""

    def read(self, table: Table, key: str) -> bool:
        return table.boolean(key)

    def check(self, value, where: str) -> None:
        check_boolean(value, where)


def _rule(rule, default=MISSING):
    return field(default=default, metadata={"rule": rule})


def _ratio(maximum=None, default=MISSING, *, positive=True, fraction=False):
    """The rule of a dimensionless field: positive (or, not ``positive``, >= 0), at most
    ``maximum``; with ``fraction``, in (0, 1]."""
    return _rule(_Quantity("dimensionless", positive=positive, nonnegative=not positive,
                           maximum=maximum, fraction=fraction), default)


class _Checked:
    """A part of a recipe that checks its own values when made (``__post_init__``): each
    field with a rule (:func:`_rule`) by it, an error naming the field as the key
    ``TABLE.field`` of the recipe's TOML layout, with the reader's message
    (:func:`~granheat.dem.recipe.recipe_from_table` builds every part, so a file's values are
    checked here)."""

    TABLE: ClassVar[str] = ""

    @classmethod
    def _where(cls, key: str) -> str:
        return f"{cls.TABLE}.{key}" if cls.TABLE else key

    @classmethod
    def _check(cls, key: str, value) -> None:
        """``value`` of the field ``key`` checked by its rule."""
        cls.__dataclass_fields__[key].metadata["rule"].check(value, cls._where(key))

    def __post_init__(self):
        for f in fields(self):
            if "rule" in f.metadata:
                self._check(f.name, getattr(self, f.name))


@dataclass(frozen=True)
class SizeClass(_Checked):
    """One class of a discrete size distribution: ``diameter`` [m], number ``fraction`` [-]."""

    TABLE: ClassVar[str] = "particles.size_class"
    diameter: float = _rule(_Quantity("m", positive=True, bound=bounds.PARTICLE_DIAMETER))
    fraction: float = _ratio()


def _check_material_name(name, where: str) -> None:
    """A particle material's name: letters, digits, '-', '_', '.' (nothing a user writes
    reaches LAMMPS as text, nor names a file by its path)."""
    if not isinstance(name, str) or not MATERIAL_NAME.fullmatch(name):
        raise ConfigError(f"{where}: expected a material name (letters, digits, '-', '_', "
                          f"'.'), got {name!r}")


@dataclass(frozen=True)
class Particles(_Checked):
    """Particle material (Table I). ``diameter`` [m] is the mean (number-weighted) diameter.
    :meth:`of_material` gives a material's values with changes."""

    TABLE: ClassVar[str] = "particles"
    material: str
    diameter: float = _rule(_Quantity("m", positive=True, bound=bounds.PARTICLE_DIAMETER))
    density: float = _rule(_Quantity("kg/m3", positive=True, bound=bounds.PARTICLE_DENSITY))
    youngs_modulus: float = _rule(_Quantity("Pa", positive=True, bound=bounds.MODULUS))
    poisson_ratio: float = _ratio(0.5)
    restitution: float = _ratio(positive=False, fraction=True)
    friction: float = _ratio(10, positive=False)
    rolling_friction: float = _ratio(10, positive=False)
    size_classes: tuple[SizeClass, ...] = ()
    twisting: str = _rule(_Choice(TWISTING), "none")

    def __post_init__(self):
        super().__post_init__()
        _check_material_name(self.material, self._where("material"))
        if not 1 <= len(self.size_classes) <= 8:
            raise ConfigError(f"{self._where('size_class')}: expected 1 to 8 size classes "
                              f"[[particles.size_class]], got {len(self.size_classes)}")

    @classmethod
    def of_material(cls, name: str, **changes) -> "Particles":
        """The particles of material ``name`` (Table I of the paper for ``hsp-40-70`` and
        ``cp-40-100``, or a material file's values) with ``changes`` (fields, SI); without
        ``size_classes``, one class of the ``diameter``."""
        where = f"{cls.TABLE}.material"
        _check_material_name(name, where)
        try:  # a built-in material or one in a folder of GRANHEAT_MATERIALS (docs/materials.md)
            mat = material(name)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
        values = {"diameter": mat.value("particle_diameter"),
                  "density": mat.value("particle_density"),
                  **{k: mat.value(k) for k in ("youngs_modulus", "poisson_ratio",
                                               "restitution", "friction",
                                               "rolling_friction")},
                  **changes}
        if "size_classes" not in values:
            cls._check("diameter", values["diameter"])
            values["size_classes"] = (SizeClass(values["diameter"], 1.0),)
        return cls(material=name, **values)

    @property
    def max_diameter(self) -> float:
        return max(c.diameter for c in self.size_classes)

    @property
    def mean_volume(self) -> float:
        """Number-mean particle volume [m3]."""
        return sum(c.fraction * math.pi / 6 * c.diameter ** 3 for c in self.size_classes)


#: the wall materials a recipe knows
WALL_MATERIALS = ("inconel-625",)
#: the contact values of a :class:`Wall` that are the particles' unless given
WALL_FROM_PARTICLES = ("restitution", "friction", "rolling_friction", "twisting")


@dataclass(frozen=True)
class Wall(_Checked):
    """Particle-wall contact: the wall's ``youngs_modulus`` [Pa] and ``poisson_ratio`` [-],
    and the contact's ``restitution``, ``friction`` and ``rolling_friction`` [-] and
    ``twisting`` model (:data:`~granheat.dem.contact.TWISTING`). The paper gives no wall
    values; the defaults are the particles' (docs/dem.md, "Wall contact"),
    :meth:`of_material`."""

    TABLE: ClassVar[str] = "wall"
    material: str = _rule(_Choice(WALL_MATERIALS))
    youngs_modulus: float = _rule(_Quantity("Pa", positive=True, bound=bounds.MODULUS))
    poisson_ratio: float = _ratio(0.5)
    restitution: float = _ratio(positive=False, fraction=True)
    friction: float = _ratio(10, positive=False)
    rolling_friction: float = _ratio(10, positive=False)
    twisting: str = _rule(_Choice(TWISTING), "none")

    @classmethod
    def of_material(cls, name: str, particles: Particles, **changes) -> "Wall":
        """The wall of material ``name`` (:data:`WALL_MATERIALS`) against ``particles``: the
        material's modulus and Poisson ratio, the particles' contact values
        (:data:`WALL_FROM_PARTICLES`), with ``changes`` (fields, SI)."""
        check_choice(name, WALL_MATERIALS, f"{cls.TABLE}.material")
        mat = material(name)
        return cls(material=name, **{"youngs_modulus": mat.value("youngs_modulus"),
                                     "poisson_ratio": mat.value("poisson_ratio"),
                                     **{k: getattr(particles, k) for k in WALL_FROM_PARTICLES},
                                     **changes})


@dataclass(frozen=True)
class Geometry(_Checked):
    """Channel (or holder) size in particle diameters: ``width_dp`` across the walls (x),
    ``depth_dp`` spanwise (y), ``height_dp`` the settled bed height (z); each at least 3."""

    TABLE: ClassVar[str] = "geometry"
    width_dp: float = _ratio(1000, 15.0)
    depth_dp: float = _ratio(1000, 15.0)
    height_dp: float = _ratio(10000, 40.0)
    spanwise: str = _rule(_Choice(SPANWISE), "periodic")

    def __post_init__(self):
        super().__post_init__()
        if min(self.width_dp, self.depth_dp) < 3 or self.height_dp < 3:
            raise ConfigError(f"{self.TABLE}: the channel must be at least 3 D_p in every "
                              "direction")


@dataclass(frozen=True)
class Stiffness(_Checked):
    """Stiffness scaling: E used = ``modulus_factor`` * E of the materials [-].

    The time step is ``min(rayleigh_fraction * t_R, t_c / hertz_steps)`` with the Rayleigh
    time t_R and the Hertz contact time t_c at ``impact_speed`` [m/s], both of the scaled E.
    """

    TABLE: ClassVar[str] = "stiffness"
    modulus_factor: float = _rule(_Quantity("dimensionless", positive=True, maximum=1.0), 1e-4)
    rayleigh_fraction: float = _rule(_Quantity("dimensionless", positive=True, maximum=0.5),
                                     0.2)
    hertz_steps: int = _rule(_Integer(10, 10000), 20)
    impact_speed: float = _rule(_Quantity("m/s", positive=True, maximum=100), 0.2)


@dataclass(frozen=True)
class Flow(_Checked):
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
    the bed's weight (:func:`granheat.dem.flow_control.stress_update`): a channel
    without an outlet, to tell the outlet's kinematics from the wall's (docs/reproduce.md,
    experiment E4). ``stop`` needs the conveyor."""

    TABLE: ClassVar[str] = "flow"
    velocity: float = _rule(_Quantity("m/s", positive=True, maximum=1.0), 0.01)
    outlet_dp: float = _ratio(100, 3.0)
    feed_dp: float = _ratio(100, 4.0)
    stop: bool = _rule(_Boolean(), False)
    driving: str = _rule(_Choice(DRIVINGS), "conveyor")
    axial_stress: float | None = _rule(_Quantity("Pa", positive=True, bound=bounds.BED_STRESS,
                                                 optional=True), None)

    def __post_init__(self):
        super().__post_init__()
        if self.axial_stress is not None and self.driving != "body-force":
            raise ConfigError(f"{self._where('axial_stress')}: only a flow-periodic channel "
                              '(driving = "body-force") is held at an axial stress')
        if self.stop and self.driving != "conveyor":
            raise ConfigError(f"{self._where('stop')}: a channel stops by shutting its "
                              'outlet; only driving = "conveyor" has one')


@dataclass(frozen=True)
class Sampling(_Checked):
    """Run control: settling until the mean kinetic energy per particle falls below
    ``settle_energy`` m g D [-]; steady flow when the mean velocity of ``window`` successive
    (at least 4, two per half of the drift test) blocks of ``block_time`` [s] stays within
    ``tolerance`` [-] of the target, and, with ``packing_tolerance`` [-] (None: not
    tested), the section's solid fraction does not drift by more than that over the window
    (:func:`granheat.dem.flow_control.steady`); then ``frames`` frames every ``interval`` [s]; a
    checkpoint every ``checkpoint_frames``. After them, a fine-frame tail of
    ``tail_frames`` frames every ``tail_interval`` [s] (without contacts), dense enough for
    the transverse mean-square displacement at the transit time D_p/U that Eq. 6 asks for
    (:mod:`granheat.micromechanics.diffusion`)."""

    TABLE: ClassVar[str] = "sampling"
    settle_energy: float = _rule(_Quantity("dimensionless", positive=True), 1e-4)
    max_settle_time: float = _rule(_Quantity("s", positive=True, bound=bounds.DEM_TIME), 2.0)
    block_time: float = _rule(_Quantity("s", positive=True, bound=bounds.DEM_TIME), 0.05)
    window: int = _rule(_Integer(4, 100), 4)
    tolerance: float = _rule(_Quantity("dimensionless", positive=True, maximum=1), 0.05)
    max_transient_time: float = _rule(_Quantity("s", positive=True, bound=bounds.DEM_TIME),
                                      5.0)
    frames: int = _rule(_Integer(1, 10 ** 6), 20)
    interval: float = _rule(_Quantity("s", positive=True, bound=bounds.DEM_TIME), 0.01)
    checkpoint_frames: int = _rule(_Integer(1, 10 ** 6), 5)
    contacts: bool = _rule(_Boolean(), True)
    packing_tolerance: float | None = _rule(_Quantity("dimensionless", positive=True,
                                                      maximum=1, optional=True), None)
    tail_frames: int = _rule(_Integer(0, 10 ** 5), 0)
    tail_interval: float = _rule(_Quantity("s", positive=True, bound=bounds.DEM_TIME), 0.002)


@dataclass(frozen=True)
class Recipe(_Checked):
    """A complete DEM run: what to simulate, how stiff, how to sample, and its seed.

    Parameters
    ----------
    kind : str
        "bed" (a stationary bed) or "channel" (a flowing channel), one of
        :data:`~granheat.dem.recipe.KINDS`.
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
        How the particles are placed before they are poured, one of
        :data:`~granheat.dem.recipe.FILLS`.
    """

    kind: str = _rule(_Choice(KINDS))
    seed: int = _rule(_Integer(1, 2 ** 31 - 1))
    particles: Particles
    wall: Wall
    geometry: Geometry
    stiffness: Stiffness
    flow: Flow | None
    sampling: Sampling
    name: str = "recipe"
    fill: str = _rule(_Choice(FILLS), "random")

    def __post_init__(self):
        super().__post_init__()
        if (self.flow is None) != (self.kind == "bed"):
            raise ConfigError("flow: only a channel recipe has a flow table" if self.flow
                              else "flow: a channel recipe needs a flow table")

    def to_dict(self) -> dict:
        """The recipe as plain data (SI), for metadata and ``recipe.toml`` round trips."""
        return asdict(self)


#: The sampling a stopped channel may change (:func:`stopped_channel`); the rest, what
#: shaped its flow, is the flowing channel's.
FORK_SAMPLING = ("frames", "interval", "checkpoint_frames", "contacts", "tail_frames",
                 "tail_interval")


def stopped_channel(flowing: Recipe, sampling: Mapping, name: str | None = None) -> Recipe:
    """The channel ``flowing`` stopped once its flow is steady (``flow.stop``), its bed at
    rest sampled with the ``sampling`` changes (the fields of :data:`FORK_SAMPLING`, SI):
    the one recipe of a stopped channel, whether forked from a flowing run
    (:func:`granheat.dem.run.fork_stopped`) or planned by a study
    (:func:`granheat.study.plan.dem_recipe`). ``name`` defaults to the flowing one's."""
    unknown = sorted(set(sampling) - set(FORK_SAMPLING))
    if unknown:
        raise ConfigError(f"stopped sampling {', '.join(unknown)}: a fork keeps the "
                          f"source's; only {', '.join(FORK_SAMPLING)} may change")
    return replace(flowing, flow=replace(flowing.flow, stop=True),
                   sampling=replace(flowing.sampling, **sampling),
                   name=flowing.name if name is None else name)


def _given(table: Table, cls) -> dict:
    """The values of ``table`` for the fields of ``cls`` that it holds, read as their rules
    say (a quantity converted to SI and checked as written; ``cls`` checks them all)."""
    return {f.name: f.metadata["rule"].read(table, f.name) for f in fields(cls)
            if "rule" in f.metadata and table.has(f.name)}


def _built(table: Table, make, *args, **values):
    """``make(*args, **values)`` (a part of a recipe, which checks itself), its error named
    as the key of ``table``: the file and the dotted key there (``dem.channel.flow``...)."""
    try:
        return make(*args, **values)
    except ConfigError as exc:
        prefix = getattr(make, "__self__", make).TABLE
        text = str(exc)
        if not text.startswith(prefix):
            raise
        rest = text[len(prefix):]
        if rest.startswith(":"):  # about the whole table
            raise ConfigError(f"{table.source}: {table.name or 'top level'}{rest}") from None
        raise ConfigError(table.where(rest.removeprefix("."))) from None


def _part(table: Table, key: str, cls):
    """The part ``cls`` of the recipe from its table ``key`` (missing: all defaults)."""
    sub = table.table(key, {})
    values = _given(sub, cls)
    sub.finish()
    return _built(sub, cls, **values)


def _particles(table: Table) -> Particles:
    changes = _given(table, Particles)
    if table.has("size_class"):
        rows = table.tables("size_class")
        classes = []
        for row in rows:
            classes.append(_built(row, SizeClass, **_given(row, SizeClass)))
            row.finish()
        total = sum(c.fraction for c in classes)
        classes = [SizeClass(c.diameter, c.fraction / total) for c in classes]
        changes["size_classes"] = tuple(classes)
        if classes:
            changes["diameter"] = sum(c.diameter * c.fraction for c in classes)
    name = table.string("material", "hsp-40-70")
    table.finish()
    return _built(table, Particles.of_material, name, **changes)


def recipe_from_table(table: Table, name: str = "recipe") -> Recipe:
    """Read a recipe from a :class:`~granheat.tomlconfig.Table` (all keys known; every value
    checked by the part of the recipe it makes, its errors naming the file and key)."""
    kind = table.string("kind")
    particles = _particles(table.table("particles", {}))
    w = table.table("wall", {})
    wall_values = _given(w, Wall)
    w.finish()
    wall = _built(w, Wall.of_material, wall_values.pop("material", WALL_MATERIALS[0]),
                  particles, **wall_values)
    parts = {key: _part(table, key, cls) for key, cls in (
        ("geometry", Geometry), ("stiffness", Stiffness), ("sampling", Sampling))}
    flow = _part(table, "flow", Flow) if kind == "channel" or table.has("flow") else None
    top = {"seed": 20250722, **_given(table, Recipe)}
    table.finish()
    return _built(table, Recipe, **top, particles=particles, wall=wall, flow=flow, **parts,
                  name=name)


def load_recipe(path) -> Recipe:
    """Read a recipe TOML file (see :func:`~granheat.dem.recipe.recipe_from_table`).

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
