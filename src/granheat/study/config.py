"""Study files (TOML): which particles, temperatures and velocities, and how to run each part.

.. code-block:: toml

    [study]
    name = "paper"
    particles = ["hsp-40-70", "cp-40-100"]   # or your own: "my-beads.toml" (relative to this file)

    [mpr]                                   # measurement sweeps and fits (Figs. 1d, 2, S8, S9)
    temperatures = ["300 degC", "450 degC", "650 degC"]
    velocities = ["0 mm/s", "5 mm/s", "10 mm/s", "15 mm/s"]
    replicates = 3
    noise = 0.01                            # relative 1-sigma amplitude noise of a synthetic sweep
    seed = 20240101
    frequencies = [0.03, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20]
    # [[mpr.sweep]]                         # your own sweeps instead of synthetic ones (your
    #                                       # own particles need one for every condition, or
    #                                       # [mpr.expected.NAME] values to make them with)
    # file = "data/hsp_300C_10mm_r1.csv"    # relative to the study file
    # particles = "hsp-40-70"              # a name of study.particles (a file's stem)
    # temperature = "300 degC"
    # velocity = "10 mm/s"

    [dem]                                   # channel-flow and stationary-bed DEM (Table I)
    preset = "paper"                        # DEM recipe preset family: "demo" or "paper"
    velocities = ["0 mm/s", "5 mm/s", "10 mm/s", "15 mm/s", "35 mm/s"]
    # [dem.channel]                         # changes to the preset's channel, in the layout of a
    # geometry = { height_dp = 40 }         # DEM recipe (docs/dem.md): seed, fill, geometry,
    # stiffness = { modulus_factor = 1e-5 } # stiffness, sampling, wall, flow.outlet_dp/feed_dp;
    # sampling = { frames = 20 }            # the particles and velocities are the study's own

    [conduction]                            # k_eff of DEM samples (Fig. 3c)
    temperatures = ["300 degC", "450 degC", "650 degC"]
"""

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from granheat.errors import ConfigError
from granheat.mpr.presets import PARTICLES
from granheat.study.tables import condition_key
from granheat.tomlconfig import Table, load_toml

PAPER_FREQUENCIES = (0.03, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)


@dataclass(frozen=True)
class UserSweep:
    """A measured sweep file for one (particles, temperature [K], velocity [m/s])."""

    file: Path
    particles: str
    temperature: float
    velocity: float


@dataclass(frozen=True)
class MprPlan:
    temperatures: tuple[float, ...]
    velocities: tuple[float, ...]
    replicates: int = 3
    noise: float = 0.01
    seed: int = 20240101
    frequencies: tuple[float, ...] = PAPER_FREQUENCIES
    sweeps: tuple[UserSweep, ...] = ()
    #: (particles, values) for own particles without measured sweeps: the k_eff trend and
    #: D_air that their synthetic sweeps are made with, in the layout of the paper's values
    #: (``presets/paper_results.toml``: k_eff_stationary_K, k_eff_stationary,
    #: k_eff_reduction_at_15mm_s, d_air_stationary, d_air_flowing)
    expected: tuple[tuple[str, tuple[tuple[str, object], ...]], ...] = ()

    def expected_values(self, particles: str) -> dict | None:
        """The expected values of ``particles`` as a dict, or None (the paper's are used)."""
        found = dict(self.expected).get(particles)
        return None if found is None else {k: (list(v) if isinstance(v, tuple) else v)
                                           for k, v in found}


@dataclass(frozen=True)
class DemPlan:
    """``channel``: the study's changes to the preset's channel ([dem.channel]) as sorted
    (section, ((key, value), ...)) pairs, ``seed`` and ``fill`` as ("seed", value)."""

    preset: str
    velocities: tuple[float, ...]
    channel: tuple = ()


#: What [dem.channel] may change of the preset channel (None: any key of the recipe's
#: table). The particles, the velocities and the stopping of the stationary case are the
#: study's own.
CHANNEL_KEYS = {"seed": None, "fill": None, "geometry": None, "stiffness": None,
                "sampling": None, "wall": None, "flow": ("outlet_dp", "feed_dp")}
#: The keys of :data:`CHANNEL_KEYS` that are one value, not a table.
CHANNEL_VALUES = ("seed", "fill")


