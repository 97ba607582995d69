"""The statistics of a time comparison: are NEW's repeats slower than BASE's, and by how much?

Times are measurements: two runs of the same code differ. A time is judged only with at least
:data:`MIN_REPEATS` repeats on each side, and then by two numbers (docs/protocol.md, "Times"):

- the **factor** ``median(NEW) / median(BASE)`` with a 95 % bootstrap interval (percentile
  interval of the ratio of medians over :data:`RESAMPLES` resamples of each side, seeded, so a
  comparison repeats exactly);
- a one-sided **Mann-Whitney U** test in the direction of the change, as asv does (exact for
  small samples without ties). With 3 repeats a side its smallest p-value is 1/20 = 0.05: only
  a complete separation of the two samples can be significant at :data:`ALPHA`.

A change is a verdict (``worse`` / ``better``) when the factor is beyond the threshold, the test
is significant and the interval excludes 1; otherwise it is ``noisy`` and changes nothing.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["MIN_REPEATS", "ALPHA", "RESAMPLES", "TimeVerdict", "judge_times"]

#: Repeats a side below which a time is never judged.
MIN_REPEATS = 3
#: Significance level of the one-sided Mann-Whitney U test.
ALPHA = 0.05
#: Bootstrap resamples of the factor's interval.
RESAMPLES = 2000


@dataclasses.dataclass(frozen=True)
class TimeVerdict:
    """``mark`` is ``worse``, ``better`` or ``noisy``; ``factor`` the ratio of medians
    NEW / BASE, ``low``/``high`` its 95 % interval (NaN when not computed), ``p`` the one-sided
    Mann-Whitney p-value (NaN when not computed)."""

    mark: str
    factor: float
    low: float = math.nan
    high: float = math.nan
    p: float = math.nan
    n_base: int = 0
    n_new: int = 0

    def note(self) -> str:
        """``95% CI 1.31-1.80, Mann-Whitney p=0.05, 3 vs 3 repeats`` (or why it was not
        judged): what goes beside the factor."""
        if math.isnan(self.p):
            return (f"{self.n_base} vs {self.n_new} repeats ({MIN_REPEATS} a side needed): "
                    "not judged")
        return (f"95% CI {self.low:.2f}-{self.high:.2f}, Mann-Whitney p={self.p:.3g}, "
                f"{self.n_base} vs {self.n_new} repeats")


def _median_ratio_interval(base: np.ndarray, new: np.ndarray, seed: int = 0):
    """95 % percentile bootstrap interval of median(new) / median(base)."""
    rng = np.random.default_rng(seed)
    b = np.median(rng.choice(base, size=(RESAMPLES, len(base))), axis=1)
    n = np.median(rng.choice(new, size=(RESAMPLES, len(new))), axis=1)
    ratios = n / b
    return float(np.percentile(ratios, 2.5)), float(np.percentile(ratios, 97.5))


def _one_sided_p(base: np.ndarray, new: np.ndarray, slower: bool) -> float:
    """p-value of "NEW is slower" (``slower``) or "NEW is faster" (Mann-Whitney U)."""
    from scipy.stats import mannwhitneyu  # start-up cost: only a comparison of repeats needs it

    ties = len(np.unique(np.concatenate([base, new]))) < len(base) + len(new)
    result = mannwhitneyu(new, base, alternative="greater" if slower else "less",
                          method="asymptotic" if ties else "exact")
    return float(result.pvalue)


def judge_times(base, new, factor_threshold: float) -> TimeVerdict | None:
    """The verdict on two samples of a time (positive, finite values), or None when the factor
    of the medians does not exceed ``1 + factor_threshold`` (nor its inverse).

    Parameters
    ----------
    base, new : sequence of float
        The repeats of BASE and of NEW.
    factor_threshold : float
        Relative change that counts (0.1: 10 % slower or faster).
    """
    b = np.asarray(list(base), dtype=float)
    n = np.asarray(list(new), dtype=float)
    if not len(b) or not len(n) or np.median(b) <= 0:
        return None
    factor = float(np.median(n) / np.median(b))
    limit = 1.0 + float(factor_threshold)
    if 1.0 / limit <= factor <= limit:
        return None
    if len(b) < MIN_REPEATS or len(n) < MIN_REPEATS:
        return TimeVerdict("noisy", factor, n_base=len(b), n_new=len(n))
    slower = factor > 1.0
    low, high = _median_ratio_interval(b, n)
    p = _one_sided_p(b, n, slower)
    significant = p <= ALPHA and (low > 1.0 if slower else high < 1.0)
    mark = ("worse" if slower else "better") if significant else "noisy"
    return TimeVerdict(mark, factor, low, high, p, len(b), len(n))
