"""The control laws of a channel's flow, numbers only: the conveyor speed of the outlet,
the integral part of a flow-periodic channel's body force and its axial stress target,
each stepped once a window from the measured bed velocity, and the test that the flow is
steady. The LAMMPS commands that apply them are :mod:`granheat.dem.deck`'s."""

import math

import numpy as np

from granheat.dem.contact import GRAVITY

SERVO_DAMPING = 0.5  # fraction of the measured offset the integral step removes [-]
#: exponent of the stress servo's step [-]: the walls' normal stress lags the axial stress
#: the barostat sets
STRESS_DAMPING = 0.25


def conveyor_update(speed: float, target: float, measured: float) -> float:
    """Next conveyor speed: a damped multiplicative integral step towards the target.

    The step is the square root of the ratio ``target / measured``, limited to x0.8-x1.25
    (x1.25 without a positive measured velocity), and the speed to 0.5-3 U (a frictional
    column can hang above the conveyor and lag behind it).

    Parameters
    ----------
    speed : float
        Current conveyor speed [m/s].
    target : float
        The bed velocity U the flow is held at [m/s].
    measured : float
        The bed velocity of the last window [m/s].

    Returns
    -------
    float
        The next conveyor speed [m/s].
    """
    if not measured > 0:
        ratio = 1.25
    else:
        ratio = min(max(math.sqrt(target / measured), 0.8), 1.25)
    return min(max(speed * ratio, 0.5 * target), 3.0 * target)


def drive_update(base: float, gain: float, target: float, measured: float) -> float:
    """Next integral part of the body-force drive of a flow-periodic channel.

    With a proportional servo of gain K the steady velocity sits at
    U + (base - g_fric) / K, so the step ``-SERVO_DAMPING K (measured - target)`` moves
    ``base`` towards the friction's g_fric; kept within 0-10 g. A window without a
    measured velocity (NaN) leaves it.

    Parameters
    ----------
    base : float
        Current integral part [m/s2].
    gain : float
        Proportional gain K of the servo [1/s] (:func:`granheat.dem.deck.servo_gain`).
    target : float
        The bed velocity U the flow is held at [m/s].
    measured : float
        The bed velocity of the last window [m/s].

    Returns
    -------
    float
        The next integral part [m/s2].
    """
    if not math.isfinite(measured):
        return base
    step = base - SERVO_DAMPING * gain * (measured - target)
    return min(max(step, 0.0), 10.0 * GRAVITY)


def carried(base: float, gain: float, target: float, measured: float) -> float:
    """The acceleration the walls' friction carried over a window: the mean of
    g_eff = base - K (v_down - U) over it (g_eff is linear in v_down, so the window mean
    is exact).

    Parameters
    ----------
    base : float
        Integral part of the drive over the window [m/s2].
    gain : float
        Proportional gain K of the servo [1/s].
    target : float
        The bed velocity U the flow is held at [m/s].
    measured : float
        The window's mean bed velocity [m/s].

    Returns
    -------
    float
        The acceleration carried [m/s2]; NaN without a measured velocity.
    """
    return base - gain * (measured - target)


def stress_update(target: float, carried_: float, moving: bool) -> float:
    """Next axial stress target of a flow-periodic channel, so that its walls come to
    carry the bed's weight.

    The walls' friction grows with their normal stress, which follows the axial one, so
    the target is scaled by (g / carried) ** STRESS_DAMPING, the ratio kept within 0.5-2.
    A jammed bed (``moving`` False) has a static friction, not what sliding walls carry:
    the target is then held while the walls carry at most g and lowered by 20 % while
    they carry more (they hold more than the weight).

    Parameters
    ----------
    target : float
        Current axial stress target [Pa].
    carried_ : float
        Acceleration the walls' friction carried per unit mass over the last window
        [m/s2] (:func:`carried`).
    moving : bool
        Whether the bed moved at half of U or more over the window.

    Returns
    -------
    float
        The next axial stress target [Pa]; ``target`` where ``carried_`` is NaN.
    """
    ratio = carried_ / GRAVITY
    if not math.isfinite(ratio):
        return target
    if not moving:
        return 0.8 * target if ratio > 1.0 else target
    return target * min(max(ratio, 0.5), 2.0) ** -STRESS_DAMPING


def _drift(values) -> tuple[float, float]:
    """(|mean of the second half - mean of the first|, the standard error of that
    difference from the scatter within each half, pooled) of a window of block values."""
    u = np.asarray(values, float)
    half = len(u) // 2
    first, second = u[:half], u[half:]
    pooled = ((len(first) - 1) * np.var(first, ddof=1) +
              (len(second) - 1) * np.var(second, ddof=1)) / (len(u) - 2)
    return abs(second.mean() - first.mean()), math.sqrt(pooled * (1 / len(first) +
                                                                  1 / len(second)))


def steady(blocks, target: float, tolerance: float,
           packing_tolerance: float | None = None) -> bool:
    """Stationarity test of the flow over a window of blocks.

    The window's mean velocity is within ``tolerance`` of ``target``, and the means of
    its first and second halves differ by less than twice their noise plus ``tolerance``
    times the target (no drift). The noise is the standard error of that difference from
    the scatter within each half (pooled), so that a drift does not widen its own
    allowance. With ``packing_tolerance`` the measurement section's solid fraction must
    not drift either: its halves may differ by twice their noise plus that much (a bed
    still compacting under the flow has a steady velocity long before a steady packing).

    Parameters
    ----------
    blocks : sequence of dict
        The window's blocks (at least 4), each with ``velocity`` [m/s] (and
        ``solid_fraction`` [-] for the packing test).
    target : float
        The velocity the flow is held at [m/s].
    tolerance : float
        Relative tolerance [-] of the mean and of the drift.
    packing_tolerance : float, optional
        Drift [-] of the solid fraction allowed beyond its noise; None: not tested.

    Returns
    -------
    bool
        Whether the window is steady.
    """
    u = np.array([b["velocity"] for b in blocks])
    drift, noise = _drift(u)
    if not (abs(u.mean() / target - 1) < tolerance and drift < 2 * noise + tolerance * target):
        return False
    if packing_tolerance is None:
        return True
    drift, noise = _drift([b["solid_fraction"] for b in blocks])
    return bool(drift < 2 * noise + packing_tolerance)