def channel_data(preset: str, changes: tuple = ()) -> dict:
    """The DEM channel of a study in the TOML layout of a recipe
    (:mod:`granheat.dem.recipe`): the channel preset of its family ``preset``
    (:mod:`granheat.dem.presets`), the paper's for any particles, with the [dem.channel]
    ``changes`` (``DemPlan.channel``) on top. The caller sets the particles and the
    flow."""
    import copy

    from granheat.dem.presets import PRESETS

    data = copy.deepcopy(PRESETS["demo" if preset == "demo" else "paper-hsp-40-70"])
    for section, values in changes:
        if section in CHANNEL_VALUES:
            data[section] = values
        else:
            data[section] = {**data.get(section, {}), **dict(values)}
    return data


def _channel(d: Table, preset: str) -> tuple:
    """[dem.channel] read and checked: only :data:`CHANNEL_KEYS`, and the channel they make
    must be a valid recipe (errors name the study file and the key)."""
    from granheat.dem.recipe import recipe_from_table

    t = d.table("channel", None)
    if t is None:
        return ()
    changes = []
    for section in sorted(t.data):
        if section not in CHANNEL_KEYS:
            raise ConfigError(f"{t.where(section)}: unknown key (expected one of "
                              f"{', '.join(CHANNEL_KEYS)}; the particles and velocities are "
                              "the study's own)")
        value = t.data[section]
        if section in CHANNEL_VALUES:
            changes.append((section, value))
            continue
        if not isinstance(value, dict):
            raise ConfigError(f"{t.where(section)}: expected a table")
        allowed = CHANNEL_KEYS[section]
        for key in value:
            if allowed is not None and key not in allowed:
                raise ConfigError(f"{t.where(section)}.{key}: the study sets it (allowed "
                                  f"here: {', '.join(allowed)})")
        changes.append((section, tuple(sorted(value.items()))))
    changes = tuple(changes)
    data = channel_data(preset, changes)
    recipe_from_table(Table(data, d.source, d.name + ".channel"), name="study channel")
    return changes


@dataclass(frozen=True)
class ConductionPlan:
    temperatures: tuple[float, ...]


@dataclass(frozen=True)
class Study:
    """A parsed study file.

    Parameters
    ----------
    name : str
        The study's name.
    particles : tuple of str
        The particle materials studied.
    mpr : MprPlan
        The measurement part.
    dem : DemPlan
        The DEM part.
    conduction : ConductionPlan
        The conduction part.
    source : str, optional
        The file's path (for relative data files).
    material_files : tuple of (str, str), optional
        (name, absolute path) of the study's own particle files.
    """

    name: str
    particles: tuple[str, ...]
    mpr: MprPlan
    dem: DemPlan
    conduction: ConductionPlan
    source: str = "<study>"
    material_files: tuple[tuple[str, str], ...] = ()


#: What the chain reads of a particle material: MPR (bed density, specific heat), DEM
#: (Table I mechanics, diameter, density) and conduction (solid conductivity, emissivity).
PARTICLE_PROPERTIES = ("particle_diameter", "particle_density", "bed_density",
                       "specific_heat", "solid_conductivity", "emissivity", "youngs_modulus",
                       "poisson_ratio", "restitution", "friction", "rolling_friction")


def _expected_values(table: Table) -> tuple[tuple[str, object], ...]:
    """[mpr.expected.NAME]: ``k_eff`` [W/m/K] at rest (one value, or a list against
    ``k_eff_temperatures`` [K], linear between them), ``k_eff_reduction_at_15mm_s`` [-] (its
    fall, linear in U; default 0.2, the middle of the paper's 14-26 %), ``d_air_stationary``
    and ``d_air_flowing`` [m]."""
    k = (table.quantities("k_eff", "W/m/K", positive=True)
         if isinstance(table.data.get("k_eff"), list)
         else [table.quantity("k_eff", "W/m/K", positive=True)])
    temps = table.quantities("k_eff_temperatures", "K", [573.15] if len(k) == 1 else None,
                             positive=True)
    if temps is None or len(temps) != len(k) or np.any(np.diff(temps) <= 0):
        raise ConfigError(f"{table.where('k_eff_temperatures')}: expected as many rising "
                          f"temperatures as k_eff values ({len(k)})")
    values = (("k_eff_stationary_K", tuple(temps)), ("k_eff_stationary", tuple(k)),
              ("k_eff_reduction_at_15mm_s",
               table.quantity("k_eff_reduction_at_15mm_s", "dimensionless", 0.2,
                              nonnegative=True, maximum=0.9)),
              ("d_air_stationary", table.quantity("d_air_stationary", "m", positive=True)),
              ("d_air_flowing", table.quantity("d_air_flowing", "m", positive=True)))
    table.finish()
    return values


