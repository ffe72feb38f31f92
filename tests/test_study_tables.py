"""The condition key of the study's tables (:mod:`granheat.study.tables`)."""

import math

from granheat.study.tables import condition_key, temperature_key, velocity_key


def test_a_condition_and_its_csv_text_read_back_have_one_key():
    """A temperature and velocity match their own CSV text read back and a value
    computed a float's rounding away (0.1 * 3 / 20 is 0.015000000000000003), and two
    conditions a millikelvin or a micrometre per second apart do not."""
    t, u = 273.15 + 300.0, 0.1 * 3 / 20
    assert condition_key(float(repr(t)), float(repr(u))) == condition_key(573.15, 0.015)
    assert condition_key(t, u) == (573.15, 0.015)
    assert condition_key(t + 1e-3, u) != condition_key(t, u)
    assert condition_key(t, u + 1e-6) != condition_key(t, u)
    assert velocity_key(u) == condition_key(t, u)[1]
    assert temperature_key(t) == condition_key(t, u)[0]
    assert temperature_key(t + 2e-4) == temperature_key(t)  # within the key's 1 mK
    assert math.isnan(velocity_key(math.nan))
