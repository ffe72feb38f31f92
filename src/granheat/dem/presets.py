"""Ready-made DEM recipes: the demo channel, the paper's channels and a stationary bed.

Presets are plain data in the TOML layout, read by the same validator as a user's file
(``granheat dem preset NAME`` prints one as TOML to start from).
"""

import math

from granheat.dem import deck
from granheat.dem.recipe import Recipe, recipe_from_dict
from granheat.errors import ConfigError

#: Throughput assumed by :func:`~granheat.dem.estimate_run_time` [atom-steps/s per rank]: what
#: the paper's 49 010-sphere channel reached while flowing, on 2 load-balanced ranks of the
#: development machine (3.1e6 in all; 2.0e6 on one rank). Small channels and beds run faster per
#: atom (benchmarks/bench_dem.py, the 240 GPa run), so the estimate is pessimistic for them.
#: See docs/performance.md.
ATOM_STEPS_PER_SECOND = 1.5e6

_PAPER_SAMPLING = {"block_time": 0.1, "window": 6, "max_transient_time": 10.0,
                   "frames": 50, "interval": 0.02, "checkpoint_frames": 5}

def _paper_channel(material: str) -> dict:
    """The paper's channel (Fig. 3a, Table I): 15 x 15 D_p between walls, at 10 mm/s."""
    return {"kind": "channel", "seed": 1, "particles": {"material": material},
            "geometry": {"width_dp": 15, "depth_dp": 15, "height_dp": 190, "spanwise": "walls"},
            "flow": {"velocity": "10 mm/s"}, "sampling": _PAPER_SAMPLING}


#: The preset recipes by name, in the layout of a recipe file (:func:`~granheat.dem.preset`
#: reads one into a :class:`~granheat.dem.Recipe`).
PRESETS = {
    "demo": {
        "kind": "channel", "seed": 1,
        "particles": {"material": "hsp-40-70"},
        "geometry": {"width_dp": 6, "depth_dp": 6, "height_dp": 20, "spanwise": "periodic"},
        "stiffness": {"modulus_factor": 1e-5},
        "flow": {"velocity": "20 mm/s"},
        "sampling": {"block_time": 0.04, "window": 4, "max_transient_time": 1.0,
                     "frames": 10, "interval": 0.01, "checkpoint_frames": 5},
    },
    "paper-hsp-40-70": _paper_channel("hsp-40-70"),
    "paper-cp-40-100": _paper_channel("cp-40-100"),
    "bed-hsp-40-70": {
        "kind": "bed", "seed": 1,
        "particles": {"material": "hsp-40-70"},
        "geometry": {"width_dp": 15, "depth_dp": 15, "height_dp": 30, "spanwise": "periodic"},
        "sampling": {"frames": 1, "interval": 0.001, "checkpoint_frames": 1},
    },
}


def preset(name: str, velocity: float | None = None) -> Recipe:
    """The preset recipe ``name`` (one of :data:`~granheat.dem.presets.PRESETS`).

    Parameters
    ----------
    name : str
        The preset's name.
    velocity : float, optional
        A channel's target U [m/s], overriding the preset's.

    Returns
    -------
    Recipe
        The recipe.

    Raises
    ------
    ConfigError
        If no preset has that name, or a velocity is given for a bed.
    """
    if name not in PRESETS:
        raise ConfigError(f"unknown DEM preset {name!r} (known: {', '.join(PRESETS)})")
    data = {key: (dict(value) if isinstance(value, dict) else value)
            for key, value in PRESETS[name].items()}
    if velocity is not None:
        if "flow" not in data:
            raise ConfigError(f"preset {name!r} is a stationary bed: it takes no velocity")
        data["flow"]["velocity"] = velocity
    return recipe_from_dict(data, name=name)


def estimated_steps(recipe: Recipe, forked: bool = False) -> int:
    """Rough number of time steps of a whole run: settling taken as the free fall from the
    fill lattice plus 0.05 s, the transient as the two windows of flow blocks that the
    steadiness test needs at the least, a stopped channel's coming to rest as 0.05 s, then
    sampling. ``forked``: a stopped channel forked from a finished flowing run
    (:func:`granheat.dem.run.fork_stopped`), which only comes to rest and samples."""
    pl = deck.plan(recipe)
    s = recipe.sampling
    seconds = s.frames * s.interval + (0.05 if recipe.flow and recipe.flow.stop else 0.0)
    if not forked:
        seconds += math.sqrt(2 * pl.box_top / 9.81) + 0.05
        if recipe.kind == "channel":
            seconds += 2 * s.block_time * s.window
    return round(seconds / pl.timestep)


#: The fewest particles per MPI rank at which a run is assumed to go faster with more ranks:
#: LAMMPS's granular chute benchmark (32 000 spheres) ran at 86 % parallel efficiency on 4
#: ranks (8 000 each), as granheat's paper channel did on 2 (24 700 each); below that no
#: measurement here backs a speed-up. See docs/performance.md, "On a cluster".
MIN_ATOMS_PER_RANK = 8000


def useful_ranks(recipe: Recipe, ranks: int) -> int:
    """The ranks of ``ranks`` that the estimate lets speed a run up: at most one per
    :data:`MIN_ATOMS_PER_RANK` particles, at least 1."""
    return max(1, min(ranks, deck.plan(recipe).n_particles // MIN_ATOMS_PER_RANK))


def estimate_run_time(recipe: Recipe, ranks: int = 1,
                      atom_steps_per_second: float = ATOM_STEPS_PER_SECOND,
                      steps: int | None = None) -> float:
    """Rough wall time of a run: particles x steps / throughput.

    Parameters
    ----------
    recipe : Recipe
        The run.
    ranks : int, optional
        MPI ranks.
    atom_steps_per_second : float, optional
        Throughput of one rank [particle time steps/s].
    steps : int, optional
        Time steps; None takes the whole run (:func:`~granheat.dem.presets.estimated_steps`).

    Returns
    -------
    float
        The wall time [s].
    """
    steps = estimated_steps(recipe) if steps is None else steps
    return deck.plan(recipe).n_particles * steps / (atom_steps_per_second * ranks)
