"""srmt_fleet.stats: the C++ statistics (env_server/eval/stats.hpp) the Python summaries use."""
import math

from srmt_fleet import stats


def test_wilson_interval_of_k_of_n():
    lo, hi = stats.wilson95(9, 10)
    assert abs(lo - 0.59585) < 1e-4 and abs(hi - 0.98212) < 1e-4
    assert stats.wilson95(0, 10)[0] == 0.0 and stats.wilson95(10, 10)[1] == 1.0


def test_k_of_n_counts_none_and_nan_as_failures():
    c = stats.k_of_n([1.0, 0.95, 0.2, None, float("nan")], threshold=0.95)
    assert (c.k, c.n) == (2, 5)
    assert 0.0 <= c.lo < 0.4 < c.hi <= 1.0
    assert str(c) == f"2/5 [{c.lo:.2f}, {c.hi:.2f}]"


def test_bounded_mean_stays_in_the_samples_range():
    m = stats.bounded_mean([1.0, 1.0, 0.0])  # a t-interval: 0.667 +- 1.434
    assert abs(m.mean - 2 / 3) < 1e-12 and (m.lo, m.hi) == (0.0, 1.0) and m.n == 3
    assert stats.bounded_mean([0.5, None]).format() == "0.500 (1 seed)"
    assert stats.bounded_mean([]).format() == "-"
    assert stats.bounded_mean([0.2, 0.4, 0.6, 0.8]) == stats.bounded_mean([0.2, 0.4, 0.6, 0.8])


def test_t_interval_and_paired_difference():
    m = stats.mean_ci([1, 2, 3, 4])
    assert abs(m.mean - 2.5) < 1e-12 and abs(m.ci95 - 2.05397) < 1e-4
    assert stats.mean_ci([3.0]).ci95 is None
    d = stats.paired_difference([2.0, 3.0, 5.0], [1.0, 1.0, 1.0])
    assert abs(d.mean - 7 / 3) < 1e-12 and d.n == 3
    assert d.format(signed=True).startswith("+2.333 ± ")
    assert math.isclose(stats._c.student_t95(3), 3.182)
