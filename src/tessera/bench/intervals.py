"""Confidence intervals across repeated rounds: pure functions, no GL, no numpy.

`tessera bench --repeat N` measures every configuration N times; each round gives one number per
configuration (its median frame time). Frame times *within* a round are autocorrelated (the camera
moves smoothly, caches stay warm, a background job lasts many frames), so they are not
independent samples and a CI computed from them would be far too narrow. The rounds are the
independent unit: every interval here is computed from one value per round.

Both intervals are distribution-free (no normality assumed; frame times are skewed):

* **Median of the rounds** — the order-statistic interval [x_(k), x_(n+1-k)] of the sorted round
  values. The true median lies below x_(k) only if at most k-1 of the n rounds fall below it, a
  Binomial(n, 1/2) event, so the interval's confidence is exactly 1 - 2 P(B <= k-1). The largest
  k that reaches the asked level is used. With fewer than 6 rounds no k reaches 95 %: the widest
  interval, min..max, is then reported with the confidence it really has (5 rounds: 93.75 %,
  4: 87.5 %, 3: 75 %), never labelled 95 %.

* **Ratio of two runs** (`tessera compare`) — Hodges-Lehmann on the logarithms: every pairwise
  difference log(b_j) - log(a_i) of the two runs' round values, their median as the estimate of
  the log ratio, and Lehmann's interval [d_(k), d_(nm+1-k)] from the exact null distribution of
  the Mann-Whitney count U (the true shift lies below d_(k) only if U <= k-1), so its confidence
  is 1 - 2 P(U <= k-1). It assumes the two runs differ by a factor (a shift of the logs), which
  is what a faster GPU, driver or commit does to frame times. The interval excludes 1 exactly
  when a two-sided Mann-Whitney test rejects "no difference" at that level. With 5 rounds each
  the 95 % interval is [d_(3), d_(23)] of the 25 differences (96.8 %); with fewer than 4 rounds
  each no difference can ever be significant at 95 %, and `compare` says so instead.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

LEVEL = 0.95
# Beyond this many (n x m) pairs the exact Mann-Whitney count table grows large; the normal
# approximation to U (with continuity correction) is then within a rank of the exact bound.
EXACT_PAIRS_LIMIT = 2500


@dataclass(frozen=True)
class Interval:
    low: float
    high: float
    level: float  # the confidence the interval really has (may be below the level asked for)
    method: str


@dataclass(frozen=True)
class RatioEstimate:
    """b / a: below 1 means b is faster (takes less time per frame)."""

    ratio: float
    interval: Interval | None  # None: too few rounds for the asked level

    @property
    def significant(self) -> bool:
        return self.interval is not None and (self.interval.high < 1.0 or self.interval.low > 1.0)


def median(values: Sequence[float]) -> float:
    assert values, "median of no values"
    ordered = sorted(values)
    middle = len(ordered) // 2
    return ordered[middle] if len(ordered) % 2 else 0.5 * (ordered[middle - 1] + ordered[middle])


def coefficient_of_variation(values: Sequence[float]) -> float | None:
    """Sample standard deviation / mean of the round values; None for a single round."""
    if len(values) < 2:
        return None
    centre = math.fsum(values) / len(values)
    if centre <= 0.0:
        return None
    spread = math.sqrt(math.fsum((v - centre) ** 2 for v in values) / (len(values) - 1))
    return spread / centre


def binomial_cdf_half(k: int, n: int) -> float:
    """P(B <= k) for B ~ Binomial(n, 1/2)."""
    if k < 0:
        return 0.0
    return math.fsum(math.comb(n, i) for i in range(min(k, n) + 1)) / 2.0 ** n


def median_interval(values: Sequence[float], level: float = LEVEL) -> Interval | None:
    """Distribution-free CI of the median of `values` (one per round); None for one round."""
    n = len(values)
    if n < 2:
        return None
    ordered = sorted(values)
    k = _widest_rank_reaching(lambda rank: binomial_cdf_half(rank - 1, n), level, n // 2)
    if k is None:
        k = 1  # min..max: the most confidence n rounds can give; its real level is reported
    return Interval(ordered[k - 1], ordered[n - k], 1.0 - 2.0 * binomial_cdf_half(k - 1, n), "order-statistics")


def _widest_rank_reaching(tail, level: float, max_rank: int) -> int | None:
    """The largest rank k in 1..max_rank with 2 * tail(k) <= 1 - level (tail grows with k)."""
    alpha = 1.0 - level
    best = None
    for k in range(1, max_rank + 1):
        if 2.0 * tail(k) <= alpha + 1e-12:
            best = k
        else:
            break
    return best


@lru_cache(maxsize=64)
def mann_whitney_counts(n: int, m: int) -> tuple[int, ...]:
    """counts[u] = arrangements of n a's and m b's with exactly u (a, b) pairs where b precedes a.

    Built by the recurrence on the last element of the sequence: it is an a (which has all m b's
    before it, adding m) or a b (adding nothing). Their sum is C(n + m, n)."""
    table = [[None] * (m + 1) for _ in range(n + 1)]
    for i in range(n + 1):
        for j in range(m + 1):
            if i == 0 or j == 0:
                table[i][j] = [1]
                continue
            with_a = [0] * j + table[i - 1][j]  # an a last: every one of the j b's precedes it
            without = table[i][j - 1]
            size = max(len(with_a), len(without))
            table[i][j] = [(with_a[u] if u < len(with_a) else 0) + (without[u] if u < len(without) else 0)
                           for u in range(size)]
    return tuple(table[n][m])


def mann_whitney_cdf(u: int, n: int, m: int) -> float:
    """P(U <= u) under "no difference" (exact for small runs, normal approximation beyond)."""
    if u < 0:
        return 0.0
    if n * m > EXACT_PAIRS_LIMIT:
        mean_u = n * m / 2.0
        sd_u = math.sqrt(n * m * (n + m + 1) / 12.0)
        return 0.5 * math.erfc(-((u + 0.5 - mean_u) / sd_u) / math.sqrt(2.0))
    counts = mann_whitney_counts(n, m)
    return math.fsum(counts[: u + 1]) / math.comb(n + m, n)


def ratio_of_runs(a: Sequence[float], b: Sequence[float], level: float = LEVEL) -> RatioEstimate:
    """Hodges-Lehmann estimate of b / a with Lehmann's distribution-free interval (see the module)."""
    assert a and b and min(a) > 0 and min(b) > 0, "ratios need positive round values"
    n, m = len(a), len(b)
    differences = sorted(math.log(y) - math.log(x) for x in a for y in b)
    estimate = math.exp(median(differences))
    k = _widest_rank_reaching(lambda rank: mann_whitney_cdf(rank - 1, n, m), level, (n * m + 1) // 2)
    if k is None:
        return RatioEstimate(estimate, None)
    interval = Interval(math.exp(differences[k - 1]), math.exp(differences[n * m - k]),
                        1.0 - 2.0 * mann_whitney_cdf(k - 1, n, m), "hodges-lehmann")
    return RatioEstimate(estimate, interval)


def min_rounds_for(level: float = LEVEL) -> int:
    """Fewest rounds per run (equal in both) with which `ratio_of_runs` can reach `level`."""
    n = 1
    while 2.0 * mann_whitney_cdf(0, n, n) > 1.0 - level + 1e-12:
        n += 1
    return n