def _own_particles(entry: str, base: Path, where: str) -> tuple[str, str]:
    """(name, absolute path) of a study's own particle file ``entry`` (relative to ``base``):
    its name is the file's stem, which must not be a built-in material's; the file must give
    every one of ``PARTICLE_PROPERTIES``."""
    from granheat.materials import MATERIAL_NAME, available, read_material

    path = (base / entry).resolve()
    if not path.is_file():
        raise ConfigError(f"{where}: no material file {entry!r} (looked for {path})")
    name = path.stem
    if not MATERIAL_NAME.fullmatch(name):
        raise ConfigError(f"{where}: {entry!r}: a material file's name must be letters, "
                          "digits, '-', '_' or '.'")
    if name in available():
        raise ConfigError(f"{where}: {entry!r} has the name of the built-in material "
                          f"{name!r}; rename the file")
    mat = read_material(path)
    if mat.kind != "particles":
        raise ConfigError(f"{path}: material.kind is {mat.kind!r}; a study's particles need "
                          "kind = \"particles\"")
    missing = [k for k in PARTICLE_PROPERTIES if not mat.has(k)]
    if missing:
        raise ConfigError(f"{path}: the study needs the properties {', '.join(missing)} of "
                          "its particles (see docs/materials.md)")
    return name, str(path)


DEM_PRESETS = ("demo", "paper")


def study_from_table(top: Table, base: Path = Path(".")) -> Study:
    s = top.table("study")
    name = s.string("name", "study")
    entries = s.strings("particles")
    s.finish()
    particles, own = [], []
    for p in entries:
        if p.endswith(".toml"):
            own.append(_own_particles(p, base, s.where("particles")))
            particles.append(own[-1][0])
        elif p in PARTICLES:
            particles.append(p)
        else:
            raise ConfigError(f"{top.source}: study.particles: unknown {p!r} (known: "
                              f"{', '.join(PARTICLES)}, or the path of a material .toml file)")
    if len(set(particles)) < len(particles):
        raise ConfigError(f"{top.source}: study.particles: a name appears twice "
                          f"({', '.join(particles)})")
    particles = tuple(particles)
    m = top.table("mpr")
    sweeps = []
    for t in m.tables("sweep", []):
        sweeps.append(UserSweep(base / t.string("file"), t.choice("particles", particles),
                                t.quantity("temperature", "K", positive=True),
                                t.quantity("velocity", "m/s")))
        t.finish()
    own_names = [name for name, _ in own]
    expected = []
    table = m.table("expected", None)
    if table is not None:
        for own_name in list(table.data):
            if own_name not in own_names:
                paper = (" (the paper's particles use the paper's values)"
                         if own_name in PARTICLES else "")
                raise ConfigError(f"{table.where(own_name)}: expected values are for the "
                                  f"study's own particles ({', '.join(own_names) or 'none'})"
                                  + paper)
            expected.append((own_name, _expected_values(table.table(own_name))))
        table.finish()
    mpr = MprPlan(
        temperatures=tuple(m.quantities("temperatures", "K", positive=True)),
        velocities=tuple(m.quantities("velocities", "m/s")),
        replicates=m.integer("replicates", 3, minimum=1, maximum=20),
        noise=m.quantity("noise", "dimensionless", 0.01, positive=True, maximum=0.5),
        seed=m.integer("seed", 20240101, minimum=0, maximum=2 ** 32 - 1),
        frequencies=tuple(m.quantities("frequencies", "Hz", list(PAPER_FREQUENCIES),
                                       positive=True, min_length=3)),
        sweeps=tuple(sweeps),
        expected=tuple(expected),
    )
    m.finish()
    if any(v < 0 for v in mpr.velocities) or 0.0 not in mpr.velocities:
        raise ConfigError(f"{top.source}: mpr.velocities: expected values >= 0 including 0 "
                          "(the stationary bed is the reference of every comparison)")
    measured = {(s.particles, *condition_key(s.temperature, s.velocity)) for s in sweeps}
    for own_name in own_names:
        missing = [f"{t - 273.15:g} degC {u * 1e3:g} mm/s" for t in mpr.temperatures
                   for u in mpr.velocities
                   if (own_name, *condition_key(t, u)) not in measured]
        if missing and mpr.expected_values(own_name) is None:
            raise ConfigError(f"{top.source}: mpr.sweep: the paper has no values for "
                              f"{own_name!r} to make synthetic sweeps from; give a measured "
                              f"sweep for each condition (missing: {', '.join(missing)}), or "
                              f"the values to make them with in [mpr.expected.{own_name}]")
    d = top.table("dem")
    family = d.choice("preset", DEM_PRESETS, "paper")
    dem = DemPlan(preset=family, velocities=tuple(d.quantities("velocities", "m/s")),
                  channel=_channel(d, family))
    d.finish()
    if any(v < 0 for v in dem.velocities) or 0.0 not in dem.velocities:
        raise ConfigError(f"{top.source}: dem.velocities: expected values >= 0 including 0")
    c = top.table("conduction")
    conduction = ConductionPlan(tuple(c.quantities("temperatures", "K", positive=True)))
    c.finish()
    top.finish()
    return Study(name, particles, mpr, dem, conduction, top.source, tuple(own))


