"""A confidence interval for a median over samples that come in groups.

The held-out optimality gap is nearly the same on every frame of one
trajectory (docs/training.md, "How many states the held-out gap rests on"),
so 256 sampled states of 25 held-out trajectories carry about as much
information as 25 numbers. Resampling states would make the interval far too
narrow; the cluster (case-resampling) bootstrap resamples whole groups instead
(Davison & Hinkley 1997, "Bootstrap Methods and their Application", sec. 3.8):
draw as many groups as there are, with replacement, pool their samples, take
the median; the interval is the central `level` of those medians (the
percentile method).
"""
import numpy as np


def median_interval(values, groups, resamples=2000, level=0.9, seed=0):
    """(low, high): the percentile-bootstrap interval of the median of `values`,
    resampling by the labels in `groups` (one per value, any hashable)."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return (float("nan"), float("nan"))
    labels = list(dict.fromkeys(groups))
    members = [values[[i for i, g in enumerate(groups) if g == label]] for label in labels]
    rng = np.random.default_rng(seed)
    medians = np.empty(resamples)
    for r in range(resamples):
        drawn = rng.integers(len(members), size=len(members))
        medians[r] = np.median(np.concatenate([members[k] for k in drawn]))
    tail = 100.0 * (1.0 - level) / 2.0
    return (float(np.percentile(medians, tail)), float(np.percentile(medians, 100.0 - tail)))
