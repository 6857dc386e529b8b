"""The cluster bootstrap of a median (impulse.bootstrap), as heldout_gap
--bootstrap uses it over trajectories."""
import numpy as np
import pytest

from impulse.bootstrap import median_interval


def test_whole_groups_are_resampled():
    # Two trajectories, each with one value on every state: the medians of the
    # resamples are 1 (a, a), 1.5 (a, b) and 2 (b, b), so the 90 % interval spans 1 to 2.
    values = [1.0] * 10 + [2.0] * 10
    groups = ["a"] * 10 + ["b"] * 10
    assert median_interval(values, groups, resamples=400) == (1.0, 2.0)


def test_groups_widen_the_interval_against_independent_states():
    rng = np.random.default_rng(3)
    centres = rng.uniform(0.0, 1.0, size=20)
    values = np.repeat(centres, 30) + rng.normal(0.0, 0.01, size=600)
    groups = np.repeat(np.arange(20), 30).tolist()
    low, high = median_interval(values, groups)
    alone_low, alone_high = median_interval(values, list(range(600)))
    assert low < np.median(values) < high
    assert alone_low <= np.median(values) <= alone_high
    assert high - low > 3.0 * (alone_high - alone_low) > 0.0


def test_no_values_give_no_interval():
    assert all(np.isnan(median_interval([], [])))


@pytest.mark.parametrize("level", [0.5, 0.9])
def test_the_interval_grows_with_the_level(level):
    rng = np.random.default_rng(1)
    values = rng.normal(size=50)
    low, high = median_interval(values, list(range(50)), level=level)
    wide_low, wide_high = median_interval(values, list(range(50)), level=0.99)
    assert wide_low <= low < high <= wide_high