def read_study(path) -> Study:
    """Read a study TOML file (see the module docstring for its keys).

    Parameters
    ----------
    path : str or path-like
        The study file.

    Returns
    -------
    Study
        The study.

    Raises
    ------
    ConfigError
        If a key is unknown, missing or invalid, naming the file and key.
    """
    path = Path(path)
    return study_from_table(Table(load_toml(path), str(path)), path.parent)


def preset_study(name: str) -> Study:
    """A built-in study.

    Parameters
    ----------
    name : str
        ``paper`` (the paper's full study), ``quick`` (one particle type, two velocities and
        temperatures, the small DEM demo channel) or ``demo`` (the quick study at 300 degC
        only, what ``granheat demo`` runs).

    Returns
    -------
    Study
        The study.
    """
    c = 273.15
    paper = Study(
        name="paper",
        particles=PARTICLES,
        mpr=MprPlan(temperatures=(300 + c, 450 + c, 650 + c),
                    velocities=(0.0, 0.005, 0.010, 0.015)),
        dem=DemPlan("paper", (0.0, 0.005, 0.010, 0.015, 0.035)),
        conduction=ConductionPlan((300 + c, 450 + c, 650 + c)),
        source="preset paper")
    if name == "paper":
        return paper
    if name == "quick":
        return replace(paper, name="quick", particles=("hsp-40-70",),
                       mpr=replace(paper.mpr, temperatures=(300 + c, 650 + c),
                                   velocities=(0.0, 0.010), replicates=2),
                       dem=DemPlan("demo", (0.0, 0.010)),
                       conduction=ConductionPlan((300 + c, 650 + c)), source="preset quick")
    if name == "demo":
        quick = preset_study("quick")
        return replace(quick, name="demo", mpr=replace(quick.mpr, temperatures=(300 + c,)),
                       conduction=ConductionPlan((300 + c,)), source="preset demo")
    raise ConfigError(f"unknown study preset {name!r} (presets: paper, quick, demo)")


def quick_version(study: Study) -> Study:
    """The reduced version of a study that ``--quick`` runs: the first particle type, the
    stationary bed and the fastest velocity common to the MPR and DEM parts (so that Fig. 4d
    has a point), the lowest and highest temperature, and the small DEM channel.

    Parameters
    ----------
    study : Study
        The study.

    Returns
    -------
    Study
        The reduced study.
    """
    common = sorted(set(study.mpr.velocities) & set(study.dem.velocities) - {0.0})
    top = common[-1] if common else max(study.mpr.velocities)
    mpr_u = (0.0, top)
    dem_u = (0.0, top)
    temps = (min(study.mpr.temperatures), max(study.mpr.temperatures))
    if math.isclose(temps[0], temps[1]):
        temps = temps[:1]
    return replace(study, name=f"{study.name} (quick)", particles=study.particles[:1],
                   mpr=replace(study.mpr, temperatures=temps, velocities=mpr_u,
                               replicates=min(study.mpr.replicates, 2)),
                   dem=DemPlan("demo", dem_u),
                   conduction=ConductionPlan((min(study.conduction.temperatures),
                                              max(study.conduction.temperatures))))
