"""report.md's speed ratio of the best network setting against the fastest
classical (ie, ie-qn) setting of equal or lower error, on hand-made points."""
import math

from impulse.report import neural_speedup


def entry(family, ms, gap):
    return {"name": family, "family": family, "ms_per_step": {"median": ms}, "optimality_gap": {"median": gap}}


def summary(**points):
    return {"steppers": {lab: entry(*p) for lab, p in points.items()}}


def test_the_fastest_as_accurate_classical_setting_sets_the_ratio():
    s = summary(ie=("ie", 10.0, 0.0), qn1=("ie-qn", 1.0, 0.3), qn5=("ie-qn", 2.0, 0.05),
                net=("momentum-gnn", 0.5, 0.1), refined=("momentum-gnn", 0.8, 0.04),
                constrained=("ie-constrained", 0.1, 0.0))
    lab, classical, ratio = neural_speedup(s, "optimality_gap", "median")
    # net (gap 0.1): qn5 is the fastest at <= 0.1, 2.0 / 0.5 = 4; refined (0.04): only ie, 10 / 0.8 = 12.5.
    assert (lab, classical) == ("refined", "ie")
    assert math.isclose(ratio, 12.5)


def test_a_slower_network_has_a_ratio_below_one():
    s = summary(qn=("ie-qn", 1.0, 0.01), net=("mgn", 4.0, 0.5))
    assert neural_speedup(s, "optimality_gap", "median") == ("net", "qn", 0.25)


def test_a_network_more_accurate_than_every_classical_setting_has_no_partner():
    s = summary(qn=("ie-qn", 1.0, 0.2), net=("momentum-gnn", 4.0, 0.1))
    assert neural_speedup(s, "optimality_gap", "median") == ("net", None, math.inf)


def test_no_network_setting_gives_none():
    assert neural_speedup(summary(qn=("ie-qn", 1.0, 0.2)), "optimality_gap", "median") is None


def test_no_classical_value_gives_none():
    # cloth in free fall: IE's step is the momentum step, so ie's gap is undefined (None).
    s = summary(ie=("ie", 10.0, None), net=("mgn", 4.0, 1.0))
    assert neural_speedup(s, "optimality_gap", "median") is None
