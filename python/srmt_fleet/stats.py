"""The tables' statistics, from the C++ module that srmt_eval and the LMAPF suite use
(env_server/eval/stats.hpp), so that every table in the project computes its intervals one way.

    from srmt_fleet import stats
    stats.k_of_n([1.0, 0.97, 0.0], threshold=0.95)   # SuccessCount(k=2, n=3, lo=0.21, hi=0.94)
    stats.bounded_mean([1.0, 1.0, 0.0])              # MeanInterval(mean=0.667, lo=0.0, hi=1.0)

- success over seeds: k of n with the 95% Wilson interval (always in [0, 1]);
- the mean of a bounded metric over few seeds: the 95% percentile-bootstrap interval (within
  the samples' range; deterministic);
- many samples (instances, episodes): the mean with its 95% Student-t half-width;
- paired differences: the mean difference with its t half-width.
"""
from typing import NamedTuple, Optional, Sequence

from ._core import stats as _c


class SuccessCount(NamedTuple):
    k: int
    n: int
    lo: float
    hi: float

    def __str__(self):
        return f"{self.k}/{self.n} [{self.lo:.2f}, {self.hi:.2f}]"


class MeanInterval(NamedTuple):
    mean: float
    lo: float
    hi: float
    n: int

    def format(self, digits=3):
        if self.n == 0:
            return "-"
        if self.n == 1:
            return f"{self.mean:.{digits}f} (1 seed)"
        return f"{self.mean:.{digits}f} [{self.lo:.{digits}f}, {self.hi:.{digits}f}]"

    def __str__(self):
        return self.format()


class MeanCi(NamedTuple):
    mean: float
    ci95: Optional[float]  # half-width; None for fewer than two samples
    n: int

    def format(self, digits=3, signed=False):
        sign = "+" if signed else ""
        if self.n == 0:
            return "-"
        text = f"{self.mean:{sign}.{digits}f}"
        return text + (f" ± {self.ci95:.{digits}f}" if self.ci95 is not None else "")

    def __str__(self):
        return self.format()


def _finite(xs):
    return [float(x) for x in xs if x is not None and x == x and abs(x) != float("inf")]


def wilson95(k: int, n: int):
    """The 95% Wilson score interval (lo, hi) of k successes in n trials."""
    return _c.wilson95(k, n)


def k_of_n(samples: Sequence[float], threshold: float) -> SuccessCount:
    """How many samples reach `threshold` (None and NaN count as failures), with Wilson's interval."""
    xs = [float("nan") if x is None else float(x) for x in samples]
    return SuccessCount(*_c.count_successes(xs, threshold))


def bounded_mean(samples: Sequence[float], resamples: int = 10000) -> MeanInterval:
    """Mean and 95% percentile-bootstrap interval of the finite samples (None/NaN dropped)."""
    xs = _finite(samples)
    if not xs:
        return MeanInterval(float("nan"), float("nan"), float("nan"), 0)
    mean, lo, hi = _c.bootstrap_mean95(xs, resamples)
    return MeanInterval(mean, lo, hi, len(xs))


def mean_ci(samples: Sequence[float]) -> MeanCi:
    """Mean and 95% Student-t half-width of the finite samples (None/NaN dropped)."""
    xs = _finite(samples)
    if not xs:
        return MeanCi(float("nan"), None, 0)
    mean, ci = _c.mean_ci95(xs)
    return MeanCi(mean, ci, len(xs))


def paired_difference(a: Sequence[float], b: Sequence[float]) -> MeanCi:
    """Mean of a[i] - b[i] with its 95% t half-width (a and b of equal length)."""
    mean, ci = _c.paired_difference95([float(x) for x in a], [float(x) for x in b])
    return MeanCi(mean, ci, len(a))
