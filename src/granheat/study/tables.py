"""How the study's tables match their rows: one key per condition.

A condition of the study is a particle type at a temperature [K] and a bed velocity [m/s]
(a DEM case has a velocity only). The steps and the claims match rows of different tables
(the campaign's summary, fig4d.csv, readings.csv, mpr_view.csv, the study's own sweeps)
by condition; the numbers come from a float or from the text of a CSV cell read back, so
they are matched rounded: temperatures to :data:`TEMPERATURE_DECIMALS` decimals (1 mK),
velocities to :data:`VELOCITY_DECIMALS` (1 µm/s). That is finer than any step between two
conditions of a study and far coarser than a number's rounding error in a CSV written with
its shortest repr and read back.
"""

#: decimals of a temperature [K] in a condition key (1 mK)
TEMPERATURE_DECIMALS = 3
#: decimals of a velocity [m/s] in a condition key (1 µm/s)
VELOCITY_DECIMALS = 6


def temperature_key(temperature: float) -> float:
    """The temperature [K] of a condition as it is matched: rounded to
    :data:`TEMPERATURE_DECIMALS` decimals (NaN stays NaN)."""
    return round(float(temperature), TEMPERATURE_DECIMALS)


def velocity_key(velocity: float) -> float:
    """The velocity [m/s] of a condition as it is matched: rounded to
    :data:`VELOCITY_DECIMALS` decimals (NaN stays NaN)."""
    return round(float(velocity), VELOCITY_DECIMALS)


def condition_key(temperature: float, velocity: float) -> tuple[float, float]:
    """The (temperature [K], velocity [m/s]) of a condition as it is matched: rounded to
    :data:`TEMPERATURE_DECIMALS` and :data:`VELOCITY_DECIMALS` decimals (a key of a table's
    rows is ``(particles, *condition_key(T, U))``)."""
    return temperature_key(temperature), velocity_key(velocity)
