"""Known-answer trajectories for checking the micromechanics (public, as in freud).

:func:`lattice_flow` puts Gaussian velocities of known mean and standard deviation (each a
function of the wall distance y) on a fixed packing (e.g. an FCC lattice between walls from
:mod:`granheat.testing`), so every profile has an exact expectation: the lattice's solid
fraction and coordination, the prescribed mean and fluctuation, and P_center = 0.5 for a
symmetric distribution about zero wall-normal mean. :func:`random_walk` moves particles in a
slab by independent Gaussian steps, an exact MSD = 2 D tau along every axis.
"""

import numpy as np

from granheat.errors import ConfigError
from granheat.packing import Packing
from granheat.trajectory import Frame


def _profile(spec, y):
    """A (3,) constant or a callable y (N,) -> (N,3), evaluated at ``y``."""
    if callable(spec):
        return np.asarray(spec(y), float).reshape(len(y), 3)
    return np.broadcast_to(np.asarray(spec, float), (len(y), 3))


def lattice_flow(packing: Packing, n_frames: int, *, mean=(0.0, 0.0, 0.0),
                 std=(0.0, 0.0, 0.0), angular_std: float = 0.0, dt: float = 1e-3,
                 seed: int = 0, wall: int = 0, advect: bool = False):
    """Frames of ``packing`` with lab-axis velocities ~ N(mean(y), std(y)) [m/s], y the
    distance from ``packing.walls[wall]`` [m]; angular velocities N(0, ``angular_std``)
    [rad/s] per component; frames ``dt`` [s] apart. The centres are fixed, or with
    ``advect`` carried by the mean velocity (wrapped into the box on periodic axes; a plug
    flow along a periodic axis keeps the packing), so that the particles' transit
    velocities between frames equal the mean."""
    if n_frames < 1:
        raise ConfigError("lattice_flow: need at least one frame")
    rng = np.random.default_rng(seed)
    n = packing.n
    if packing.walls:
        w = packing.walls[wall]
        y = w.normal * (packing.centres[:, w.axis] - w.position)
    else:
        y = np.zeros(n)
    mu, sigma = _profile(mean, y), _profile(std, y)
    ids = np.arange(1, n + 1) if packing.ids is None else np.asarray(packing.ids)
    box = np.stack([packing.lo, packing.hi])
    frames = []
    periodic = np.asarray(packing.periodic, bool)
    for k in range(n_frames):
        v = mu + sigma * rng.standard_normal((n, 3))
        omega = angular_std * rng.standard_normal((n, 3))
        x = np.array(packing.centres, float)
        if advect:
            x = x + mu * k * dt
            x = np.where(periodic, box[0] + np.mod(x - box[0], box[1] - box[0]), x)
        frames.append(Frame(time=k * dt, step=k, ids=ids, types=np.ones(n, np.int32),
                            positions=x, velocities=v,
                            radii=np.array(packing.radii), box=box,
                            periodic=np.array(packing.periodic), angular_velocities=omega))
    return frames


def random_walk(n: int, n_frames: int, *, diffusivity: float, dt: float, radius: float,
                box=((0.0, 0.0, 0.0), (0.01, 0.01, 0.01)), seed: int = 0):
    """``n`` point-like particles of ``radius`` [m] (overlaps allowed) in ``box`` [m],
    walls across y, each step a Gaussian displacement of variance 2 ``diffusivity`` [m2/s]
    x ``dt`` [s] per axis (no reflection: the MSD stays exactly 2 D tau)."""
    rng = np.random.default_rng(seed)
    box = np.asarray(box, float)
    x = box[0] + rng.uniform(0.0, 1.0, (n, 3)) * (box[1] - box[0])
    step = np.sqrt(2.0 * diffusivity * dt)
    frames = []
    for k in range(n_frames):
        frames.append(Frame(time=k * dt, step=k, ids=np.arange(1, n + 1),
                            types=np.ones(n, np.int32), positions=x.copy(), velocities=None,
                            radii=np.full(n, radius), box=box,
                            periodic=np.array([True, False, True])))
        x = x + step * rng.standard_normal((n, 3))
    return frames
